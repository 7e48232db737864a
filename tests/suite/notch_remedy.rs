//! The notch-filter remedy (`closedloop/design/notch_remedy.rs`) on a rotor whose PID drives
//! elastic modes unstable: the heavy vertical flywheel of `reference/flywheel_spillover.toml`
//! (sampled at the default 10 kHz DSP rate by Tustin). The design's search finds notch filters
//! with which the whole-rotor loop is stable; written into a copy of the file
//! (`reference/flywheel_notched.toml`) the design calls PID stable as built, and the sampled
//! loop with the notches equals an independent full-FE loop (`reference/asbuilt_sampled_loop.py`
//! on that file, its own digital biquads; fixture `tests/fixtures/notch_flywheel_sampled.json`).

use crate::whole_rotor::worst_match;
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::{Designer, LoopController};
use ambrotor::study::Study;

const FLYWHEEL: &str = "tests/suite/reference/flywheel_spillover.toml";
const NOTCHED: &str = "tests/suite/reference/flywheel_notched.toml";

/// The rotor file as the command line builds it: the default DSP rate where the file gives none.
pub fn as_built(path: &str) -> ambrotor::input::RotorSpec {
    let mut spec = ambrotor::control::load_rotor(path).unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    spec
}

pub fn speeds() -> Vec<f64> {
    (0..=40).map(|i| 10.0 * i as f64).collect()
}

/// Unstable as built (modes 4 to 6, the worst at 1062.5 Hz, ζ −0.0147), the PID's remedy is a
/// checked set of notch filters, one per destabilised mode; the copy of the file holds the same
/// filters as the verdict prints them (0.1 Hz).
#[test]
fn the_flywheel_remedy_is_a_checked_notch() {
    let study = Study::new(as_built(FLYWHEEL));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(!w.pid.stable);
    let r = w
        .remedies
        .iter()
        .find(|r| r.controller == LoopController::Pid)
        .unwrap();
    let notch = r.notch.as_ref().expect("notch filters tried");
    let checked = notch.checked.as_ref().expect("a checked notch");
    let modes: Vec<usize> = notch.modes.iter().map(|m| m.mode).collect();
    assert_eq!(modes, [4, 5, 6]);
    let copy = as_built(NOTCHED);
    let written = &copy.controller.radial.notch_filters;
    assert_eq!(checked.len(), written.len());
    for (c, f) in checked.iter().zip(written) {
        assert!(
            (c.frequency_hz - f.frequency_hz).abs() < 0.05,
            "{c:?} vs {f:?}"
        );
        assert!((c.width_hz - f.width_hz).abs() < 0.05, "{c:?} vs {f:?}");
        assert_eq!(c.depth_db, f.depth_db);
    }
    let line = w.verdict_line(&w.pid);
    assert!(
        line.contains("[[controller.notch_filter]]") && line.contains("(checked"),
        "{line}"
    );
}

/// With the remedy's notch filters in the file the design calls PID stable on the whole rotor
/// as built, its least damped pole at 400 Hz equals the independent loop's to 1 % in frequency
/// and 1e-3 in damping ratio (the tolerances; found 4e-8 and 2e-9), and the sampled
/// poles below 1.9 kHz of the converged model equal the reference's to 1e-3 of their modulus (the
/// convergence criterion) at rest, 200 and 400 Hz.
#[test]
fn the_checked_notch_makes_the_flywheel_stable_as_built() {
    let study = Study::new(as_built(NOTCHED));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(w.pid.stable, "{}", w.verdict_line(&w.pid));
    let fx: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/fixtures/notch_flywheel_sampled.json").unwrap(),
    )
    .unwrap();
    let p = w.pid.least_damped.unwrap();
    let r = |k: &str| fx["least_damped_at_top"][k].as_f64().unwrap();
    assert_eq!(p.speed_hz, 400.0);
    let (df, dz) = (
        p.frequency_hz / r("frequency_hz") - 1.0,
        p.damping_ratio - r("damping_ratio"),
    );
    eprintln!("least damped: {p:?}, relative frequency {df:e}, damping ratio {dz:e}");
    assert!(df.abs() < 0.01 && dz.abs() < 1e-3, "{p:?}");
    poles_match_the_fixture(&study, w, &fx, |_, _| {});
}

