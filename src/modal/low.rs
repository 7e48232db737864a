//! The low roots of a free rotor (its rigid-body whirls, such as the forward conical one at
//! about `Ω I_p / I_d`) on the reduced rotor's plane form, in modal coordinates:
//!
//! ```text
//! Q_r(ω) = Λ + ω Ω G_r − ω² I,    Λ = diag(ω_r²),    G_r = Φᵀ G_p Φ.
//! ```
//!
//! The full model cannot resolve such a root: its pivot in `Q_p(ω)`, of order `ω² m`, is below
//! the round-off of `K`. In modal coordinates the rigid modes' entries of `Λ` are exact zeros,
//! so `Q_r` is factored by `L D Lᵀ` in reverse basis order (elastic modes first, the rigid ones
//! last): the rigid pivots are then the Schur complement
//! `ω Ω G_rr − ω² − ω² Ω² G_re (Λ_e + …)⁻¹ G_er`, accurate to their own size, and a pivot counts
//! as zero only against the terms it was computed from. The inertia of `Q_r(ω)` counts the
//! reduced rotor's roots in `(0, |ω|)` of the whirl of the sign of `ω`, as that of `Q_p` counts
//! the full model's (`continuation.rs`). The rigid modes are exact in the basis; these roots are
//! the reduced rotor's (those of its dense solve), followed by the same Newton method.

use super::basis::ModalError;
use super::continuation::{complete, Followed, SAME_ROOT};
use super::pencil::{newton, Breakdown, Pencil, SymPencil};
use super::solver::{ReducedRotor, Whirl};
use crate::linalg::dense_ldlt::DenseLdlt;
use crate::linalg::inertia::Inertia;
use faer::{c64, Mat};
use std::cell::RefCell;

/// The reduced plane form `Q_r(ω)` of an isotropic conservative rotor (module doc).
pub(crate) struct ReducedPlane {
    /// `ω_r²` in reverse basis order.
    lambda: Vec<f64>,
    /// `G_r` in reverse basis order, row-major.
    g: Vec<f64>,
    spin: f64,
    ws: RefCell<DenseLdlt>,
}

impl ReducedPlane {
    /// From the basis frequencies `ω_r` (rad/s, ascending, rigid ones 0) and `G_r` (m × m).
    pub fn new(omega: &[f64], g: &Mat<f64>) -> Self {
        let m = omega.len();
        Self {
            lambda: omega.iter().rev().map(|w| w * w).collect(),
            g: (0..m * m)
                .map(|p| g[(m - 1 - p / m, m - 1 - p % m)])
                .collect(),
            spin: 0.0,
            ws: RefCell::new(DenseLdlt::default()),
        }
    }

    pub fn set_speed(&mut self, speed_rad_s: f64) {
        self.spin = speed_rad_s;
    }

    /// Roots in `(0, |ω|)` of the whirl direction of the sign of `ω`; None when the
    /// factorisation grew too much to be trusted.
    pub fn count_below(&self, w: f64) -> Option<usize> {
        self.factor_raw(w);
        self.ws.borrow().trusted_count()
    }

    fn factor_raw(&self, w: f64) {
        let m = self.lambda.len();
        self.ws.borrow_mut().factor_with(m, |a| {
            for (p, a) in a.iter_mut().enumerate() {
                let (i, j) = (p / m, p % m);
                let diag = if i == j { self.lambda[i] - w * w } else { 0.0 };
                *a = diag + w * self.spin * self.g[p];
            }
        });
    }
}

impl Pencil for ReducedPlane {
    type T = f64;
    fn n(&self) -> usize {
        self.lambda.len()
    }
    fn factor(&self, w: f64) -> Result<(), Breakdown> {
        self.factor_raw(w);
        self.ws.borrow().usable()
    }
    fn solve(&self, x: &mut [f64]) {
        self.ws.borrow().solve_in_place(x);
    }
    fn derivative_mul(&self, w: f64, x: &[f64], y: &mut [f64]) {
        // Q_r' = Ω G_r − 2 ω I.
        let m = self.lambda.len();
        for (i, y) in y.iter_mut().enumerate().take(m) {
            let gx: f64 = (0..m).map(|j| self.g[i * m + j] * x[j]).sum();
            *y = self.spin * gx - 2.0 * w * x[i];
        }
    }
    fn inv(v: f64) -> f64 {
        <SymPencil as Pencil>::inv(v)
    }
}

