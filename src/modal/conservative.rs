//! Conservative gyroscopic rotors (no damping, symmetric support stiffness): the eigenproblem is
//! Hermitian, and a Hermitian eigen-solve replaces the general complex one.
//!
//! In modal coordinates `η̈ + Ω G η̇ + K η = 0` with `K = Kᵀ ⪰ 0` and `G` skew (both planes,
//! real form), the state `z = (R η, η̇)` with `R = K^{1/2}` obeys `ż = A z`,
//! `A = [[0, R], [−R, −Ω G]]`, real skew-symmetric: `A = i H` with `H = −i A` Hermitian, so the
//! roots are `λ = i ω`, `ω` the real eigenvalues of `H`, and `η = z₂ / (i ω)`.
//!
//! In the isotropic complex-plane form (`w = x + i y`, `K = Λ = diag(ω_r²)`, gyroscopic `−i Ω G_p`)
//! the same reasoning gives the *real symmetric* matrix `C(Ω) = [[0, S], [S, Ω G_p]]`,
//! `S = diag(ω_r)`: its eigenvalues are the whirl frequencies (`ω > 0` forward, `ω < 0` backward)
//! and the second half of its eigenvector is `η`. Check: `S b = ω a`, `S a + Ω G_p b = ω b` give
//! `(Λ + ω Ω G_p − ω²) b = 0`, the undamped whirl equation.
//!
//! Exact, not an approximation: the roots are those of the general companion form, at a fraction
//! of the cost (a real symmetric or Hermitian eigen-solve), and undamped modes come out exactly
//! undamped.

use super::basis::ModalError;
use crate::linalg::jacobi::checked_symmetric_eigen;
use faer::{c64, Mat, Side};
use std::sync::OnceLock;

/// The Hermitian form of a conservative reduced rotor.
#[derive(Clone, Debug)]
pub(crate) enum Conservative {
    /// Isotropic: `S = diag(ω_r)` and the plane gyroscopic matrix `G_p` (m × m).
    Plane { s: Vec<f64>, gm: Mat<f64> },
    /// Both planes: `K` (2m × 2m), its frequencies at rest `√κ_i` (ascending), `R = K^{1/2}`
    /// once needed and the skew gyroscopic matrix `G`.
    Real {
        k: Mat<f64>,
        rest: Vec<f64>,
        r: OnceLock<Option<Mat<f64>>>,
        g: Mat<f64>,
    },
}

/// A root `λ = i ω` and its modal coordinates.
pub(crate) struct Root {
    pub omega: f64,
    pub eta: Vec<c64>,
}

impl Conservative {
    /// The real form from symmetric `K ⪰ 0` (None when `K` has a negative eigenvalue beyond
    /// round-off: that rotor goes to the general solver, which reports it). Only the eigenvalues
    /// `κ_i` of `K` are computed here (the frequencies at rest are `√κ_i`); `R = K^{1/2}` is
    /// formed when a spinning speed first needs it. When the two planes do not couple (`K_xy = 0`,
    /// anisotropic supports without cross terms) each plane's block is solved on its own.
    pub fn real(k: &Mat<f64>, g: &Mat<f64>) -> Option<Self> {
        let n = k.nrows();
        let sym = Mat::from_fn(n, n, |i, j| 0.5 * (k[(i, j)] + k[(j, i)]));
        let mut kappa = Vec::with_capacity(n);
        for (a, len) in plane_blocks(&sym) {
            let block = sym.submatrix(a, a, len, len).to_owned();
            kappa.extend(block.self_adjoint_eigenvalues(Side::Lower).ok()?);
        }
        let kmax = kappa.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if kappa.iter().any(|&v| v < -1e-10 * kmax) {
            return None;
        }
        let mut rest: Vec<f64> = kappa.iter().map(|v| v.max(0.0).sqrt()).collect();
        rest.sort_by(f64::total_cmp);
        Some(Self::Real {
            k: sym,
            rest,
            r: OnceLock::new(),
            g: g.clone(),
        })
    }

    /// All roots at spin `speed` (rad/s): `2m` signed frequencies in the plane form; in the real
    /// form the `4m` roots come in pairs `±ω`.
    pub fn roots(&self, speed: f64) -> Result<Vec<Root>, ModalError> {
        match self {
            Self::Plane { s, gm } => {
                let m = s.len();
                let c = plane_matrix(s, gm, speed);
                let (w, u) = checked_symmetric_eigen(&c);
                Ok((0..2 * m)
                    .map(|k| Root {
                        omega: w[k],
                        eta: (0..m).map(|i| c64::new(u[(m + i, k)], 0.0)).collect(),
                    })
                    .collect())
            }
            Self::Real { k, r, g, .. } => {
                let r = r
                    .get_or_init(|| square_root(k))
                    .as_ref()
                    .ok_or(ModalError::NoConvergence)?;
                let d = r.nrows();
                let h = hermitian(r, g, speed);
                let e = h
                    .self_adjoint_eigen(Side::Lower)
                    .map_err(|_| ModalError::NoConvergence)?;
                Ok((0..2 * d)
                    .map(|k| {
                        let omega = e.S()[k].re;
                        let inv = if omega != 0.0 {
                            c64::new(0.0, -1.0 / omega)
                        } else {
                            c64::new(1.0, 0.0)
                        };
                        Root {
                            omega,
                            eta: (0..d).map(|i| e.U()[(d + i, k)] * inv).collect(),
                        }
                    })
                    .collect())
            }
        }
    }

