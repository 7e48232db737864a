//! The residual (static) flexibility of a truncated set of plane modes at a few load stations
//! (the AMBs): the deflection that the modes left out carry under a unit load at a station.
//!
//! Kept to its lowest `m` modes, the plane receptance between a load at station `b` and the
//! deflection at `a` is `Σ_{r ≤ m} φ_r(a) φ_r(b) / (ω_r² − ω²)`, short of the FE rotor's by
//! the left-out modes' `Σ_{r > m} φ_r(a) φ_r(b) / (ω_r² − ω²)`. Below the lowest left-out mode
//! that tail is, to `O(ω² / ω_{m+1}²)` of itself, its value at rest, the *residual flexibility*
//!
//! ```text
//! R_ab = Σ_{r > m} φ_r(a) φ_r(b) / ω_r² = w_aᵀ ψ_b,   ψ_b = K⁺ P w_b,   P = I − M Φ Φᵀ,
//! ```
//!
//! (`w_b` the load vector of a unit force at `b`, the cubic Hermite weights of the translation
//! there; `Φ` the kept, `M`-orthonormal shapes; `K⁺` the inverse of `K = K_p + K_s` on the
//! left-out modes): `ψ_b` is the static deflection under the load with the kept modes taken out.
//! With every mode kept it is zero. A loop closed through the stations then sees the whole
//! rotor's static compliance (the kept modes' `Σ_{r ≤ m}` plus `R`), and what truncation leaves
//! is the left-out modes' dynamic part, `O(ω² / ω_{m+1}²)` of `R`.
//!
//! The residual is taken at rest and without damping. Spin couples a left-out mode to the rest
//! through the gyroscopic force `Ω G q̇`, whose response in that mode is of relative order
//! `Ω ω / ω_r²`: like the inertia left out (`ω² / ω_r²`) it grows with the frequency, a dynamic
//! term that no static residual carries (small for the modes left out, above twice the
//! cut-off, with the speeds below a third of it); the modal damping's `2 ζ ω / ω_r` likewise.
//! `R` is therefore one matrix for every speed.
//!
//! `K⁺ P w` is found by a shifted solve, refined: `(K + σ M) x_{k+1} = P w + σ M x_k`,
//! `x_{k+1} ← (I − Φ Φᵀ M) x_{k+1}` (the fixed point solves `K x = P w` on the left-out modes),
//! whose error in left-out mode `r` shrinks by `σ / (ω_r² + σ)` a sweep (`σ` a hundredth of the
//! highest kept `ω²`, so that the shifted matrix is definite for a free rotor too). Everything
//! is solved in the Jacobi-scaled pencil of `basis.rs`.

use super::basis::{ModalError, PlaneModes};
use crate::fe::{FeModel, Mesh};
use faer::Mat;

/// Refinement sweeps of the shifted solve: each divides its error by at least 100.
const SWEEPS: usize = 4;
/// The shift, relative to the highest kept `ω²`.
const SHIFT: f64 = 1e-2;

/// The residual flexibility of truncated plane modes at load stations (module doc).
#[derive(Clone, Debug)]
pub struct ResidualFlexibility {
    /// The load stations, m.
    pub stations: Vec<f64>,
    /// `ψ_b` per station, plane coordinates `(w, θ)` per node (one column per station; no
    /// columns when every mode is kept).
    pub shapes: Mat<f64>,
}

impl ResidualFlexibility {
    /// True when every mode is kept (no residual).
    pub fn is_empty(&self) -> bool {
        self.shapes.ncols() == 0
    }

    /// `R_ab` of the deflection at `z` (on `mesh`) under a unit load at each station: one
    /// entry per station (zeros when every mode is kept), None when `z` is off the rotor.
    pub fn at(&self, mesh: &Mesh, z: f64) -> Option<Vec<f64>> {
        let w = mesh.translation_weights(z)?;
        Some(
            (0..self.stations.len())
                .map(|b| {
                    if self.is_empty() {
                        return 0.0;
                    }
                    w.iter().map(|&(i, c)| c * self.shapes[(i, b)]).sum()
                })
                .collect(),
        )
    }
}

impl PlaneModes {
    /// The residual flexibility of these lowest modes of `model` at the load stations `z`
    /// (module doc). Empty when every mode is kept.
    pub fn residual_flexibility(
        &self,
        model: &FeModel,
        z: &[f64],
    ) -> Result<ResidualFlexibility, ModalError> {
        let p = Self::pencil(model)?;
        let n = p.k.n();
        let m = self.len();
        let empty = ResidualFlexibility {
            stations: z.to_vec(),
            shapes: Mat::zeros(n, 0),
        };
        if m >= n || z.is_empty() {
            return Ok(empty);
        }
        let mut w = Mat::<f64>::zeros(n, z.len());
        for (c, &zc) in z.iter().enumerate() {
            for (i, v) in model.mesh.translation_weights(zc).unwrap_or_default() {
                w[(i, c)] = p.d[i] * v;
            }
        }
        // The kept shapes in the scaled pencil (`M̃`-orthonormal).
        let phi = Mat::from_fn(n, m, |i, r| self.shapes[(i, r)] / p.d[i]);
        let deflate = |x: &mut Mat<f64>| {
            let c = phi.transpose() * p.m.mul(x);
            *x = &*x - &phi * c;
        };
        let load = {
            let c = phi.transpose() * &w;
            &w - p.m.mul(&phi) * c
        };
        let top = self.omega.last().copied().unwrap_or(0.0);
        let sigma = if top > 0.0 { SHIFT * top * top } else { 1.0 };
        let shifted = p.k.ldlt_shifted(-sigma, Some(&p.m));
        let mut x = Mat::<f64>::zeros(n, z.len());
        for _ in 0..SWEEPS {
            let mut rhs = &load + p.m.mul(&x) * faer::Scale(sigma);
            shifted.solve_in_place(&mut rhs);
            deflate(&mut rhs);
            x = rhs;
        }
        Ok(ResidualFlexibility {
            stations: z.to_vec(),
            shapes: p.unscale(&x),
        })
    }
}
