//! The verdicts on the whole flexible rotor (`closedloop/design/whole_rotor.rs`) against an
//! independent full-FE closed loop (`reference/whole_rotor_loop.py`: numpy FE, its own PID
//! loop; fixture `tests/fixtures/whole_rotor_flywheel.json`) and against the design model's
//! own analysis.

use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::whole_rotor::LoopPole;
use ambrotor::closedloop::Designer;
use ambrotor::study::Study;
use faer::c64;
use std::f64::consts::PI;
use std::path::Path;

const FLYWHEEL: &str = "tests/suite/reference/flywheel_spillover.toml";

fn fixture() -> serde_json::Value {
    let text = std::fs::read_to_string("tests/fixtures/whole_rotor_flywheel.json").unwrap();
    serde_json::from_str(&text).unwrap()
}

fn s_of(p: &LoopPole) -> c64 {
    c64::new(p.growth_per_s, 2.0 * PI * p.frequency_hz)
}

/// The largest distance of the reference poles (below the cut-off, upper half plane) to the
/// nearest pole of `ours`, relative to the reference pole's modulus.
pub fn worst_match(reference: &serde_json::Value, ours: &[LoopPole]) -> f64 {
    reference
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let r = c64::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            let near = ours
                .iter()
                .map(|q| (s_of(q) - r).norm())
                .fold(f64::INFINITY, f64::min);
            near / r.norm()
        })
        .fold(0.0, f64::max)
}

/// The flywheel's design model keeps one elastic mode; the PID destabilises modes it leaves out.
/// The design calls PID unstable on the whole rotor, naming the least damped pole with the
/// frequency and damping ratio of the independent full-FE loop to 1 % (the tolerance;
/// the agreement found is ~1e-4, the converged model's truncation), while the design model
/// calls it stable.
#[test]
fn flywheel_spillover_is_called_unstable_with_the_full_fe_mode() {
    let study = Study::load_as_built(Path::new(FLYWHEEL), true).unwrap();
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let d = study.design(&speeds).unwrap();
    let w = d
        .analyses
        .whole_rotor
        .as_ref()
        .expect("whole-rotor verdicts");
    assert!(w.converged, "{}", w.model_line());
    assert!(!w.pid.stable);
    assert!(w.pid.design_model_stable, "the EROM alone calls it stable");
    let reference = &fixture()["least_damped_at_top"];
    let p = w.pid.least_damped.unwrap();
    assert_eq!(p.speed_hz, 400.0);
    let f_ref = reference["frequency_hz"].as_f64().unwrap();
    let z_ref = reference["damping_ratio"].as_f64().unwrap();
    assert!(
        (p.frequency_hz / f_ref - 1.0).abs() < 0.01,
        "{p:?} vs {f_ref}"
    );
    assert!(
        (p.damping_ratio / z_ref - 1.0).abs() < 0.01,
        "{p:?} vs {z_ref}"
    );
    let mode = p.mode.unwrap();
    assert!(
        mode > w.rigid_modes + w.design_model_elastic_modes,
        "a left-out mode"
    );
    assert!(w.spillover.iter().any(|s| s.mode == mode && !s.stable));
    let line = w.verdict_line(&w.pid);
    assert!(
        line.contains("UNSTABLE") && line.contains("1072."),
        "{line}"
    );
    let doc = study.design_summary(&speeds).unwrap();
    assert!(
        !doc.stable_pid,
        "the summary's PID verdict is the whole rotor's"
    );
}

/// The closed-loop poles below the cut-off: the converged model's equal the full FE loop's to
/// 1e-3 of their modulus (the convergence criterion), and the model with every plane mode kept
/// (the FE rotor itself in modal coordinates) equals it to 1e-6 (round-off of the two solves).
#[test]
fn converged_model_poles_equal_the_full_fe_loop() {
    let study = Study::load_as_built(Path::new(FLYWHEEL), true).unwrap();
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let d = study.design(&speeds).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    let spec = &study.spec;
    let erom = study.erom().unwrap();
    let designer = Designer::new(spec, erom, &spec.controller.design).unwrap();
    let pid = designer.pid_as_run().unwrap();
    let zeta = spec.erom.damping_ratio;
    let converged = ModalRotor::new(study.model(), w.plane_modes, zeta).unwrap();
    let all = ModalRotor::new(study.model(), 2 * study.model().n_nodes(), zeta).unwrap();
    let fx = fixture();
    for (i, s) in fx["speeds_hz"].as_array().unwrap().iter().enumerate() {
        let s = s.as_f64().unwrap();
        let reference = &fx["poles"][i];
        let ours = designer.poles_with(Some(&converged), s, &pid).unwrap();
        let e = worst_match(reference, &ours);
        assert!(e < 1e-3, "converged model at {s} Hz: {e:e}");
        let full = designer.poles_with(Some(&all), s, &pid).unwrap();
        let e = worst_match(reference, &full);
        assert!(e < 1e-6, "every mode kept at {s} Hz: {e:e}");
    }
}

