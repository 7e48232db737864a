//! The static correction of a truncated set of plane modes: Ritz vectors that carry the static
//! flexibility of the modes left out at a few stations (the AMBs and sensors).
//!
//! Kept to its lowest `m` modes, the plane compliance between two stations `a`, `b` is
//! `Σ_{r ≤ m} φ_r(a) φ_r(b) / ω_r²`, short of the exact `b_aᵀ K⁻¹ b_b` by the left-out modes'
//! `Σ_{r > m} φ_r(a) φ_r(b) / ω_r²`. With collocated, stiff actuators that tail decays slowly
//! (`ω_r` grows only linearly with `r` once the shear governs), so the poles of a loop closed
//! through the stations converge slowly in `m`. The static deflections under unit loads at the
//! stations, restricted to the left-out modes,
//!
//! ```text
//! ψ_a = K_c⁺ P b_a,   P = I − M Φ Φᵀ  (Φ the kept, M-orthonormal shapes),
//! ```
//!
//! are `M`- and `K`-orthogonal to the kept modes (these are exact eigenvectors), and the
//! Rayleigh-Ritz solve of `(K, M)` on their span gives shapes `ψ̂` and frequencies `ω̂` (above
//! the kept ones) that complete the basis: the compliance of `[Φ, ψ̂]` between the stations is
//! then exact at zero frequency, and the truncation error of the loop is of the order
//! `(ω / ω_{m+1})²` of the tail instead of the tail itself. Kept with every mode, the correction
//! is empty.
//!
//! `K_c⁺ b` is found by a shifted solve, refined: `(K + σ M) x_{k+1} = P b + σ M x_k`,
//! `x_{k+1} ← (I − Φ Φᵀ M) x_{k+1}`, whose error in left-out mode `r` shrinks by
//! `σ / (ω_r² + σ)` a sweep (`σ` a hundredth of the highest kept `ω²`, so that the shifted
//! matrix is definite for a free rotor too). Everything is solved in the Jacobi-scaled pencil of
//! `basis.rs`.

use super::basis::{ModalError, PlaneModes};
use crate::fe::FeModel;
use crate::linalg::jacobi::checked_symmetric_eigen;
use faer::Mat;

/// Refinement sweeps of the shifted solve: each divides its error by at least 100.
const SWEEPS: usize = 4;
/// The shift, relative to the highest kept `ω²`.
const SHIFT: f64 = 1e-2;
/// A station load whose left-out part is below this fraction of the largest (in the mass
/// norm) adds no vector: it is carried by the kept modes, or repeats another station.
const INDEPENDENT: f64 = 1e-10;

impl PlaneModes {
    /// The static-correction vectors of these lowest modes at the stations `z` (module doc):
    /// `M_p`-orthonormal shapes, `M_p`- and `K`-orthogonal to `self`, with their Ritz
    /// frequencies. Empty when every mode is kept.
    pub fn static_correction(&self, model: &FeModel, z: &[f64]) -> Result<Self, ModalError> {
        let p = Self::pencil(model)?;
        let n = p.k.n();
        let m = self.len();
        let mut stations: Vec<f64> = z.to_vec();
        stations.sort_by(f64::total_cmp);
        stations.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
        let mut b = Mat::<f64>::zeros(n, stations.len());
        for (c, &zc) in stations.iter().enumerate() {
            for (i, w) in model.mesh.translation_weights(zc).unwrap_or_default() {
                b[(i, c)] = p.d[i] * w;
            }
        }
        let empty = Self {
            omega: Vec::new(),
            shapes: Mat::zeros(n, 0),
            rigid: 0,
        };
        if m >= n || stations.is_empty() {
            return Ok(empty);
        }
        let phi = Mat::from_fn(n, m, |i, r| self.shapes[(i, r)] / p.d[i]);
        // (I − Φ Φᵀ M) x and its transpose (I − M Φ Φᵀ) x.
        let deflate = |x: &mut Mat<f64>| {
            let c = phi.transpose() * p.m.mul(x);
            *x = &*x - &phi * c;
        };
        let load = {
            let c = phi.transpose() * &b;
            &b - p.m.mul(&phi) * c
        };
        let top = self.omega.last().copied().unwrap_or(0.0);
        let sigma = if top > 0.0 { SHIFT * top * top } else { 1.0 };
        let shifted = p.k.ldlt_shifted(-sigma, Some(&p.m));
        let mut x = Mat::<f64>::zeros(n, stations.len());
        for _ in 0..SWEEPS {
            let mut rhs = &load + p.m.mul(&x) * faer::Scale(sigma);
            shifted.solve_in_place(&mut rhs);
            deflate(&mut rhs);
            x = rhs;
        }
        deflate(&mut x);
        ritz(&p.k, &p.m, &x, &p.d).map_or(Ok(empty), Ok)
    }
}

/// The Rayleigh-Ritz modes of `(K, M)` (scaled) on the span of the columns of `x`, in physical
/// coordinates (`D` the scaling), lowest first; None when `x` spans nothing.
fn ritz(
    k: &crate::linalg::band::SymBand,
    m: &crate::linalg::band::SymBand,
    x: &Mat<f64>,
    d: &[f64],
) -> Option<PlaneModes> {
    let mr = x.transpose() * m.mul(x);
    let mr = Mat::from_fn(mr.nrows(), mr.ncols(), |i, j| {
        0.5 * (mr[(i, j)] + mr[(j, i)])
    });
    let (lam, v) = checked_symmetric_eigen(&mr);
    let big = lam.iter().fold(0.0f64, |a, &l| a.max(l));
    let keep: Vec<usize> = (0..lam.len())
        .filter(|&i| lam[i] > INDEPENDENT * big)
        .collect();
    if keep.is_empty() {
        return None;
    }
    let q = Mat::from_fn(x.nrows(), keep.len(), |r, c| {
        let j = keep[c];
        (0..x.ncols()).map(|t| x[(r, t)] * v[(t, j)]).sum::<f64>() / lam[j].sqrt()
    });
    let kr = q.transpose() * k.mul(&q);
    let kr = Mat::from_fn(kr.nrows(), kr.ncols(), |i, j| {
        0.5 * (kr[(i, j)] + kr[(j, i)])
    });
    let (w2, y) = checked_symmetric_eigen(&kr);
    let s = &q * &y;
    Some(PlaneModes {
        omega: w2.iter().map(|w| w.max(0.0).sqrt()).collect(),
        shapes: Mat::from_fn(s.nrows(), s.ncols(), |i, j| d[i] * s[(i, j)]),
        rigid: 0,
    })
}
