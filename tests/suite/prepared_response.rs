//! The loop's frequency responses evaluated once per loop: `PreparedResponse` (one Hessenberg
//! reduction for any number of calls) and `LoopTransfer::axis_sensitivities` (the sensitivity
//! matrix once for all axes) against the closed forms of two decoupled 1-DOF AMBs under PID, and
//! against the per-call paths they replace (the same arithmetic, so equal bit for bit).

use super::control_laws::{grid, jw, one_dof, pid, plant_tf, KI, KS, M};
use ambrotor::control::SignalChain;
use ambrotor::control::{block_diagonal, LoopTransfer};
use ambrotor::statespace::{PreparedResponse, StateSpace};
use faer::{c64, Mat};
use std::f64::consts::PI;

/// Mass of the second axis, kg: a second, different loop `k_i/(m₂ s² − k_s)` beside the first.
const M2: f64 = 7.0;

/// `one_dof` with the mass `M2`: its acceleration row scaled by `M / M2`.
fn second_axis() -> StateSpace {
    let one = one_dof();
    let row = |i: usize| if i == 1 { M / M2 } else { 1.0 };
    let a = Mat::from_fn(2, 2, |i, j| row(i) * one.a()[(i, j)]);
    let b = Mat::from_fn(2, 1, |i, j| row(i) * one.b()[(i, j)]);
    StateSpace::new(a, b, one.c().to_owned(), one.d().to_owned(), None).unwrap()
}

fn two_axes() -> LoopTransfer {
    let plant = one_dof().append(&second_axis()).unwrap();
    let c = pid().state_space().unwrap();
    let controller = block_diagonal(&[c.clone(), c]).unwrap();
    LoopTransfer::new(&plant, &controller, &SignalChain::analog_loop(Vec::new())).unwrap()
}

/// A prepared system gives `StateSpace::freqresp`'s numbers exactly, on a grid and then at single
/// frequencies, and the closed form `k_i/(m s² − k_s)` to 1e-12 relative (a 2-state solve).
#[test]
fn prepared_response_equals_freqresp_and_the_closed_form() {
    let sys = one_dof();
    let prepared = PreparedResponse::new(&sys);
    let hz = grid(1.0, 1.0e4, 41);
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    let once = prepared.freqresp(&w).unwrap();
    assert_eq!(once, sys.freqresp(&w).unwrap());
    for (k, (&f, &wk)) in hz.iter().zip(&w).enumerate() {
        let single = prepared.freqresp(&[wk]).unwrap();
        assert_eq!(single.data[0], once.data[k]);
        let g = single.data[0][(0, 0)];
        let exact = plant_tf(jw(f));
        assert!(
            (g - exact).norm() <= 1e-12 * exact.norm(),
            "{f} Hz: {g} vs {exact}"
        );
    }
    assert!(prepared.freqresp(&[f64::NAN]).is_err());
}

/// `S_kk` of both axes from one sensitivity matrix: bit for bit `axis_sensitivity` axis by axis,
/// and `1/(1 + P_k C)` of each decoupled loop to 1e-11 relative from 1 Hz to 10 kHz (a 4 × 4
/// complex inverse on top of the responses, around |S| ≤ 2).
#[test]
fn axis_sensitivities_equal_each_axis_and_the_closed_form() {
    let lt = two_axes();
    let hz = grid(1.0, 1.0e4, 61);
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    let all = lt.axis_sensitivities(&w).unwrap();
    assert_eq!(all.len(), 2);
    for (k, mass) in [(0, M), (1, M2)] {
        assert_eq!(all[k], lt.axis_sensitivity(k, &w).unwrap());
        for (f, s) in hz.iter().zip(&all[k]) {
            let p = c64::new(KI, 0.0) / (jw(*f) * jw(*f) * mass - KS);
            let exact = c64::new(1.0, 0.0) / (c64::new(1.0, 0.0) + p * pid().transfer(jw(*f)));
            assert!(
                (s - exact).norm() <= 1e-11 * exact.norm(),
                "axis {k}, {f} Hz: {s} vs {exact}"
            );
        }
        let loops = lt.axis_loop(k, &w).unwrap();
        for (l, s) in loops.iter().zip(&all[k]) {
            assert_eq!(*l, LoopTransfer::loop_of_sensitivity(*s));
        }
    }
}
