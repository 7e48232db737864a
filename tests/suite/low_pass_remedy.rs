//! `[controller.low_pass]` and the low-pass remedy (`control/low_pass.rs`,
//! `closedloop/design/low_pass_remedy.rs`): the table's validation names file, line, key and
//! reason; the law as the DSP runs it (the design's and the simulation's) carries the section,
//! discretised by the file's rule with its corner pre-warped; and the design's search on the rotors
//! whose PID is unstable as built.

use crate::notch_remedy::{as_built, poles_match_the_fixture, simulated_pid, speeds};
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::whole_rotor::{LoopPole, WholeRotor};
use ambrotor::closedloop::{Designer, LoopController};
use ambrotor::input::{parse_rotor, LowPass};
use ambrotor::study::Study;

const UFU: &str = "examples/ufu_amb_rig.toml";

/// The UFU rig's file with `extra` appended.
fn ufu_with(extra: &str) -> String {
    std::fs::read_to_string(UFU).unwrap() + "\n" + extra
}

/// Refused, naming `key` and containing `reason`, at the line of `at` in the text.
fn refused(extra: &str, key: &str, reason: &str, at: &str) {
    let text = ufu_with(extra);
    let e = parse_rotor(&text, "lp.toml").expect_err("must be refused");
    let msg = e.to_string();
    let line = text.lines().position(|l| l.starts_with(at)).unwrap() + 1;
    assert!(msg.starts_with("lp.toml:"), "{msg}");
    assert_eq!(e.line(), Some(line), "{msg}");
    assert!(e.key().unwrap().contains(key), "key {key:?} in {msg}");
    assert!(msg.contains(reason), "reason {reason:?} in {msg}");
}

/// A corner at or above the DSP's Nyquist frequency (10 kHz at the rig's 20 kHz), a damping ratio
/// outside `(0, 1]`, a low-pass in a per-AMB override and an unknown key are refused with the
/// place and the reason; a valid table gets the Butterworth damping `1/√2` by default.
#[test]
fn the_low_pass_table_is_validated() {
    let t = "[controller.low_pass]\n";
    refused(
        &format!("{t}frequency_hz = 10000.0\n"),
        "controller.low_pass.frequency_hz",
        "Nyquist frequency 10000 Hz",
        "frequency_hz = 10000.0",
    );
    refused(
        &format!("{t}frequency_hz = 500.0\ndamping_ratio = 1.5\n"),
        "controller.low_pass.damping_ratio",
        "(0, 1]",
        "damping_ratio = 1.5",
    );
    refused(
        &format!("{t}frequency_hz = 500.0\ndamping_ratio = 0.0\n"),
        "controller.low_pass.damping_ratio",
        "positive",
        "damping_ratio = 0.0",
    );
    refused(
        &format!("{t}frequency_hz = -5.0\n"),
        "controller.low_pass.frequency_hz",
        "positive",
        "frequency_hz = -5.0",
    );
    let text = ufu_with(&format!("{t}frequency_hz = 500.0\ncorner = 2.0\n"));
    let msg = parse_rotor(&text, "lp.toml").unwrap_err().to_string();
    assert!(msg.contains("corner"), "{msg}");
    let spec = parse_rotor(&ufu_with(&format!("{t}frequency_hz = 500.0\n")), "lp.toml").unwrap();
    assert_eq!(
        spec.controller.low_pass,
        Some(LowPass {
            frequency_hz: 500.0,
            damping_ratio: std::f64::consts::FRAC_1_SQRT_2
        })
    );
    let over = std::fs::read_to_string(UFU).unwrap().replace(
        "[controller.amb.AMB2]",
        "[controller.amb.AMB1.low_pass]\nfrequency_hz = 500.0\n\n[controller.amb.AMB2]",
    );
    let e = parse_rotor(&over, "lp.toml").unwrap_err();
    assert!(
        e.key().unwrap().contains("controller.amb.AMB1.low_pass"),
        "{e}"
    );
}

