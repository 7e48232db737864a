//! Modal coordinates of the full model's vectors and back, for the roots followed on the full
//! model (`continuation.rs`): `x = Φ η` and `η = Φᵀ M_p x` (`Φᵀ M_p Φ = I`), per plane.

use super::solver::ReducedRotor;
use crate::fe::{x_plane_index, FeModel};
use faer::c64;

impl ReducedRotor {
    /// The vector of the conservative form that modal coordinates expand to: `Φ η` (plane
    /// form), or `Φ η_x`, `Φ η_y` in the global layout (both planes).
    pub(super) fn expand(&self, model: &FeModel, eta: &[c64], both_planes: bool) -> Vec<c64> {
        let phi = &self.basis.shapes;
        let (n, m) = (model.mp.n(), phi.ncols());
        let plane = |e: &[c64], p: usize| {
            (0..m).fold(c64::new(0.0, 0.0), |acc, r| acc + e[r] * phi[(p, r)])
        };
        if both_planes {
            let mut x = vec![c64::new(0.0, 0.0); model.n_dof()];
            for p in 0..n {
                x[x_plane_index(p)] = plane(&eta[..m], p);
                x[x_plane_index(p) + 1] = plane(&eta[m..], p);
            }
            x
        } else {
            (0..n).map(|p| plane(eta, p)).collect()
        }
    }

    /// The modal coordinates `Φᵀ M_p x` of a vector of the conservative form: the plane form's
    /// (one plane, real), or both planes' `(η_x, η_y)` from the global layout; `η_r` is the dot
    /// product of `x` with column `r` of `M_p Φ` (computed once).
    pub(super) fn project(&self, model: &FeModel, x: &[c64], both_planes: bool) -> Vec<c64> {
        let mphi = self.mass_shapes(model);
        let plane = |part: &dyn Fn(usize) -> c64| -> Vec<c64> {
            let xs: Vec<c64> = (0..mphi.nrows()).map(part).collect();
            (0..mphi.ncols())
                .map(|r| {
                    let (a, b) = mphi
                        .col_as_slice(r)
                        .iter()
                        .zip(&xs)
                        .fold((0.0, 0.0), |(a, b), (f, x)| (a + f * x.re, b + f * x.im));
                    c64::new(a, b)
                })
                .collect()
        };
        if both_planes {
            let mut eta = plane(&|p| x[x_plane_index(p)]);
            eta.extend(plane(&|p| x[x_plane_index(p) + 1]));
            eta
        } else {
            plane(&|p| x[p])
        }
    }
}