/// The design model's verdict of the whole-rotor machinery (the same closing of plant, chain
/// and controller, on the EROM plant) equals the design's own closed-loop Campbell diagram on
/// the paper's example (its analog loop with an ideal chain: the two are the same loop), to
/// round-off.
#[test]
fn design_model_side_equals_the_design_campbell() {
    let study = Study::new(crate::common::paper_example());
    let speeds: Vec<f64> = (0..=8).map(|i| 50.0 * i as f64).collect();
    let d = study.design(&speeds).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    for (p, ours) in d
        .analyses
        .campbell_pid
        .iter()
        .zip(&w.pid.design_model_worst)
    {
        assert!(
            (p.max_real - ours).abs() < 1e-6 * p.max_real.abs().max(1.0),
            "{} Hz: {} vs {ours}",
            p.speed_hz,
            p.max_real
        );
    }
    for (p, ours) in d
        .analyses
        .campbell_lqg
        .iter()
        .zip(&w.lqg.design_model_worst)
    {
        assert!(
            (p.max_real - ours).abs() < 1e-6 * p.max_real.abs().max(1.0),
            "LQG {} Hz: {} vs {ours}",
            p.speed_hz,
            p.max_real
        );
    }
    assert!(w.converged);
    assert!(w.pid.stable, "{}", w.verdict_line(&w.pid));
}

