//! The Hermitian banded `L D Lᴴ` (`linalg/herm_band.rs`) on the dynamic stiffness
//! `Q(ω) = K − ω² M + i ω Ω G` of an anisotropic undamped rotor: its factors solve `Q`, and its
//! inertia is the dense eigenvalue count of `Q(ω)` and the number of the rotor's roots below `ω`.

use crate::common::*;
use crate::modal_roots::{bearing_pair, DISK, TIMOSHENKO};
use ambrotor::fe::{DynamicStiffness, FeModel};
use ambrotor::linalg::herm_band::{HermBand, HermLdlt};
use ambrotor::modal::ReducedRotor;
use faer::{c64, Side};
use std::f64::consts::PI;

/// A 0.6 m × 50 mm shaft of 12 elements with a disk on anisotropic undamped bearings.
fn anisotropic() -> FeModel {
    model(&shaft(
        0.6,
        0.05,
        12,
        TIMOSHENKO,
        &format!("{DISK}{}", bearing_pair("kxx = 2e7\nkyy = 1.2e7")),
    ))
}

/// `Q(ω)` at spin `speed` as a Hermitian band, from the model's banded K, M and G.
fn q_band(m: &FeModel, speed: f64, w: f64) -> HermBand {
    let d = DynamicStiffness::new(m, speed).unwrap();
    let (n, kd) = (d.n_dof(), d.bandwidth().0);
    let mut q = HermBand::zeros(n, kd);
    for i in 0..n {
        for j in i.saturating_sub(kd)..=i {
            let (k, mass, g) = d.parts(i, j);
            let im = if i > j { w * g } else { 0.0 };
            q.add(i, j, c64::new(k - w * w * mass, im));
        }
    }
    q
}

/// At 0, 200 and 800 Hz spin and shifts between and beside the roots: the negative pivots of
/// `L D Lᴴ` equal the negative eigenvalues of the dense `Q(ω)` (faer's Hermitian eigen-solve)
/// and the exact reduction's roots in `(0, ω)`; the factors solve `Q x = b` to 1e-9 relative
/// (`Q` is indefinite and near-singular next to a root: condition up to ~1e5).
#[test]
fn inertia_of_q_counts_the_roots() {
    let m = anisotropic();
    let exact = ReducedRotor::new(&m, None).unwrap();
    let mut f = HermLdlt::default();
    for speed_hz in [0.0, 200.0, 800.0] {
        let speed = 2.0 * PI * speed_hz;
        let roots: Vec<f64> = exact
            .solve_without_shapes(speed)
            .unwrap()
            .modes
            .iter()
            .map(|r| r.eigenvalue.im)
            .collect();
        let mut checked = 0;
        for pair in roots.windows(2).take(8) {
            let w = 0.5 * (pair[0] + pair[1]);
            let q = q_band(&m, speed, w);
            f.factor(&q);
            assert!(f.growth() < 1e6, "growth {}", f.growth());
            let dense = q
                .to_dense()
                .self_adjoint_eigenvalues(Side::Lower)
                .unwrap()
                .iter()
                .filter(|&&v| v < 0.0)
                .count();
            let below = roots.iter().filter(|&&r| r < w).count();
            assert_eq!(f.negative_pivots(), dense, "{speed_hz} Hz, ω {w}");
            assert_eq!(f.negative_pivots(), below, "{speed_hz} Hz, ω {w}");
            let b: Vec<c64> = (0..q.n())
                .map(|i| c64::new((i as f64).sin(), (i as f64).cos()))
                .collect();
            let mut x = b.clone();
            f.solve_in_place(&mut x);
            let mut qx = vec![c64::new(0.0, 0.0); q.n()];
            q.mul_into(&x, &mut qx);
            let r = qx
                .iter()
                .zip(&b)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(
                r < 1e-9 * b.iter().map(|v| v.norm()).fold(0.0, f64::max),
                "{r}"
            );
            checked += 1;
        }
        assert!(checked >= 6, "{speed_hz} Hz: {checked}");
    }
}
