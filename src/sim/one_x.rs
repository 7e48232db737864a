//! The least-squares 1× fit of a recorded signal over whole revolutions of the rotor angle
//! `θ(t) = 2π ∫ Ω dt`: `v(t) ≈ c + a cos θ + b sin θ`, the phasor `P = a − j b` (so
//! `v = c + |P| cos(θ + arg P)`) and the RMS of the residual. One fit for the verdict of a
//! constant-speed run ([`super::verdict`]) and the 1× windows of a study
//! (`crate::study::steady`).

use super::History;
use crate::linalg::gauss::{cholesky_in_place, cholesky_solve_in_place};
use faer::c64;
use std::f64::consts::PI;

/// The rotor angle at every recorded sample, rad (trapezoidal in the measured speed).
pub fn rotor_angle(h: &History) -> Vec<f64> {
    let mut theta = Vec::with_capacity(h.len());
    let mut acc = 0.0;
    for k in 0..h.len() {
        if k > 0 {
            let dt = h.time_s[k] - h.time_s[k - 1];
            acc += PI * (h.speed_hz[k] + h.speed_hz[k - 1]) * dt;
        }
        theta.push(acc);
    }
    theta
}

/// The least-squares 1× fit of `v` over samples `a..b` (module doc): `(P, RMS residual)`.
pub fn fit(v: &[f64], theta: &[f64], (a, b): (usize, usize)) -> Option<(c64, f64)> {
    let mut m = [0.0; 9];
    let mut rhs = [0.0; 3];
    for k in a..b {
        let basis = [theta[k].cos(), theta[k].sin(), 1.0];
        for i in 0..3 {
            rhs[i] += basis[i] * v[k];
            for j in 0..3 {
                m[3 * i + j] += basis[i] * basis[j];
            }
        }
    }
    cholesky_in_place(&mut m, 3, 1e-12)?;
    cholesky_solve_in_place(&m, 3, &mut rhs);
    let [ca, sb, c0] = rhs;
    let ss: f64 = (a..b)
        .map(|k| (v[k] - ca * theta[k].cos() - sb * theta[k].sin() - c0).powi(2))
        .sum();
    Some((c64::new(ca, -sb), (ss / (b - a) as f64).sqrt()))
}
