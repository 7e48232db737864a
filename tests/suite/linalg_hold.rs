//! The zero-order-hold integrals of several inputs from one augmented exponential
//! (`linalg::expm::hold_integrals`), and the sampled plant with input delays built on them
//! (`control::zoh_with_delays`), against closed forms.

use ambrotor::control::zoh_with_delays;
use ambrotor::linalg::expm::hold_integrals;
use ambrotor::statespace::StateSpace;
use faer::Mat;

/// `A = [[0, w], [−w, 0]]`, `B = [I, b]`: `e^{Ah}` is the rotation by `wh` and
/// `∫₀^h e^{As} ds = [[sin wh, 1 − cos wh], [cos wh − 1, sin wh]] / w`, applied to each column.
/// Entries of order one from libm's sin/cos and a degree-13 Padé approximant after at most a
/// few squarings: 1e-14 absolute.
#[test]
fn hold_integrals_of_a_rotation_for_three_inputs() {
    let (w, h) = (3.0_f64, 0.7_f64);
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => w,
        (1, 0) => -w,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 3, |i, j| match (i, j) {
        (0, 0) | (1, 1) => 1.0,
        (0, 2) => 0.4,
        (1, 2) => -1.5,
        _ => 0.0,
    });
    let (phi, gamma) = hold_integrals(a.as_ref(), b.as_ref(), h).unwrap();
    let (s, c) = ((w * h).sin(), (w * h).cos());
    let rot = [[c, s], [-s, c]];
    let int = [[s / w, (1.0 - c) / w], [(c - 1.0) / w, s / w]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((phi[(i, j)] - rot[i][j]).abs() < 1e-14, "Φ[{i},{j}]");
        }
        for k in 0..3 {
            let want: f64 = (0..2).map(|j| int[i][j] * b[(j, k)]).sum();
            assert!((gamma[(i, k)] - want).abs() < 1e-14, "Γ[{i},{k}]");
        }
    }
    assert!(hold_integrals(a.as_ref(), Mat::<f64>::zeros(3, 1).as_ref(), h).is_err());
}

/// `ẋ = a x + Σ_j b_j u_j(t − τ_j)`, `y = x`, with three inputs whose delays share no fraction
/// of the sample (0, 0.3 T and 1.6 T). A unit sample on input `j` at `k = 0`, held over
/// `[τ_j, τ_j + T)`, gives the closed form `x(t) = b_j ∫ e^{a(t − s)} ds` over that interval
/// up to `t`; the sampled plant's pulse response must equal it at every sample. The state is of
/// order one and each step a few roundings: 1e-13 absolute.
#[test]
fn delayed_inputs_with_different_fractions_give_the_exact_pulse_response() {
    let (a, t) = (-40.0_f64, 0.01_f64);
    let b = [1.0, -2.0, 0.5];
    let delays = [0.0, 0.3 * t, 1.6 * t];
    let sys = StateSpace::new(
        Mat::from_fn(1, 1, |_, _| a),
        Mat::from_fn(1, 3, |_, j| b[j]),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 3),
        None,
    )
    .unwrap();
    let d = zoh_with_delays(&sys, t, &delays).unwrap();
    let n = d.nstates();
    for j in 0..3 {
        let mut x = Mat::<f64>::zeros(n, 1);
        for k in 0..12 {
            let tk = k as f64 * t;
            let (lo, hi) = (delays[j], (delays[j] + t).min(tk));
            let want = if tk <= lo {
                0.0
            } else {
                b[j] * ((a * (tk - lo)).exp() - (a * (tk - hi)).exp()) / a
            };
            let y: f64 = (0..n).map(|i| d.c()[(0, i)] * x[(i, 0)]).sum::<f64>()
                + if k == 0 { d.d()[(0, j)] } else { 0.0 };
            assert!(
                (y - want).abs() < 1e-13,
                "input {j}, sample {k}: {y} vs {want}"
            );
            let u = if k == 0 { 1.0 } else { 0.0 };
            x = Mat::from_fn(n, 1, |r, _| {
                (0..n).map(|i| d.a()[(r, i)] * x[(i, 0)]).sum::<f64>() + d.b()[(r, j)] * u
            });
        }
    }
}
