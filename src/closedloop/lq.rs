//! Filtered LQ vibration control on the augmented system (eq. 30-33) and its realisable version.
//!
//! *LQ*: on the PID-closed system `(A − B_U C, B_U)`, minimise `∫ Xᵀ Q X + Uᵀ R U` with
//! `Q = w · diag(μ_r ω_r², μ_r)` on the elastic modal displacements and velocities of the plant
//! (their strain and kinetic energies) and `R = r I`: `K = R⁻¹ B_Uᵀ X` from the CARE
//! (`linalg::care`). The loop becomes `U = −(C + K) X`.
//!
//! *LQG*: the plant states are not measured. A Kalman filter on the axis sensor signals,
//! `x̂̇ = A_p x̂ + B_i i + L (y − C_p x̂)` (`super::lqg`: noise model and loop-transfer recovery),
//! replaces `x_p` in the LQ term: `U = −y − K_fh X_fh − K_p x̂`.

use super::augmented::Augmented;
use super::lqg::plant_part;
use crate::erom::{Direction, LinearErom};
use crate::linalg::care::Care;
use crate::linalg::CareError;
use crate::plant::velocity_state;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;

/// An LQ design.
#[derive(Clone, Debug)]
pub struct LqDesign {
    /// `K`, one row per axis, one column per augmented state.
    pub k: Mat<f64>,
    /// Relative residual of the Riccati equation.
    pub residual: f64,
    pub weight: f64,
}

/// The elastic modal displacements and velocities of the plant, found by name in `aug`, and
/// their weights `(index, weight)`: `μ_r ω_r²` (strain energy) and `μ_r` (kinetic energy).
/// `modal`: `(μ_r, ω_r)` per retained mode, modal mass kg and frequency rad/s.
pub fn elastic_weights(
    aug: &Augmented,
    modal: &[(f64, f64)],
) -> Result<Vec<(usize, f64)>, StateSpaceError> {
    let mut w = Vec::new();
    for dir in [Direction::X, Direction::Y] {
        for (r, (mu, omega)) in modal.iter().enumerate() {
            let q = LinearErom::modal_coordinate(dir, r);
            w.push((aug.state_index(&q)?, mu * omega * omega));
            w.push((aug.state_index(&velocity_state(&q))?, *mu));
        }
    }
    Ok(w)
}

/// The LQ problem `(A − B_U C, B_U, Q, R)` with `Q = weight · diag(...)`, `R = r I`.
pub fn lq_problem(aug: &Augmented, weights: &[(usize, f64)], weight: f64, r: f64) -> [Mat<f64>; 4] {
    let n = aug.n_states();
    let mut q = Mat::zeros(n, n);
    for &(i, w) in weights {
        q[(i, i)] = weight * w;
    }
    let m = aug.b_u.ncols();
    let rm = Mat::from_fn(m, m, |i, j| if i == j { r } else { 0.0 });
    [aug.closed(None), aug.b_u.clone(), q, rm]
}

/// LQ gain on the PID-closed augmented system with `Q = weight · diag(...)`, `R = r I`.
pub fn design_lq(
    aug: &Augmented,
    weights: &[(usize, f64)],
    weight: f64,
    r: f64,
) -> Result<LqDesign, CareError> {
    let [a, b, q, rm] = lq_problem(aug, weights, weight, r);
    let care = Care::solve(a.as_ref(), b.as_ref(), q.as_ref(), rm.as_ref())?;
    Ok(LqDesign {
        k: care.k,
        residual: care.residual,
        weight,
    })
}

/// The LQG closed loop at the speed of `aug`, states `(X, x̂)`, from the disturbance inputs to the
/// axis sensor signals. The observer runs on `model` (the augmented system at the design speed)
/// and is driven by the axis currents `i = C_i X + D_i U` and the sensor signals `y = C X`:
///
/// ```text
/// U = −y − K_c X − K_p x̂                      (K_c: K on the controller-side states, K_p: on the plant's)
/// Ẋ  = (A − B_U (C + K_c)) X − B_U K_p x̂
/// x̂̇ = (B_i C_i − B_i D_i (C + K_c) + L C) X + (A_p − L C_p − B_i D_i K_p) x̂
/// ```
pub fn lqg_closed(
    aug: &Augmented,
    model: &Augmented,
    k: &Mat<f64>,
    l: &Mat<f64>,
) -> Result<StateSpace, StateSpaceError> {
    let n = aug.n_states();
    let ps = &aug.plant_states;
    let np = ps.len();
    let mut k_c = k.clone();
    for i in 0..k.nrows() {
        for &j in ps {
            k_c[(i, j)] = 0.0;
        }
    }
    let k_p = Mat::from_fn(k.nrows(), np, |i, j| k[(i, ps[j])]);
    let (ap_m, cp_m, _) = plant_part(model);
    let ck = &aug.c + &k_c;
    let top_left = &aug.a - &aug.b_u * &ck;
    let top_right = -(&aug.b_u * &k_p);
    let bi_di = &model.b_i * &model.d_i;
    let bottom_left = &model.b_i * &model.c_i - &bi_di * &ck + l * &aug.c;
    let bottom_right = &ap_m - l * &cp_m - &bi_di * &k_p;
    let a = Mat::from_fn(n + np, n + np, |i, j| match (i < n, j < n) {
        (true, true) => top_left[(i, j)],
        (true, false) => top_right[(i, j - n)],
        (false, true) => bottom_left[(i - n, j)],
        (false, false) => bottom_right[(i - n, j - n)],
    });
    let nd = aug.b_d.ncols();
    let b = Mat::from_fn(n + np, nd, |i, j| if i < n { aug.b_d[(i, j)] } else { 0.0 });
    let ny = aug.c.nrows();
    let c = Mat::from_fn(ny, n + np, |i, j| if j < n { aug.c[(i, j)] } else { 0.0 });
    let mut states = aug.states.clone();
    states.extend(ps.iter().map(|&j| format!("hat_{}", aug.states[j])));
    let outputs: Vec<String> = aug.system.outputs()[..ny].to_vec();
    StateSpace::new(a, b, c, Mat::zeros(ny, nd), None)?
        .with_state_names(&states)?
        .with_input_names(&aug.disturbances)?
        .with_output_names(&outputs)
}
