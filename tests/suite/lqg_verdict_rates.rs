//! PID + LQ's verdict against a linear simulation of the same loop, on the third example rotor
//! (the compressor: 10 kHz DSP, 50 µs delay), for its design at the file's DSP rate and at
//! twice it. PID + LQ feeds back the design model's full state, so its verdict is the design
//! model's (the EROM with the scheduled LQ gain, ideal, continuous): the largest `Re λ` of its
//! closed-loop Campbell point at each speed. Here the same loop, rebuilt from the design's LQ
//! weight, is stepped in time by its exact transition matrix `Φ = e^{A h}` (`linalg::expm`,
//! not the eigen-solver) from a generic initial state, and its decay rate read from the norm
//! of the state: `ln(max‖x‖ over the last window / max‖x‖ over the window at the middle)`
//! over the time between them. After the other poles have faded relative to the dominant one
//! this is the dominant pole's `Re λ`. Tolerance 1 % of the rate: the windowed maximum of an
//! oscillating mode's norm is read to within `1/(window · |Re λ|)` of a period's modulation
//! (windows of 1 s, rates of 10 1/s and more), the neighbouring poles' share has decayed by
//! `e^{−Δσ · 10 s}`; a wrong loop (a sign, a missing gain, another weight) is off by far more.

use ambrotor::closedloop::Designer;
use ambrotor::control::LoopAsBuilt;
use ambrotor::study::Study;
use faer::Mat;

/// The decay (growth) rate, 1/s, of `ẋ = A x` (`a` balanced, `max_abs` its largest `|λ|`)
/// stepped for `seconds` by `Φ = e^{A h}` from a generic initial state: `Φ` at
/// `h = 0.5 / max_abs` (where the series is accurate), squared until `h` spans about a
/// millisecond; the log-norm (renormalised every step) between the maxima of the windows of
/// `window_s` at the middle and at the end.
fn stepped_rate(a: &Mat<f64>, max_abs: f64, seconds: f64, window_s: f64) -> f64 {
    let n = a.nrows();
    let mut h = 0.5 / max_abs;
    let mut phi = ambrotor::linalg::expm::expm((a * faer::Scale(h)).as_ref());
    while 2.0 * h <= 1e-3 {
        phi = &phi * &phi;
        h *= 2.0;
    }
    let steps = (seconds / h).round() as usize;
    let window = ((window_s / h).round() as usize).max(1);
    let mut x = Mat::<f64>::from_fn(n, 1, |i, _| ((i * 2654435761 % 1009) as f64 / 1009.0) - 0.5);
    let (mut log_norm, mut at_mid, mut at_end) = (0.0, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for step in 1..=steps {
        x = &phi * &x;
        let norm = x.norm_l2();
        log_norm += norm.ln();
        x = &x * faer::Scale(1.0 / norm);
        if (steps / 2 + 1 - window..=steps / 2).contains(&step) {
            at_mid = at_mid.max(log_norm);
        }
        if step > steps - window {
            at_end = at_end.max(log_norm);
        }
    }
    (at_end - at_mid) / ((steps - steps / 2) as f64 * h)
}

/// The compressor's PID + LQ at 0, 200 and 400 Hz, designed at 10 kHz and at 20 kHz: the loop
/// rebuilt from the design's weight is the verdict's (largest `Re λ` to 1e-9 relative), and it
/// decays in a linear simulation at the verdict's rate to 1 %.
#[test]
fn compressor_lq_verdict_equals_a_linear_simulation_at_two_rates() {
    for rate in [10_000.0, 20_000.0] {
        let mut spec = ambrotor::input::load("examples/compressor.toml").unwrap();
        spec.controller.radial.chain.sample_rate_hz = Some(rate);
        LoopAsBuilt::apply(&mut spec, false);
        let study = Study::new(spec);
        let design = study.design(&[0.0, 200.0, 400.0]).unwrap();
        let spec = &study.spec;
        let d = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
        let s = &design.synthesis;
        assert_eq!(design.analyses.campbell_lq.len(), 3);
        for point in &design.analyses.campbell_lq {
            let a = d.augmented(point.speed_hz).unwrap();
            let (k, _) = d.scheduled(&a, s.lq.weight, &s.recovery.estimator).unwrap();
            let closed = a.closed(Some(&k));
            let balanced = ambrotor::linalg::balance::balance(closed.as_ref())
                .unwrap()
                .matrix;
            let ev = ambrotor::linalg::balance::balanced_eigenvalues(closed.as_ref()).unwrap();
            let re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
            let max_abs = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
            let (want, s_hz) = (point.max_real, point.speed_hz);
            assert!(
                (re - want).abs() <= 1e-9 * want.abs().max(1.0),
                "at {rate} Hz, {s_hz} Hz: rebuilt {re} vs verdict {want}"
            );
            let sim = stepped_rate(&balanced, max_abs, 20.0, 1.0);
            eprintln!("compressor PID+LQ at {rate} Hz, {s_hz} Hz: simulated {sim}, verdict {want}");
            assert!(
                (sim - want).abs() <= 0.01 * want.abs(),
                "at {rate} Hz, {s_hz} Hz: simulated {sim} 1/s vs verdict {want} 1/s"
            );
        }
    }
}