/// With a low-pass in the file, the design's PID as run and the simulation's DSP difference
/// equations agree on the unit circle to 1e-9 relative, and against the same file without it the
/// ratio is the section's closed form `ω_a²/(s² + 2ζω_a s + ω_a²)` with the corner pre-warped,
/// evaluated at the Tustin-warped frequency (1e-9: round-off of the two discretisations).
#[test]
fn the_law_as_run_carries_the_low_pass() {
    use faer::c64;
    use std::f64::consts::PI;
    let lp = LowPass {
        frequency_hz: 450.0,
        damping_ratio: 0.5,
    };
    let with = ufu_with("[controller.low_pass]\nfrequency_hz = 450.0\ndamping_ratio = 0.5\n");
    let without = std::fs::read_to_string(UFU).unwrap();
    let t = 1.0 / 20_000.0;
    let fs = [100.0, 450.0, 1100.0];
    // Per frequency of `fs`: the simulation's DSP and the design's PID as run, on the unit circle.
    let responses = |text: &str| -> Vec<(c64, c64)> {
        let spec = parse_rotor(text, "lp.toml").unwrap();
        let dsp = simulated_pid(&spec);
        assert_eq!(dsp.dt(), Some(t));
        let study = Study::new(spec.clone());
        let designer =
            Designer::new(&spec, study.erom().unwrap(), &spec.controller.design).unwrap();
        let ours = designer.pid_as_run().unwrap();
        fs.iter()
            .map(|f| {
                let z = c64::new((2.0 * PI * f * t).cos(), (2.0 * PI * f * t).sin());
                (
                    dsp.evaluate(z).unwrap()[(0, 0)],
                    ours.evaluate(z).unwrap()[(0, 0)],
                )
            })
            .collect()
    };
    let (filtered, plain) = (responses(&with), responses(&without));
    let wa = 2.0 / t * (PI * lp.frequency_hz * t).tan();
    for ((f, (sim_l, design_l)), (_, design_0)) in fs.iter().zip(filtered).zip(plain) {
        assert!(
            (sim_l - design_l).norm() < 1e-9 * design_l.norm(),
            "{f} Hz: {sim_l:?} vs {design_l:?}"
        );
        let warped = 2.0 / t * (PI * f * t).tan();
        let want = lp.transfer_at(wa, c64::new(0.0, warped));
        let ratio = design_l / design_0;
        assert!(
            (ratio - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {ratio:?} vs {want:?}"
        );
    }
}

const FLYWHEEL: &str = "tests/suite/reference/flywheel_spillover.toml";
const LOW_PASSED: &str = "tests/suite/reference/flywheel_low_pass.toml";

/// The design of `path` as built at the CLI's default speeds, its PID unstable as built, and the
/// index of the PID's remedy.
fn pid_remedy(path: &str) -> (WholeRotor, usize) {
    let study = Study::new(as_built(path));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.clone().unwrap();
    assert!(!w.pid.stable);
    let at = w
        .remedies
        .iter()
        .position(|r| r.controller == LoopController::Pid);
    (w, at.unwrap())
}

/// The flywheel's PID, unstable as built (modes 4 to 6), has beside its notch filters a checked
/// low-pass, its corner in the range between the kept modes and the lowest destabilised mode;
/// the copy of the file holds it as the verdict prints it (0.1 Hz, 1e-4). PID + LQG's search,
/// its gains designed again with each low-pass, checks none (`remedy_lqg.rs`).
#[test]
fn the_flywheel_remedy_includes_a_checked_low_pass() {
    let (w, at) = pid_remedy(FLYWHEEL);
    let r = &w.remedies[at];
    let search = r.low_pass.as_ref().expect("a low-pass searched");
    let checked = search.checked.as_ref().expect("a checked low-pass");
    let [lo, hi] = search.range_hz;
    assert!(
        lo < checked.frequency_hz && checked.frequency_hz <= hi,
        "{search:?}"
    );
    let lowest_bad = r.notch.as_ref().unwrap().modes[0].band_hz[0];
    assert_eq!(hi, lowest_bad);
    let written = as_built(LOW_PASSED).controller.low_pass.unwrap();
    assert!((written.frequency_hz - checked.frequency_hz).abs() < 0.05);
    assert!((written.damping_ratio - checked.damping_ratio).abs() < 5e-5);
    let line = w.verdict_line(&w.pid);
    assert!(
        line.contains("[controller.low_pass]") && line.contains("checked"),
        "{line}"
    );
    let lqg = w.verdict_line(&w.lqg);
    assert!(
        lqg.contains("no low-pass between") && lqg.contains("designed again"),
        "{lqg}"
    );
}

/// With the remedy's low-pass in the file the design calls PID stable on the whole rotor as
/// built; the sampled poles below 1.9 kHz of the converged model equal the independent full-FE
/// loop's (`reference/asbuilt_sampled_loop.py` on that file, its own digital biquad; fixture
/// `tests/fixtures/low_pass_flywheel_sampled.json`) to 1e-3 of their modulus (the convergence
/// criterion) at rest, 200 and 400 Hz, and the reference's least damped pole at 400 Hz (the
/// formerly unstable mode 4) has the frequency of ours to 1 % and its damping ratio to 1e-3
/// (the tolerances).
#[test]
fn the_checked_low_pass_makes_the_flywheel_stable_as_built() {
    use std::f64::consts::PI;
    let study = Study::new(as_built(LOW_PASSED));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(w.pid.stable, "{}", w.verdict_line(&w.pid));
    let fx: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/fixtures/low_pass_flywheel_sampled.json").unwrap(),
    )
    .unwrap();
    poles_match_the_fixture(&study, w, &fx, |s, ours| {
        if s == 400.0 {
            let r = |k: &str| fx["least_damped_at_top"][k].as_f64().unwrap();
            let p = ours
                .iter()
                .min_by(|a, b| {
                    let d = |q: &LoopPole| (q.frequency_hz - r("frequency_hz")).abs();
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            let (df, dz) = (
                p.frequency_hz / r("frequency_hz") - 1.0,
                p.damping_ratio - r("damping_ratio"),
            );
            eprintln!("least damped at 400 Hz: {p:?}, frequency {df:e}, damping ratio {dz:e}");
            assert!(df.abs() < 0.01 && dz.abs() < 1e-3, "{p:?}");
            assert_eq!(p.mode, Some(4));
            assert!(p.damping_ratio > 0.0 && 2.0 * PI * p.frequency_hz > 0.0);
        }
    });
}

/// The UFU rig's transfer-function law, unstable as built, has no remedy among those searched,
/// and the verdict says why for each: no sample rate, not even without delay, no notch, and no
/// low-pass (every corner tried fails: the modes the loop must keep, or a destabilised one,
/// grow). Independently, the failing low-pass nearest the destabilised modes written into a
/// copy of the file gives, by the copy's own law as run, a growing pole of the same mode with the
/// frequency of the search's to 1 % and its damping ratio to 1e-3.
#[test]
fn the_ufu_rig_has_no_remedy_and_says_why() {
    let (w, at) = pid_remedy(UFU);
    let r = &w.remedies[at];
    assert_eq!(r.stable_at_sample_rate_hz, None);
    assert_eq!(r.stable_without_delay, Some(false));
    assert!(r.notch.as_ref().unwrap().checked.is_none());
    let search = r.low_pass.as_ref().expect("a low-pass searched");
    assert!(search.checked.is_none());
    assert!(search
        .trials
        .iter()
        .all(|t| t.worst.is_some() || t.kept_mode_fails));
    let line = w.verdict_line(&w.pid);
    for words in [
        "no sample rate",
        "not even with no delay",
        "no notch filter",
        "no low-pass",
    ] {
        assert!(line.contains(words), "{words:?} in {line}");
    }
    let top = search
        .trials
        .iter()
        .max_by(|a, b| a.low_pass.frequency_hz.total_cmp(&b.low_pass.frequency_hz))
        .unwrap();
    let p = top.worst.unwrap();
    let copy = ufu_with(&format!(
        "[controller.low_pass]\nfrequency_hz = {:?}\ndamping_ratio = {:?}\n",
        top.low_pass.frequency_hz, top.low_pass.damping_ratio
    ));
    let mut spec = parse_rotor(&copy, "copy.toml").unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    let again = Study::new(spec);
    let spec = &again.spec;
    let designer = Designer::new(spec, again.erom().unwrap(), &spec.controller.design).unwrap();
    let rotor = ModalRotor::new(again.model(), w.plane_modes, spec.erom.damping_ratio).unwrap();
    let poles = designer
        .poles_with(Some(&rotor), p.speed_hz, &designer.pid_as_run().unwrap())
        .unwrap();
    let q = poles
        .iter()
        .filter(|q| q.mode == p.mode)
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .unwrap();
    eprintln!("search: {p:?}\ncopy: {q:?}");
    assert!(
        (q.frequency_hz / p.frequency_hz - 1.0).abs() < 0.01,
        "{q:?}"
    );
    assert!((q.damping_ratio - p.damping_ratio).abs() < 1e-3, "{q:?}");
    assert!(q.growth_per_s > 0.0, "{q:?}");
}