/// The fixture `fx` of the independent loop (`reference/asbuilt_sampled_loop.py`): the poles of
/// PID alone as run on the whole rotor of `w` equal the fixture's to 1e-3 of their modulus (the
/// convergence criterion) at each of its speeds; `more(speed, poles)` checks what else a test
/// asks of them.
pub fn poles_match_the_fixture(
    study: &Study,
    w: &ambrotor::closedloop::whole_rotor::WholeRotor,
    fx: &serde_json::Value,
    mut more: impl FnMut(f64, &[ambrotor::closedloop::whole_rotor::LoopPole]),
) {
    let spec = &study.spec;
    let designer = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let pid = designer.pid_as_run().unwrap();
    let rotor = ModalRotor::new(study.model(), w.plane_modes, spec.erom.damping_ratio).unwrap();
    for (i, s) in fx["speeds_hz"].as_array().unwrap().iter().enumerate() {
        let s = s.as_f64().unwrap();
        let ours = designer.poles_with(Some(&rotor), s, &pid).unwrap();
        let e = worst_match(&fx["poles"][i], &ours);
        eprintln!("at {s} Hz: poles to {e:e}");
        assert!(e < 1e-3, "at {s} Hz: {e:e}");
        more(s, &ours);
    }
}

/// The simulation's DSP difference equations of PID alone (`ambrotor::sim::DigitalController`)
/// for `spec`, as a discrete state space.
pub fn simulated_pid(spec: &ambrotor::input::RotorSpec) -> ambrotor::statespace::StateSpace {
    use ambrotor::sim::{ControllerKind, DigitalController, SignalChain, Simulation};
    use faer::Mat;
    let model = ambrotor::fe::FeModel::new(spec);
    let chain = SignalChain::from_spec(spec).unwrap();
    let sim = Simulation::new(spec, &model, chain).unwrap();
    let rule = sim.chain.discretisation;
    let c = DigitalController::new(&sim.design, ControllerKind::Pid, &sim.chain, rule).unwrap();
    let (n, na) = (c.n_controller, c.n_axes);
    let m = |v: &[f64], r: usize, k: usize| Mat::from_fn(r, k, |i, j| v[i * k + j]);
    ambrotor::statespace::StateSpace::new(
        m(&c.phi_c, n, n),
        m(&c.gamma_c, n, na),
        m(&c.c_c, na, n),
        m(&c.d_c, na, na),
        Some(1.0 / c.sample_rate_hz),
    )
    .unwrap()
}

/// The simulation's DSP step carries the notch filters: its PID difference equations (the
/// design's law discretised by the file's rule) have, on the unit circle, the response of the
/// design's PID as run to 1e-9 relative, and against the same rotor without the notches the
/// ratio at each notch centre is the product of the sections' closed forms there (each centred
/// at its pre-warped frequency, evaluated at the Tustin-warped one) to 1e-9.
#[test]
fn the_simulated_dsp_runs_the_notch_filters() {
    use faer::c64;
    use std::f64::consts::PI;
    let response = |path: &str, f: f64| -> (c64, c64, Vec<ambrotor::input::NotchFilter>) {
        let spec = as_built(path);
        let dsp = simulated_pid(&spec);
        let t = dsp.dt().unwrap();
        let z = c64::new((2.0 * PI * f * t).cos(), (2.0 * PI * f * t).sin());
        let study = Study::new(spec.clone());
        let designer =
            Designer::new(&spec, study.erom().unwrap(), &spec.controller.design).unwrap();
        let ours = designer.pid_as_run().unwrap().evaluate(z).unwrap()[(0, 0)];
        (
            dsp.evaluate(z).unwrap()[(0, 0)],
            ours,
            spec.controller.radial.notch_filters.clone(),
        )
    };
    for f in [710.3, 1084.7, 1108.9] {
        let (sim_n, design_n, notches) = response(NOTCHED, f);
        let (sim_p, _, _) = response(FLYWHEEL, f);
        assert!(
            (sim_n - design_n).norm() < 1e-9 * design_n.norm(),
            "{sim_n:?} vs {design_n:?}"
        );
        let t = 1e-4;
        let warped = 2.0 / t * (PI * f * t).tan();
        let product = notches.iter().fold(c64::new(1.0, 0.0), |acc, n| {
            let w = 2.0 / t * (PI * n.frequency_hz * t).tan();
            acc * n.transfer_at(w, c64::new(0.0, warped))
        });
        let ratio = sim_n / sim_p;
        assert!(
            (ratio - product).norm() < 1e-9 * product.norm(),
            "{ratio:?} vs {product:?}"
        );
    }
}
