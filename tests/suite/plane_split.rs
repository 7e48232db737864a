//! The plane split of the full dynamic stiffness (`DynamicStiffness::split_planes`, used by the
//! full complex form of `modal/pencil.rs`): when `D(ω) = K − ω² M + i ω (C + Ω G)` does not
//! couple the x plane `(x, φ)` and the y plane `(y, ψ)` (at rest, supports without cross terms),
//! each plane's band is factored on its own. The split is offered exactly then, and its solves
//! equal a dense LU solve of the whole `D(ω)`. (The roots refined through it are checked against
//! the dense exact reduction by `modal_roots::refined_roots_equal_the_exact_reduction`, damped
//! rotor at 0 Hz, 1e-10.)

use crate::common::*;
use crate::fe_harmonic::dense_dynamic_stiffness;
use crate::modal_roots::{bearing_pair, DISK, TIMOSHENKO};
use ambrotor::fe::{DynamicStiffness, FeModel};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// A 0.6 m × 50 mm shaft of 30 elements with a disk on two bearings `k`.
fn rotor(k: &str) -> FeModel {
    model(&shaft(
        0.6,
        0.05,
        30,
        TIMOSHENKO,
        &format!("{DISK}{}", bearing_pair(k)),
    ))
}

const DAMPED: &str = "kxx = 2e7\nkyy = 1.2e7\ncxx = 800.0\ncyy = 500.0";

/// Split at rest on damped anisotropic supports; not when the rotor spins (the gyroscopic
/// matrix couples the planes) nor at rest when a support couples them (`kxy`, `cxy`).
#[test]
fn planes_split_only_when_uncoupled() {
    let m = rotor(DAMPED);
    assert!(DynamicStiffness::new(&m, 0.0)
        .unwrap()
        .split_planes()
        .is_some());
    assert!(DynamicStiffness::new(&m, 2.0 * PI * 100.0)
        .unwrap()
        .split_planes()
        .is_none());
    for cross in ["kxy = 1e6\nkyx = 1e6", "cxy = 30.0"] {
        let m = rotor(&format!("{DAMPED}\n{cross}"));
        assert!(
            DynamicStiffness::new(&m, 0.0)
                .unwrap()
                .split_planes()
                .is_none(),
            "{cross}"
        );
    }
}

/// The split solves `D(ω) x = b` as a dense LU of the whole `D(ω)` does, to 1e-10 relative
/// (round-off of two different factorisations of a matrix with a condition up to ~1e5 near the
/// resonances tried; measured 2e-14 to 3.9e-13), at frequencies below, between and above the
/// roots.
#[test]
fn split_solves_equal_the_dense_solve() {
    let m = rotor(DAMPED);
    let d = DynamicStiffness::new(&m, 0.0).unwrap();
    let planes = d.split_planes().unwrap();
    let n = d.n_dof();
    let b: Vec<c64> = (0..n)
        .map(|i| c64::new((i as f64 * 0.37).sin(), (i % 7) as f64 - 3.0))
        .collect();
    for w in [0.0, 2.0 * PI * 150.0, 2.0 * PI * 1234.5, 2.0 * PI * 5000.0] {
        let mut x = vec![c64::new(0.0, 0.0); n];
        for (p, plane) in planes.iter().enumerate() {
            let mut xp: Vec<c64> = (0..n / 2).map(|l| b[2 * l + p]).collect();
            plane.factor(w).unwrap().solve_in_place(&mut xp);
            for (l, v) in xp.into_iter().enumerate() {
                x[2 * l + p] = v;
            }
        }
        let dense = dense_dynamic_stiffness(&m, 0.0, w);
        let rhs = Mat::from_fn(n, 1, |i, _| b[i]);
        let reference = dense.partial_piv_lu().solve(&rhs);
        let scale = (0..n).map(|i| reference[(i, 0)].norm()).fold(0.0, f64::max);
        let err = (0..n)
            .map(|i| (x[i] - reference[(i, 0)]).norm())
            .fold(0.0, f64::max)
            / scale;
        eprintln!("split vs dense LU at ω = {w:.1} rad/s: {err:e}");
        assert!(err < 1e-10, "ω {w}: {err:e}");
    }
}
