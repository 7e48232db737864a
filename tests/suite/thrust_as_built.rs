//! The thrust axis as built (paper §7, eq. 34, on the DSP of `[controller.chain]`): the sampled
//! PD's verdict, Fig. 14 and Fig. 15 and a vertical rotor's static point against an independent
//! script (`tests/suite/reference/thrust_sampled_pd.py`: scipy's discretisation of the PD as a
//! transfer function, the held plant with its delay by Van Loan exponentials, python-control's
//! feedback), on the seed rotor (vertical: no orientation key), the flywheel and the flywheel with
//! the thrust AMB's gap and bias and the law by zero-order hold.

use ambrotor::study::thrust::ThrustResponse;
use ambrotor::study::Study;
use serde_json::Value;
use std::path::Path;

const FIXTURE: &str = "tests/fixtures/thrust_as_built.json";
const FILES: [&str; 3] = [
    "examples/seed_rotor.toml",
    "tests/suite/reference/thrust_flywheel.toml",
    "tests/suite/reference/thrust_flywheel_loaded.toml",
];

fn cases() -> Vec<Value> {
    serde_json::from_str(&std::fs::read_to_string(FIXTURE).unwrap()).unwrap()
}

/// The thrust axis of `file` on its loop as built under the 10 N step of the fixture.
fn response(file: &str) -> ThrustResponse {
    Study::load(Path::new(file))
        .unwrap()
        .thrust_response(10.0)
        .unwrap()
        .unwrap()
}

/// The study (loop as built) of `file` with `from` replaced by `to` in its text.
fn study_with(file: &str, from: &str, to: &str) -> Study {
    let text = std::fs::read_to_string(file).unwrap().replace(from, to);
    Study::as_built(
        ambrotor::control::parse_rotor(&text, "t.toml").unwrap(),
        false,
    )
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no {key}"))
}

fn nums(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs(),
        "{what}: {got} vs {want} (rel. tol. {tol})"
    );
}

/// The static point and the sampled loop's verdict. Tolerances: the mass 1e-9 (the FE's
/// element masses sum to the rings' volumes; round-off only), the sag and current 1e-9 (closed
/// forms of the mass); the spectral radius 1e-12 absolute and the levitation mode 1e-9 (both
/// exact discretisations of the same loop by different realisations and eigen-solvers: their
/// round-off, amplified by `ln z / T` with `|z|` within 3e-3 of 1, is what remains; measured
/// 1.3e-15 and 2.3e-12).
#[test]
fn thrust_verdict_and_static_point_match_independent_loop() {
    for (file, c) in FILES.iter().zip(cases()) {
        let r = response(file);
        close("mass", r.axis.mass, num(&c, "mass_kg"), 1e-9);
        let p = r.static_point.as_ref().expect("a vertical rotor");
        close("sag", p.sag_m, num(&c, "sag_m"), 1e-9);
        close(
            "static current",
            p.current_a,
            num(&c, "static_current_a"),
            1e-9,
        );
        if let Some(ks) = c.get("loaded_negative_stiffness_n_per_m") {
            let got = p.loaded_negative_stiffness_n_per_m.unwrap();
            close("loaded k_s", got, ks.as_f64().unwrap(), 1e-9);
        } else {
            assert!(p.loaded_negative_stiffness_n_per_m.is_none(), "{file}");
        }
        close(
            "analog ω_n",
            r.natural_frequency_hz,
            num(&c, "analog_natural_frequency_hz"),
            1e-12,
        );
        close(
            "analog ζ",
            r.damping_ratio,
            num(&c, "analog_damping_ratio"),
            1e-12,
        );
        let s = r.sampled.as_ref().expect("the loop as built is sampled");
        assert!(s.stable && r.stable, "{file}");
        let rho = num(&c, "spectral_radius");
        assert!(
            (s.spectral_radius - rho).abs() < 1e-12,
            "{file}: ρ {} vs {rho}",
            s.spectral_radius
        );
        close(
            "levitation f",
            s.levitation.frequency_hz,
            num(&c, "levitation_frequency_hz"),
            1e-9,
        );
        close(
            "levitation ζ",
            s.levitation.damping_ratio,
            num(&c, "levitation_damping_ratio"),
            1e-9,
        );
    }
}

