//! PID + LQ judged on its sampled loop as built (`closedloop/design/lq_as_built.rs`: the design
//! model's full state fed back through the DSP, the chain and the hold) against an independent
//! step: the simulation's own digital controller (`sim::controller`, `DigitalController::step`)
//! run sample by sample on the simulation's sampled plant (`closedloop::rejection::sampled_part`) from a
//! generic initial state, its growth rate read from the norm of the plant state, at rest and at
//! 200 Hz, on both examples. The verdict's rate is `ln max|z| / T` of the same speed.
//!
//! Rate from the stepped run: `ln(max‖x‖ over the last window / max‖x‖ over the window at the
//! middle)` over the time between them (the windowed maximum follows an oscillating dominant
//! pole's envelope), the run as long as the expected growth or decay allows (at most e^±400, no
//! overflow of the controller's unscaled states) and at most 5 s. Tolerance 1 % of the rate:
//! the windows cover many periods of the dominant pole, the others have faded relative to it;
//! a different loop (the analog verdict, another gain, no chain) is off by far more.

use ambrotor::closedloop::rejection::sampled_part;
use ambrotor::sim::stability::plant_at;
use ambrotor::sim::{ControllerKind, SignalChain, Simulation};
use ambrotor::statespace::StateSpace;
use ambrotor::study::{DesignDocument, Study};
use faer::Mat;
use std::path::Path;

const SPEEDS: [f64; 5] = [0.0, 100.0, 200.0, 300.0, 400.0];

/// The growth rate, 1/s, of the simulation's PID + LQ loop at `speed_hz`, `expected` (1/s)
/// setting the run's length.
fn stepped_rate(sim: &Simulation, speed_hz: f64, expected: f64) -> f64 {
    let mut ctrl = sim.controller(ControllerKind::Lq).unwrap();
    let t = 1.0 / ctrl.sample_rate_hz;
    let (a_p, b_i, c_p) = plant_at(&sim.design, speed_hz);
    let na = b_i.ncols();
    let part = StateSpace::new(a_p, b_i, c_p, Mat::zeros(na, na), None).unwrap();
    let sp = sampled_part(&part, &ctrl.chain, t).unwrap();
    let (na, ns) = (ctrl.n_axes, sp.phi.nrows());
    let seconds = (400.0 / expected.abs().max(1e-3)).min(5.0);
    let steps = (seconds / t).round() as usize;
    let window = (steps / 10).max(1);
    let mut x = Mat::<f64>::from_fn(ns, 1, |i, _| {
        ((i * 2654435761 % 1009) as f64 / 1009.0) - 0.5
    });
    x = &x * faer::Scale(1e-6);
    let mut cur = vec![0.0; na];
    let (mut at_mid, mut at_end) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for step in 1..=steps {
        let y: Vec<f64> = (0..na).map(|k| (&sp.c * &x)[(k, 0)]).collect();
        let xp: Vec<f64> = sp.plant_states.iter().map(|&i| x[(i, 0)]).collect();
        ctrl.step(&y, speed_hz, &xp, &mut cur);
        let u = Mat::from_fn(na, 1, |k, _| cur[k]);
        x = &sp.phi * &x + &sp.gamma * &u;
        let log_norm = x.norm_l2().ln();
        if (steps / 2 + 1 - window..=steps / 2).contains(&step) {
            at_mid = at_mid.max(log_norm);
        }
        if step > steps - window {
            at_end = at_end.max(log_norm);
        }
    }
    (at_end - at_mid) / ((steps - steps / 2) as f64 * t)
}

fn check(path: &str, unstable_at_rest: bool) {
    let study = Study::load(Path::new(path)).unwrap();
    let d = study.design(&SPEEDS).unwrap();
    let v = d
        .analyses
        .lq_as_built
        .as_ref()
        .expect("a sampled loop has PID + LQ's verdict as built");
    let doc: DesignDocument = study.design_document(&SPEEDS).unwrap();
    assert_eq!(doc.verdicts.lq.stable, v.stable, "{path}");
    assert_eq!(doc.verdicts.lq.unstable_speeds_hz, v.unstable_speeds_hz);
    assert_eq!(doc.summary.unstable_speeds_hz.lq, v.unstable_speeds_hz);
    assert_eq!(
        v.unstable_speeds_hz.contains(&0.0),
        unstable_at_rest,
        "{path}: {v:?}"
    );
    let chain = SignalChain::from_spec(&study.spec).unwrap();
    let erom = study.erom().unwrap();
    let sim = Simulation::of_design(
        &study.spec,
        study.model(),
        (erom, d),
        chain,
        &[ControllerKind::Lq],
    )
    .unwrap();
    for (i, s) in SPEEDS.iter().enumerate() {
        if *s != 0.0 && *s != 200.0 {
            continue;
        }
        let verdict = v.largest_radius[i].ln() / v.sample_time_s;
        let stepped = stepped_rate(&sim, *s, verdict);
        eprintln!("{path} {s} Hz: verdict {verdict:.6} 1/s, stepped {stepped:.6} 1/s");
        assert!(
            (stepped - verdict).abs() <= 0.01 * verdict.abs(),
            "{path} at {s} Hz: verdict's rate {verdict} 1/s, the stepped loop's {stepped} 1/s"
        );
    }
}

/// The UFU rig (20 kHz DSP): PID + LQ's sampled loop is unstable at rest (the audit's |z| 1.118,
/// the run-up leaves the gap), where the analog design model calls it stable.
#[test]
fn ufu_lq_as_built_is_the_simulated_loop() {
    check("examples/ufu_amb_rig.toml", true);
}

/// The seed rotor at the default rate: the same check on a second loop.
#[test]
fn seed_lq_as_built_is_the_simulated_loop() {
    check("examples/seed_rotor.toml", false);
}
