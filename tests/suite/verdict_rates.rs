//! Each controller's verdict, at the file's DSP rate and at twice it, against the growth (or
//! decay) rate of a linear simulation of the same loop, on both examples.
//!
//! `asbuilt_loop.rs` holds PID alone at both rates and PID + LQG at the file's rate. Here:
//! - PID + LQG at twice the file's rate: the DSP's difference equations rebuilt at that rate
//!   (its Kalman predictor from the same noise model), closed around the converged whole rotor
//!   with the chain and hold at that rate, stepped in time ([`simulated_growth`]);
//! - PID + LQ, whose verdict is the design model's (the EROM with its full state measured,
//!   ideal, continuous: [`Designer::augmented`] closed with the scheduled LQ gain): its
//!   Campbell point's largest `Re λ` at each speed against the decay of the same linear system
//!   integrated by RK4 from a generic initial state, for the design at either rate.
//!
//! Tolerance 1 % of the rate, as in `asbuilt_loop.rs`: the windowed, renormalised log-norm of
//! the dominant mode carries a modulation under `1/(window · σ)` and RK4 at `|λ| h ≤ 0.5`
//! changes a decay rate by about `(λ h)⁴ / 120` of `|λ|`, both far under 1 %; a wrong loop (a
//! sign, a missing gain, another rate) is off by far more.

use crate::asbuilt_loop::{at_rate, eigen_growth, simulated_growth};
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::Designer;
use ambrotor::control::LoopAsBuilt;
use ambrotor::study::Study;
use faer::Mat;

const EXAMPLES: [&str; 2] = ["examples/seed_rotor.toml", "examples/ufu_amb_rig.toml"];

/// `a` balanced (`D⁻¹ A D`, `D` powers of 2: the same eigenvalues, states of comparable
/// size), its largest `Re λ` and its largest `|λ|`.
fn spectrum(a: &Mat<f64>) -> (Mat<f64>, f64, f64) {
    let b = ambrotor::linalg::balance::balance(a.as_ref())
        .unwrap()
        .matrix;
    let ev = ambrotor::linalg::balance::balanced_eigenvalues(a.as_ref()).unwrap();
    let re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let big = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    (b, re, big)
}

