//! The undamped, non-rotating modes of one lateral plane: `(K_p + K_s) φ = ω² M_p φ`, with `K_s`
//! the isotropic part of the supports. Solved by Cholesky of `M_p = L Lᵀ` and a self-adjoint
//! eigen-solve of `L⁻¹ (K_p + K_s) L⁻ᵀ` (faer has no symmetric-definite generalized solver; this is
//! the standard reduction). Shapes are `M_p`-orthonormal: `Φᵀ M_p Φ = I`, `Φᵀ (K_p + K_s) Φ = Λ`.
//!
//! These modes are the basis in which the gyroscopic, damped problem is solved (`solver.rs`), and
//! the modes of the free-free rotor that the EROM is identified from.

use crate::fe::FeModel;
use faer::{Mat, Side};

/// Why a modal analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum ModalError {
    #[error("the mass matrix is not positive definite (a node without mass or inertia?)")]
    MassNotPositive,
    #[error("the eigenvalue solver did not converge")]
    NoConvergence,
    #[error("the stiffness matrix has a negative eigenvalue ω² = {0:e}: the rotor is statically unstable on its supports")]
    Unstable(f64),
    #[error("invalid request: {0}")]
    Invalid(String),
}

/// The plane modes of the non-rotating rotor, lowest first.
#[derive(Clone, Debug)]
pub struct PlaneModes {
    /// Angular frequencies ω_r, rad/s (0 for rigid-body modes).
    pub omega: Vec<f64>,
    /// `M_p`-orthonormal shapes, one column per mode, plane coordinates `(w, θ)` per node.
    pub shapes: Mat<f64>,
    /// Number of rigid-body (zero-frequency) modes.
    pub rigid: usize,
}

impl PlaneModes {
    /// Solves the plane problem of `model` with stiffness `kp + ks` (shaft + isotropic supports).
    ///
    /// The number of rigid-body modes is structural, not a threshold on ω²: a plane of the rotor
    /// has 2 (translation, tilt) less one per distinct supported node, at least 0.
    pub fn new(model: &FeModel) -> Result<Self, ModalError> {
        let mut k = model.kp.clone();
        k += model.support_plane_stiffness();
        let mut supported: Vec<usize> = model
            .bearings
            .iter()
            .filter(|b| b.bearing.k[0][0] + b.bearing.k[1][1] > 0.0)
            .map(|b| b.node)
            .collect();
        supported.sort_unstable();
        supported.dedup();
        Self::solve(&model.mp, &k, 2usize.saturating_sub(supported.len()))
    }

    /// Solves `K φ = ω² M φ` for symmetric `K` and SPD `M`, whose `rigid` lowest modes are
    /// rigid-body modes (ω = 0).
    pub fn solve(m: &Mat<f64>, k: &Mat<f64>, rigid: usize) -> Result<Self, ModalError> {
        let n = m.nrows();
        let llt = m
            .llt(Side::Lower)
            .map_err(|_| ModalError::MassNotPositive)?;
        let l = llt.L();
        // A = L⁻¹ K L⁻ᵀ
        let mut x = k.clone();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l,
            x.as_mut(),
            faer::Par::Seq,
        );
        let mut a = x.transpose().to_owned();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l,
            a.as_mut(),
            faer::Par::Seq,
        );
        let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
        let eig = a
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| ModalError::NoConvergence)?;
        let s = eig.S();
        let lam: Vec<f64> = (0..n).map(|i| s[i]).collect();
        let scale = lam.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // Round-off scatters the rigid-body eigenvalues by ~1e-16 of the largest one.
        if let Some(&neg) = lam[rigid.min(n)..].iter().find(|&&v| v < -1e-10 * scale) {
            return Err(ModalError::Unstable(neg));
        }
        let omega = lam
            .iter()
            .enumerate()
            .map(|(i, &v)| if i < rigid { 0.0 } else { v.max(0.0).sqrt() })
            .collect();
        // Φ = L⁻ᵀ Y
        let mut phi = eig.U().to_owned();
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            l.transpose(),
            phi.as_mut(),
            faer::Par::Seq,
        );
        Ok(Self {
            omega,
            shapes: phi,
            rigid: rigid.min(n),
        })
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}
