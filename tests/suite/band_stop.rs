//! The structural notch filter (`control/band_stop.rs`, `[[controller.notch_filter]]`): its
//! frequency response against the closed form, its Tustin discretisation with pre-warping at
//! the notch, the rotor-file keys and their errors, and the filter in the loops the design
//! builds from the file.

use ambrotor::control::band_stop::notched;
use ambrotor::input::{parse_rotor, Discretisation, NotchFilter};
use ambrotor::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

fn notch(frequency_hz: f64, width_hz: f64, depth_db: f64) -> NotchFilter {
    NotchFilter {
        frequency_hz,
        width_hz,
        depth_db,
        amb: None,
    }
}

fn unit_law() -> StateSpace {
    StateSpace::new(
        Mat::zeros(0, 0),
        Mat::zeros(0, 1),
        Mat::zeros(1, 0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        None,
    )
    .unwrap()
    .with_input_names(&["e_x"])
    .unwrap()
    .with_output_names(&["i_x"])
    .unwrap()
}

/// `N(jw)` of the section in closed form, independently of the library's: `(ω² − w² + j 2gζωw)
/// / (ω² − w² + j 2ζωw)`.
fn closed_form(n: &NotchFilter, centre: f64, w: f64) -> c64 {
    let zeta = n.width_hz / (2.0 * n.frequency_hz);
    let g = 10f64.powf(-n.depth_db / 20.0);
    let re = centre * centre - w * w;
    let num = c64::new(re, 2.0 * g * zeta * centre * w);
    let den = c64::new(re, 2.0 * zeta * centre * w);
    num / den
}

/// The analog section's state space equals the closed form to 1e-12 relative from 1 Hz to
/// 100 kHz (round-off of one 2x2 solve), its depth at the centre is `g`, its −3 dB band of an
/// infinitely deep notch is `width_hz` (the definition), and unity at DC.
#[test]
fn the_analog_section_is_its_closed_form() {
    let n = notch(730.0, 150.0, 30.0);
    let sys = notched(unit_law(), std::slice::from_ref(&n), ("AMB1", "x"), None).unwrap();
    let w0 = 2.0 * PI * n.frequency_hz;
    let mut worst: f64 = 0.0;
    for k in 0..=500 {
        let f = 10f64.powf(5.0 * k as f64 / 500.0);
        let w = 2.0 * PI * f;
        let ours = sys.evaluate(c64::new(0.0, w)).unwrap()[(0, 0)];
        let exact = closed_form(&n, w0, w);
        worst = worst.max((ours - exact).norm() / exact.norm());
    }
    assert!(worst < 1e-12, "worst relative error {worst:e}");
    let at = |f: f64| sys.evaluate(c64::new(0.0, 2.0 * PI * f)).unwrap()[(0, 0)];
    assert!((at(730.0).norm() - 10f64.powf(-1.5)).abs() < 1e-12);
    assert!((at(1e-6).norm() - 1.0).abs() < 1e-9);
    let deep = notch(730.0, 150.0, 400.0);
    let half = 0.5 * deep.width_hz;
    let f1 = (730.0f64.powi(2) + half * half).sqrt() - half;
    let f2 = f1 + deep.width_hz;
    for f in [f1, f2] {
        let h = closed_form(&deep, w0, 2.0 * PI * f).norm();
        assert!((h - 0.5f64.sqrt()).abs() < 1e-12, "|N| at {f} Hz: {h}");
    }
}

/// Discretised by Tustin at 20 kHz as the DSP runs it (the section pre-warped, then the law's
/// own Tustin map without pre-warping), the digital notch's response at `e^{jωT}` equals the
/// analog one at the warped frequency `(2/T) tan(ωT/2)` (the bilinear map's identity), which puts
/// its centre exactly at `frequency_hz`: `|N_d| = g` there, to 1e-12. By ZOH (no pre-warping) the
/// centre gain is not `g`: the rule is the file's.
#[test]
fn the_digital_notch_sits_at_its_frequency() {
    let n = notch(730.0, 150.0, 30.0);
    let t = 1.0 / 20_000.0;
    let tustin = Some((t, Discretisation::Tustin));
    let sys = notched(unit_law(), std::slice::from_ref(&n), ("AMB1", "x"), tustin).unwrap();
    let digital = sys.c2d_tustin(t, None).unwrap();
    let warped_centre = 2.0 / t * (PI * n.frequency_hz * t).tan();
    let mut worst: f64 = 0.0;
    for k in 1..=400 {
        let f = 9_999.0 * k as f64 / 400.0;
        let w = 2.0 * PI * f;
        let z = c64::new((w * t).cos(), (w * t).sin());
        let ours = digital.evaluate(z).unwrap()[(0, 0)];
        let exact = closed_form(&n, warped_centre, 2.0 / t * (0.5 * w * t).tan());
        worst = worst.max((ours - exact).norm() / exact.norm());
    }
    assert!(worst < 1e-12, "worst relative error {worst:e}");
    let w = 2.0 * PI * n.frequency_hz;
    let z = c64::new((w * t).cos(), (w * t).sin());
    let centre = digital.evaluate(z).unwrap()[(0, 0)];
    assert!(
        (centre.norm() - 10f64.powf(-1.5)).abs() < 1e-12,
        "{centre:?}"
    );
    assert!(
        (centre.im).abs() < 1e-12,
        "no phase at the centre: {centre:?}"
    );
    let zoh = notched(
        unit_law(),
        &[n],
        ("AMB1", "x"),
        Some((t, Discretisation::Zoh)),
    )
    .unwrap()
    .c2d_zoh(t)
    .unwrap();
    let g_zoh = zoh.evaluate(z).unwrap()[(0, 0)].norm();
    assert!((g_zoh - 10f64.powf(-1.5)).abs() > 1e-3, "ZOH: {g_zoh}");
}

fn with_notch(table: &str) -> Result<ambrotor::input::RotorSpec, String> {
    let base = std::fs::read_to_string("tests/suite/reference/flywheel_spillover.toml").unwrap();
    parse_rotor(&format!("{base}\n{table}"), "notch.toml").map_err(|e| e.to_string())
}

/// The rotor-file keys: parsed with the default depth, applied to the AMBs named, and each
/// wrong value refused with its key.
#[test]
fn notch_filter_keys_and_their_errors() {
    let spec = with_notch(
        "[[controller.notch_filter]]\nfrequency_hz = 1100.0\nwidth_hz = 300.0\n\n\
         [[controller.notch_filter]]\nfrequency_hz = 700.0\nwidth_hz = 100.0\ndepth_db = 20.0\namb = \"A2\"\n",
    )
    .unwrap();
    let n = &spec.controller.radial.notch_filters;
    assert_eq!(n.len(), 2);
    assert_eq!(
        n[0].depth_db,
        ambrotor::input::notch_filter::DEFAULT_NOTCH_DEPTH_DB
    );
    assert!(n[0].applies_to("A1") && n[0].applies_to("A2"));
    assert!(!n[1].applies_to("A1") && n[1].applies_to("A2"));
    for (table, key) in [
        (
            "frequency_hz = -1.0\nwidth_hz = 1.0",
            "notch_filter[0].frequency_hz",
        ),
        (
            "frequency_hz = 100.0\nwidth_hz = 200.0",
            "notch_filter[0].width_hz",
        ),
        (
            "frequency_hz = 100.0\nwidth_hz = 10.0\ndepth_db = 0.0",
            "notch_filter[0].depth_db",
        ),
        (
            "frequency_hz = 100.0\nwidth_hz = 10.0\namb = \"B9\"",
            "notch_filter[0].amb",
        ),
        ("frequency_hz = 100.0\nwidth_hz = 10.0\nq = 3.0", "q"),
    ] {
        let e = with_notch(&format!("[[controller.notch_filter]]\n{table}\n")).unwrap_err();
        assert!(e.contains(key), "{table}: {e}");
    }
    let e =
        with_notch("[[controller.amb.A1.notch_filter]]\nfrequency_hz = 100.0\nwidth_hz = 10.0\n");
    assert!(e.is_err(), "a per-AMB override refuses notch tables");
}