/// The growth rate (1/s) of `ẋ = A x` integrated by RK4 at the step `h ≤ 0.5 / max|λ|`: the
/// one-step matrix `P = I + hA + (hA)²/2 + (hA)³/6 + (hA)⁴/24`, squared until it spans about a
/// millisecond (the same RK4 recursion, taken `2^j` steps at a time), then stepped for
/// `seconds` from a generic initial state; the log-norm (renormalised every step) at the
/// maxima of two windows of `window_s`, one at the middle and one at the end (as
/// [`simulated_growth`] reads a sampled loop).
fn rk4_growth(a: &Mat<f64>, max_abs: f64, seconds: f64, window_s: f64) -> f64 {
    let n = a.nrows();
    let mut h = 0.5 / max_abs;
    let ha = a * faer::Scale(h);
    let mut term = Mat::<f64>::identity(n, n);
    let mut p = Mat::<f64>::identity(n, n);
    for k in 1..=4 {
        term = &term * &ha * faer::Scale(1.0 / k as f64);
        p += &term;
    }
    while 2.0 * h <= 1e-3 {
        p = &p * &p;
        h *= 2.0;
    }
    let mut x = Mat::<f64>::from_fn(n, 1, |i, _| ((i * 7919 % 113) as f64 / 113.0) - 0.5);
    let steps = (seconds / h).round() as usize;
    let win = ((window_s / h).round() as usize).max(1);
    let (mid, end) = (steps / 2, steps);
    let (mut log_scale, mut w1, mut w2) = (0.0, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for step in 1..=steps {
        let xn = &p * &x;
        let norm = xn.norm_l2();
        log_scale += norm.ln();
        x = xn * faer::Scale(1.0 / norm);
        if step > mid - win && step <= mid {
            w1 = w1.max(log_scale);
        }
        if step > end - win {
            w2 = w2.max(log_scale);
        }
    }
    (w2 - w1) / ((end - mid) as f64 * h)
}

/// PID + LQG as the DSP runs it at twice the file's rate, at the top speed, on the converged
/// whole rotor: the simulated rate equals the eigenvalues' `ln|z|/T` to 1 %.
#[test]
fn lqg_at_twice_the_rate_equals_the_growth_of_a_linear_simulation() {
    for path in EXAMPLES {
        let mut spec = ambrotor::input::load(path).unwrap();
        LoopAsBuilt::apply(&mut spec, false);
        let study = Study::new(spec);
        let design = study.design(&[0.0, 200.0, 400.0]).unwrap();
        let w = design.analyses.whole_rotor.as_ref().unwrap();
        let rate = 2.0 / w.sample_time_s.expect("sampled as built");
        let zeta = study.spec.erom.damping_ratio;
        let rotor = ModalRotor::new(study.model(), w.plane_modes, zeta).unwrap();
        let spec = at_rate(path, rate);
        let d = Designer::new(&spec, study.erom().unwrap(), &spec.controller.design).unwrap();
        let (g, ts) = d.loop_plant_as_built(Some(&rotor), 400.0).unwrap();
        assert_eq!(ts, Some(1.0 / rate));
        let s = &design.synthesis;
        let k = d
            .lqg_loop_controller(400.0, s.lq.weight, &s.recovery.estimator)
            .unwrap();
        let sigma = eigen_growth(&d, &rotor, 400.0, &k);
        let sim = simulated_growth(&g, &k, 1.0 / rate, 8.0, 0.2);
        eprintln!("{path} PID+LQG at {rate} Hz: simulated {sim} 1/s, eigenvalues {sigma} 1/s");
        assert!(
            (sim - sigma).abs() <= 0.01 * sigma.abs(),
            "{path} PID+LQG at {rate} Hz: simulated {sim} 1/s vs verdict {sigma} 1/s"
        );
    }
}

/// PID + LQ's verdict (the design model's Campbell point, ideal) at rest, 200 and 400 Hz, for
/// the design at the file's rate and at twice it: the loop rebuilt from the design's weight
/// is the verdict's (largest `Re λ` to 1e-9), and its RK4 simulation decays at that rate to
/// 1 %.
#[test]
fn lq_verdict_equals_the_decay_of_a_linear_simulation() {
    for path in EXAMPLES {
        let mut spec = ambrotor::input::load(path).unwrap();
        let lab = LoopAsBuilt::apply(&mut spec, false);
        let file_rate = lab.sample_rate_hz.expect("sampled as built");
        for rate in [file_rate, 2.0 * file_rate] {
            let mut spec = at_rate(path, rate);
            LoopAsBuilt::apply(&mut spec, false);
            let study = Study::new(spec);
            let speeds = [0.0, 200.0, 400.0];
            let design = study.design(&speeds).unwrap();
            let spec = &study.spec;
            let d = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
            let s = &design.synthesis;
            for point in &design.analyses.campbell_lq {
                let a = d.augmented(point.speed_hz).unwrap();
                let (k, _) = d.scheduled(&a, s.lq.weight, &s.recovery.estimator).unwrap();
                let closed = a.closed(Some(&k));
                let (balanced, re, big) = spectrum(&closed);
                assert!(
                    (re - point.max_real).abs() <= 1e-9 * point.max_real.abs().max(1.0),
                    "{path} at {rate} Hz, {} Hz: rebuilt {re} vs verdict {}",
                    point.speed_hz,
                    point.max_real
                );
                // 20 s: on the UFU rig at rest a pole close to the dominant one had not
                // faded in 2.4 s (−17.4 1/s simulated against −16.5).
                let sim = rk4_growth(&balanced, big, 20.0, 1.0);
                eprintln!(
                    "{path} PID+LQ at {rate} Hz, {} Hz: simulated {sim} 1/s, verdict {re} 1/s",
                    point.speed_hz
                );
                assert!(
                    (sim - re).abs() <= 0.01 * re.abs(),
                    "{path} PID+LQ at {rate} Hz, {} Hz: simulated {sim} vs verdict {re}",
                    point.speed_hz
                );
            }
        }
    }
}