    /// The roots' frequencies only (rad/s, no eigenvectors), ascending: in the plane form the
    /// `2m` signed ones (`ω > 0` forward); in the real form the `2m` non-negative ones of the
    /// `±ω` pairs (the whirl follows from a vector only).
    pub fn frequencies(&self, speed: f64) -> Result<Vec<f64>, ModalError> {
        match self {
            // At rest the planes decouple: ±ω_r (plane form), the eigenvalues of R = K^{1/2}.
            Self::Plane { s, .. } if speed == 0.0 => {
                let mut w: Vec<f64> = s.iter().flat_map(|&v| [v, -v]).collect();
                w.sort_by(f64::total_cmp);
                Ok(w)
            }
            Self::Real { rest, .. } if speed == 0.0 => Ok(rest.clone()),
            Self::Plane { s, gm } => plane_matrix(s, gm, speed)
                .self_adjoint_eigenvalues(Side::Lower)
                .map_err(|_| ModalError::NoConvergence),
            Self::Real { k, r, g, .. } => {
                let r = r
                    .get_or_init(|| square_root(k))
                    .as_ref()
                    .ok_or(ModalError::NoConvergence)?;
                let mut w = hermitian(r, g, speed)
                    .self_adjoint_eigenvalues(Side::Lower)
                    .map_err(|_| ModalError::NoConvergence)?;
                w.sort_by(f64::total_cmp);
                Ok(w.split_off(w.len() / 2))
            }
        }
    }
}

/// The diagonal blocks `(start, size)` of the symmetric `2m × 2m` matrix `k` of both planes:
/// the two planes when its coupling block `k[0..m, m..2m]` is zero, else the whole matrix.
fn plane_blocks(k: &Mat<f64>) -> Vec<(usize, usize)> {
    let n = k.nrows();
    let m = n / 2;
    let coupled = (0..m).any(|i| (m..n).any(|j| k[(i, j)] != 0.0));
    if coupled || !n.is_multiple_of(2) || m == 0 {
        vec![(0, n)]
    } else {
        vec![(0, m), (m, m)]
    }
}

/// `R = K^{1/2} = U diag(√max(κ, 0)) Uᵀ` from `K = U diag(κ) Uᵀ`, block by block
/// ([`plane_blocks`]; zero between uncoupled planes); None when an eigen-solve fails.
fn square_root(k: &Mat<f64>) -> Option<Mat<f64>> {
    let n = k.nrows();
    let mut r = Mat::<f64>::zeros(n, n);
    for (a, len) in plane_blocks(k) {
        let block = k.submatrix(a, a, len, len).to_owned();
        let e = block.self_adjoint_eigen(Side::Lower).ok()?;
        let u = e.U();
        let us = Mat::from_fn(len, len, |i, p| u[(i, p)] * e.S()[p].max(0.0).sqrt());
        let rb = &us * u.transpose();
        r.submatrix_mut(a, a, len, len).copy_from(&rb);
    }
    Some(r)
}

/// `C(Ω) = [[0, S], [S, Ω G_p]]` of the plane form.
fn plane_matrix(s: &[f64], gm: &Mat<f64>, speed: f64) -> Mat<f64> {
    let m = s.len();
    Mat::from_fn(2 * m, 2 * m, |i, j| match (i < m, j < m) {
        (true, true) => 0.0,
        (true, false) => {
            if i + m == j {
                s[i]
            } else {
                0.0
            }
        }
        (false, true) => {
            if j + m == i {
                s[j]
            } else {
                0.0
            }
        }
        (false, false) => speed * gm[(i - m, j - m)],
    })
}

/// `H = −i A`, `A = [[0, R], [−R, −Ω G]]`, of the real form.
fn hermitian(r: &Mat<f64>, g: &Mat<f64>, speed: f64) -> Mat<c64> {
    let d = r.nrows();
    Mat::from_fn(2 * d, 2 * d, |i, j| {
        let a = match (i < d, j < d) {
            (true, true) => 0.0,
            (true, false) => r[(i, j - d)],
            (false, true) => -r[(i - d, j)],
            (false, false) => -speed * g[(i - d, j - d)],
        };
        c64::new(0.0, -a)
    })
}