/// The UFU rig's report speaks only of the UFU rig: none of the example's numbers of the old
/// Fig. 4 caption, no "eq. 27" lead-lag for its transfer-function controllers; its verdict
/// section says how each controller does on the whole rotor, and the per-speed stability is a
/// figure with its CSV (no per-speed table).
#[test]
fn ufu_report_holds_no_example_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args([
            "--quiet",
            "report",
            "examples/ufu_amb_rig.toml",
            "--no-runup",
        ])
        .args(["--speeds", "0:400:21", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    // The text of the page, figures (SVG coordinates) left out.
    let mut text = String::new();
    let mut rest = html.as_str();
    while let Some(i) = rest.find("<svg") {
        text.push_str(&rest[..i]);
        rest = rest[i..].find("</svg>").map_or("", |j| &rest[i + j + 6..]);
    }
    text.push_str(rest);
    for n in [
        "158.8",
        "189 Hz",
        "ζ 0.36",
        "0.36 and 0.115",
        "eq. 27",
        "double lead-lag",
        "160 and 390",
    ] {
        assert!(!text.contains(n), "the UFU report says {n:?}");
    }
    assert!(text.contains("Stability of the machine as built"));
    assert!(text.contains("on the whole rotor"));
    assert!(text.contains("transfer-function controller"));
    assert!(!text.contains("Stability verdict per speed"));
    assert!(dir.path().join("whole_rotor_stability.csv").exists());
    assert!(dir.path().join("whole_rotor_spillover.csv").exists());
}

/// An operating range beyond the analysed speeds (rpm typed for Hz) is refused with the
/// reason, not passed with a 96 % margin.
#[test]
fn operating_range_beyond_the_analysis_is_refused() {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap()
        + "\n[operating]\nmin_speed_hz = 50.0\nmax_speed_hz = 21000.0\n";
    let spec = ambrotor::input::parse_rotor(&text, "seed_rpm.toml").unwrap();
    let study = Study::new(spec);
    let speeds: Vec<f64> = (0..=8).map(|i| 50.0 * i as f64).collect();
    let e = study.design(&speeds).expect_err("refused").to_string();
    assert!(
        e.contains("beyond the analysed speeds") && e.contains("rpm"),
        "{e}"
    );
}

/// Both examples as built (their DSP chains: the seed at 20 kHz, Tustin, 5 kHz amplifier; the
/// UFU rig at 20 kHz, Tustin, one sample of delay, 3 kHz amplifier, 10 kHz sensor), PID alone:
/// the sampled-data poles (`ln z / T`) below 1.9 kHz of the converged whole-rotor model equal
/// those of an independent full-FE sampled loop (`reference/asbuilt_sampled_loop.py`: numpy
/// Timoshenko FE on its own mesh, the law by Tustin, plant and chain by exact ZOH; fixtures
/// `tests/fixtures/whole_rotor_{seed,ufu}_sampled.json`), at rest, 200 and 400 Hz, relative to
/// their modulus; the reference leaves out the folds of the FE modes above the Nyquist frequency
/// (its docstring). The seed: the converged model to 1e-3 (the convergence criterion; the two
/// meshes differ, so the model with every mode kept is no closer). The UFU rig (one element
/// per ROSS element: the same mesh): every mode kept to 1e-5 (the round-off of the two solves
/// is far below), and its converged model to 1e-4: the modes it leaves out carry their static
/// flexibility between the stations ([`ModalRotor`]'s residual feed-through), so what
/// truncation leaves is their dynamic part, `(ω/ω_{m+1})²` and `Ω ω/ω_{m+1}²` of it (without
/// the residual the left-out modes' static flexibility at the collocated, high-gain AMBs moved
/// a real controller pole by more than 1e-3 while each step of two modes moved less). The
/// design's verdict names the reference's least damped pole at 400 Hz (an elastic mode the PID
/// drives unstable on both) to 1 % in frequency and damping ratio.
#[test]
fn sampled_loops_as_built_equal_an_independent_full_fe_loop() {
    let cases = [
        ("seed", "examples/seed_rotor.toml", 1e-3, 1e-3),
        ("ufu", "examples/ufu_amb_rig.toml", 1e-4, 1e-5),
        ("compressor", "examples/compressor.toml", 1e-3, 1e-3),
    ];
    for (name, path, tol_converged, tol_all) in cases {
        let mut spec = ambrotor::input::load(path).unwrap();
        ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
        let study = Study::new(spec);
        let fixture = format!("tests/fixtures/whole_rotor_{name}_sampled.json");
        let fx: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(fixture).unwrap()).unwrap();
        let speeds: Vec<f64> = (0..=8).map(|i| 50.0 * i as f64).collect();
        let d = study.design(&speeds).unwrap();
        if let Some(gains) = fx["gains_a_per_m"].as_array() {
            for (g, r) in d.synthesis.gains.iter().zip(gains) {
                let r = r.as_f64().unwrap();
                assert!(
                    (g / r - 1.0).abs() < 1e-9,
                    "the reference's gains: {g} vs {r}"
                );
            }
        }
        let w = d.analyses.whole_rotor.as_ref().unwrap();
        assert_eq!(w.sample_time_s, fx["sample_time_s"].as_f64());
        let spec = &study.spec;
        let designer = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
        let pid = designer.pid_as_run().unwrap();
        let zeta = spec.erom.damping_ratio;
        let rotor = ModalRotor::new(study.model(), w.plane_modes, zeta).unwrap();
        let all = ModalRotor::new(study.model(), 2 * study.model().n_nodes(), zeta).unwrap();
        for (i, s) in fx["speeds_hz"].as_array().unwrap().iter().enumerate() {
            let s = s.as_f64().unwrap();
            let ours = designer.poles_with(Some(&rotor), s, &pid).unwrap();
            let e = worst_match(&fx["poles"][i], &ours);
            let full = designer.poles_with(Some(&all), s, &pid).unwrap();
            let e_all = worst_match(&fx["poles"][i], &full);
            eprintln!("{name} at {s} Hz: converged model {e:e}, every mode kept {e_all:e}");
            assert!(e < tol_converged, "{name} at {s} Hz: converged model {e:e}");
            assert!(
                e_all < tol_all,
                "{name} at {s} Hz: every mode kept {e_all:e}"
            );
        }
        let reference = &fx["least_damped_at_top"];
        let p = w.pid.least_damped.unwrap();
        assert!(!w.pid.stable && p.speed_hz == 400.0, "{name}: {p:?}");
        if name == "ufu" {
            // The rig's law drives modes 4 to 9 (300-4000 Hz) unstable with no structural
            // damping in the file: no notch filter tried makes it stable, and the verdict says so.
            let pid = ambrotor::closedloop::LoopController::Pid;
            let r = w.remedies.iter().find(|r| r.controller == pid).unwrap();
            let notch = r.notch.as_ref().expect("notch filters tried");
            assert!(notch.checked.is_none() && notch.tried > 0, "{notch:?}");
            let line = w.verdict_line(&w.pid);
            assert!(line.contains("no notch filter on mode 4"), "{line}");
        }
        for (ours, key) in [
            (p.frequency_hz, "frequency_hz"),
            (p.damping_ratio, "damping_ratio"),
        ] {
            let r = reference[key].as_f64().unwrap();
            assert!((ours / r - 1.0).abs() < 0.01, "{name} {key}: {ours} vs {r}");
        }
    }
}