/// Fig. 14 and Fig. 15 of the sampled loop: `|z/F|(e^{jωT})` at every point of the grid to 1e-9
/// relative, the step's displacement and current at every kept sample to 1e-10 of their largest
/// value (the two discretisations agree to round-off, which 7000-10000 samples of a loop with
/// `ρ` within 3e-3 of 1 accumulate; measured 3.5e-12 and 2.2e-14).
#[test]
fn thrust_figures_are_those_of_the_sampled_loop() {
    for (file, c) in FILES.iter().zip(cases()) {
        let r = response(file);
        let (hz, mag) = (nums(&c, "frequency_hz"), nums(&c, "magnitude_m_per_n"));
        assert_eq!(r.frequency_hz.len(), hz.len(), "{file}");
        for k in 0..hz.len() {
            close("grid", r.frequency_hz[k], hz[k], 1e-12);
            close(
                &format!("{file} |z/F| at {} Hz", hz[k]),
                r.magnitude_m_per_n[k],
                mag[k],
                1e-9,
            );
        }
        for (key, got) in [
            ("step_z_m", &r.step.z_m),
            ("step_current_a", &r.step.current_a),
        ] {
            let want = nums(&c, key);
            assert_eq!(got.len(), want.len(), "{file} {key}");
            let top = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(
                    (g - w).abs() <= 1e-10 * top,
                    "{file} {key}[{k}]: {g} vs {w}"
                );
            }
        }
        let last = *r.step.z_m.last().unwrap();
        close("settled step", last, r.step_final_m(), 1e-3);
    }
}

/// The analog PD of eq. 34 only when asked for: no sampled verdict, the loop named ANALOG, and
/// the paper's closed-form ω_n and ζ.
#[test]
fn thrust_analog_loop_when_asked() {
    let c = &cases()[0];
    let r = Study::load_as_built(Path::new(FILES[0]), true)
        .unwrap()
        .thrust_response(10.0)
        .unwrap()
        .unwrap();
    assert!(
        r.sampled.is_none() && r.loop_line.contains("ANALOG"),
        "{}",
        r.loop_line
    );
    close(
        "ω_n",
        r.natural_frequency_hz,
        num(c, "analog_natural_frequency_hz"),
        1e-12,
    );
    assert!(r.frequency_hz.last().unwrap() > &999.0);
}

/// A horizontal rotor's thrust axis carries no weight.
#[test]
fn thrust_horizontal_rotor_has_no_static_point() {
    let vertical = "orientation = \"vertical\"";
    let r = study_with(FILES[1], vertical, "orientation = \"horizontal\"")
        .thrust_response(10.0)
        .unwrap()
        .unwrap();
    assert!(r.static_point.is_none());
    assert_eq!(r.analysed_axis, r.axis);
}

/// A bias below the static current: the static point says so in words, and the loaded axis
/// (`k_s (1 + (i_s/i_0)²)` = 3.97e6 N/m above `k_i k_p` = 3.6e6 N/m at 3 A) is refused as
/// statically unstable.
#[test]
fn thrust_static_current_beyond_bias_is_said() {
    let study = study_with(FILES[2], "bias_current = 8.0", "bias_current = 3.0");
    let p = study.thrust_setup().unwrap().static_point.unwrap();
    assert!(
        p.warnings
            .iter()
            .any(|w| w.contains("beyond its linear range")),
        "{:?}",
        p.warnings
    );
    assert!(
        p.warnings.iter().any(|w| w.contains("statically unstable")),
        "{:?}",
        p.warnings
    );
    assert!(
        p.warnings.iter().any(|w| w.contains("axial gap")),
        "{:?}",
        p.warnings
    );
    let e = study
        .thrust_response(10.0)
        .unwrap()
        .unwrap_err()
        .to_string();
    assert!(e.contains("statically unstable"), "{e}");
}

/// The new keys are validated where they stand.
#[test]
fn thrust_new_keys_are_located() {
    let base = std::fs::read_to_string(FILES[2]).unwrap();
    for (from, to, key) in [
        (
            "bias_current = 8.0",
            "bias_current = -8.0",
            "thrust.bias_current",
        ),
        ("air_gap = 1.0e-3", "air_gap = 0.0", "thrust.air_gap"),
        (
            "kd = 40.0",
            "kd = 40.0\nderivative_filter_hz = -1.0",
            "thrust.derivative_filter_hz",
        ),
    ] {
        let e = ambrotor::control::parse_rotor(&base.replace(from, to), "k.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("k.toml:") && e.contains(key) && e.contains("must be positive"),
            "{e}"
        );
    }
}
