//! Filtered LQ vibration control on the augmented system (eq. 30-33) and its realisable version.
//!
//! *LQ*: on the PID-closed system `(A − B_U C, B_U)`, minimise `∫ Xᵀ Q X + Uᵀ R U` with
//! `Q = w · diag(μ_r ω_r², μ_r)` on the elastic modal displacements and velocities of the plant
//! (their strain and kinetic energies) and `R = r I`: `K = R⁻¹ B_Uᵀ X` from the CARE
//! (`linalg::care`). The loop becomes `U = −(C + K) X`.
//!
//! *LQG*: the plant states are not measured. A Kalman filter on the axis sensor signals,
//! `x̂̇ = A_p x̂ + B_i i + L (y − C_p x̂)`, `L = P C_pᵀ V⁻¹` from the dual CARE with process noise
//! `W = σ_f² B_d B_dᵀ` (forces at the AMB stations) and sensor noise `V = σ_y² I`, replaces `x_p`
//! in the LQ term: `U = −y − K_fh X_fh − K_p x̂`.

use super::augmented::Augmented;
use crate::erom::LinearErom;
use crate::linalg::care::lqr;
use crate::linalg::CareError;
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

/// The plant-state offsets of the elastic coordinates and their weights `(index, weight)`.
pub fn elastic_weights(
    aug: &Augmented,
    lin: &LinearErom,
    modal: &[(f64, f64)],
) -> Vec<(usize, f64)> {
    let off = aug.n_f + aug.n_h;
    let ndof = lin.n_dof();
    let p = ndof / 2;
    let mut w = Vec::new();
    for plane in 0..2 {
        for (r, (mu, omega)) in modal.iter().enumerate() {
            let q = off + plane * p + 2 + r;
            w.push((q, mu * omega * omega));
            w.push((q + ndof, *mu));
        }
    }
    w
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
    let care = lqr(a.as_ref(), b.as_ref(), q.as_ref(), rm.as_ref())?;
    Ok(LqDesign {
        k: care.k,
        residual: care.residual,
        weight,
    })
}

/// The Kalman gain `L` of the plant part of `aug` (designed on `design`, the augmented system
/// at the design speed), with force noise `sigma_f` (N) and sensor noise `sigma_y` (m).
pub fn kalman_gain(
    design: &Augmented,
    sigma_f: f64,
    sigma_y: f64,
) -> Result<(Mat<f64>, f64), CareError> {
    let off = design.n_f + design.n_h;
    let np = design.n_p;
    let ap = design.a.submatrix(off, off, np, np).to_owned();
    let cp = design.c.submatrix(0, off, design.c.nrows(), np).to_owned();
    let bd = design
        .b_d
        .submatrix(off, 0, np, design.b_d.ncols())
        .to_owned();
    let w = &bd * bd.transpose() * (sigma_f * sigma_f);
    let ny = cp.nrows();
    let v = Mat::from_fn(ny, ny, |i, j| if i == j { sigma_y * sigma_y } else { 0.0 });
    let care = lqr(ap.transpose(), cp.transpose(), w.as_ref(), v.as_ref())?;
    // care.k = V⁻¹ C P  →  L = (V⁻¹ C P)ᵀ = P Cᵀ V⁻¹
    Ok((care.k.transpose().to_owned(), care.residual))
}

/// The LQG closed loop at the speed of `aug` (states `(X, x̂)`), with the observer `l` and the
/// observer model `model` (the augmented system at the design speed).
pub fn lqg_closed(aug: &Augmented, model: &Augmented, k: &Mat<f64>, l: &Mat<f64>) -> Mat<f64> {
    let n = aug.n_states();
    let off = aug.n_f + aug.n_h;
    let np = aug.n_p;
    let mut k_fh = k.clone();
    for i in 0..k.nrows() {
        for j in off..n {
            k_fh[(i, j)] = 0.0;
        }
    }
    let k_p = k.submatrix(0, off, k.nrows(), np).to_owned();
    let top_left = aug.closed(Some(&k_fh));
    let top_right = -(&aug.b_u * &k_p);
    let ap_m = model.a.submatrix(off, off, np, np).to_owned();
    let cp_m = model.c.submatrix(0, off, model.c.nrows(), np).to_owned();
    let drive = model.a.submatrix(off, 0, np, off).to_owned(); // B_i (D_h C_f, C_h)
    let cp = aug.c.submatrix(0, off, aug.c.nrows(), np).to_owned();
    let lc = l * &cp;
    let obs = &ap_m - l * &cp_m;
    let mut a = Mat::zeros(n + np, n + np);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = top_left[(i, j)];
        }
        for j in 0..np {
            a[(i, n + j)] = top_right[(i, j)];
        }
    }
    for i in 0..np {
        for j in 0..off {
            a[(n + i, j)] = drive[(i, j)];
        }
        for j in 0..np {
            a[(n + i, off + j)] = lc[(i, j)];
            a[(n + i, n + j)] = obs[(i, j)];
        }
    }
    a
}