/// A low root: its signed frequency (rad/s, negative backward) and modal coordinates.
pub(crate) type LowRoot = (f64, Vec<c64>);

/// The low roots of a free rotor followed from speed to speed on [`ReducedPlane`], with the
/// same continuation and inertia check as the full model's roots (`continuation.rs`), in the
/// window `[zero, bottom)`.
pub(crate) struct LowRoots {
    q: ReducedPlane,
    zero: f64,
    /// Upper end of the window, rad/s (the full model's roots are followed above it).
    pub bottom: f64,
    /// Vectors in the factor's (reverse basis) order.
    followed: Vec<Followed>,
}

impl LowRoots {
    pub fn new(q: ReducedPlane, zero: f64, bottom: f64) -> Self {
        Self {
            q,
            zero,
            bottom,
            followed: Vec::new(),
        }
    }

    pub fn set_speed(&mut self, speed_rad_s: f64) {
        self.q.set_speed(speed_rad_s);
    }

    /// Newton from the signed frequency `w0` and real start vector `x` (factor order); the
    /// root and its vector, None when it fails or moves further than `reach`.
    fn refine(&self, w0: f64, mut x: Vec<f64>, reach: f64) -> Option<(f64, Vec<f64>)> {
        let mut u = vec![0.0; x.len()];
        let w = newton(&self.q, w0, &mut x, &mut u)?;
        ((w - w0).abs() <= reach).then_some((w, x))
    }

    /// The low roots at the speed last set (`speed` rad/s, increasing from call to call): the
    /// followed ones, and those the inertia finds missing seeded from the reduced rotor's dense
    /// solve; each as its signed frequency and modal coordinates. None when a root is lost or
    /// the count still disagrees.
    pub fn step(
        &mut self,
        reduced: &ReducedRotor,
        speed: f64,
    ) -> Result<Option<Vec<LowRoot>>, ModalError> {
        let mut next: Vec<Followed> = Vec::with_capacity(self.followed.len() + 1);
        for mut f in std::mem::take(&mut self.followed) {
            let w0 = f.predict_proportional(speed);
            let x0 = f.x.iter().map(|v| v.re).collect();
            let Some((w, x)) = self.refine(w0, x0, 0.25 * w0.abs()) else {
                return Ok(None);
            };
            if w * f.w() < 0.0 {
                return Ok(None);
            }
            let x = x.into_iter().map(|v| c64::new(v, 0.0)).collect();
            next.push(Followed::at(std::mem::take(&mut f.history), speed, w, x));
        }
        let count = |w: f64| self.q.count_below(w);
        if !complete(&count, false, &next, self.zero, self.bottom) {
            for m in reduced.solve_without_shapes(speed)?.modes {
                let sign = if m.whirl == Whirl::Backward {
                    -1.0
                } else {
                    1.0
                };
                let w0 = sign * m.eigenvalue.im;
                if !(self.zero..self.bottom).contains(&w0.abs())
                    || next
                        .iter()
                        .any(|f| (f.w() - w0).abs() <= SAME_ROOT * w0.abs())
                {
                    continue;
                }
                let x0 = m.coords.iter().rev().map(|v| v.re).collect();
                let Some((w, x)) = self.refine(w0, x0, 0.25 * w0.abs()) else {
                    return Ok(None);
                };
                let x = x.into_iter().map(|v| c64::new(v, 0.0)).collect();
                next.push(Followed {
                    history: vec![(speed, w)],
                    x,
                });
            }
            if !complete(&count, false, &next, self.zero, self.bottom) {
                return Ok(None);
            }
        }
        self.followed = next;
        Ok(Some(
            self.followed
                .iter()
                .map(|f| (f.w(), f.x.iter().rev().copied().collect()))
                .collect(),
        ))
    }
}
