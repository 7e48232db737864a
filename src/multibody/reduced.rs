//! `M^S Ṡ = F^S` (eq. 14) solved with the translation of O eliminated in closed form.
//!
//! Split `S = (V_O, S_r)`, `S_r = (Ω, q̇_x, q̇_y)` (3 + 2n). The translational block of `M^S` is
//! `M I₃` (M the rotor mass: nothing else moves O's rows), and its coupling to `S_r` is `R_N B`
//! with `B` the N-frame columns `e_x × Σ m a`, `e_y × Σ m a`, `0`, `e_x (Σ m u_r)`,
//! `e_y (Σ m u_r)` (`assembly`):
//!
//! ```text
//! M^S = | M I₃      R_N B |      F^S = | R_N f_V |
//!       | (R_N B)ᵀ  C     |            | f_r     |
//! ```
//!
//! `R_N` is orthogonal, so eliminating `V̇_O` leaves
//!
//! ```text
//! (C − BᵀB / M) Ṡ_r = f_r − Bᵀ f_V / M,     V̇_O = R_N (f_V − B Ṡ_r) / M
//! ```
//!
//! the motion about the centre of mass: the same system with its first three pivots (all `M`)
//! taken in closed form, so the same solution to round-off (test), and `R_N` drops out of the
//! matrix to factor. With the spin prescribed its column moves to the right-hand side and its
//! row is dropped. Left is a (2 + 2n)-square symmetric solve (Cholesky, `linalg::gauss`) in
//! place of a (5 + 2n)-square one.
//!
//! The factorisation is done per right-hand side evaluation: `C` moves with the modal
//! coordinates (the levers `a_j` and the tilts), by `O(|q̇| h)` over a step, well above
//! round-off, so it cannot be shared between the Runge–Kutta stages without changing the
//! method.

use super::body::{mul, scale, V3};
use crate::linalg::gauss::{
    cholesky_in_place, cholesky_solve_in_place, solve_in_place, GaussWork, Symmetry,
};

/// `M^S` and `F^S` in the partitioned form above, `n` modes a plane: `nr = 3 + 2n`.
#[derive(Clone, Debug)]
pub(crate) struct Partitioned {
    pub nr: usize,
    pub mass: f64,
    /// `B` (3 rows of `nr`, N components).
    pub b: [Vec<f64>; 3],
    /// `C` (`nr × nr`, row-major, upper triangle).
    pub c: Vec<f64>,
    /// `f_V` in N components and `f_r`.
    pub f_v: V3,
    pub f_r: Vec<f64>,
    /// The reduced matrix and right-hand side, the solution `Ṡ_r`, the solver's buffers.
    k: Vec<f64>,
    g: Vec<f64>,
    rhs: Vec<f64>,
    s_r: Vec<f64>,
    gauss: GaussWork,
}

impl Partitioned {
    pub fn new(n: usize, mass: f64) -> Self {
        let nr = 3 + 2 * n;
        Self {
            nr,
            mass,
            b: std::array::from_fn(|_| vec![0.0; nr]),
            c: vec![0.0; nr * nr],
            f_v: [0.0; 3],
            f_r: vec![0.0; nr],
            k: vec![0.0; nr * nr],
            g: vec![0.0; nr],
            rhs: vec![0.0; nr],
            s_r: vec![0.0; nr],
            gauss: GaussWork::new(nr),
        }
    }

    /// Zeroes `B`, `C`, `f_V`, `f_r` before an assembly.
    pub fn clear(&mut self) {
        self.b.iter_mut().for_each(|r| r.fill(0.0));
        self.c.fill(0.0);
        self.f_v = [0.0; 3];
        self.f_r.fill(0.0);
    }

    /// The full `M^S` (row-major, symmetric, `ns = 3 + nr`) and `F^S` for the attitude `r_n`.
    pub fn expand(&self, r_n: &[V3; 3], m: &mut [f64], fs: &mut [f64]) {
        let (nr, ns) = (self.nr, self.nr + 3);
        m.fill(0.0);
        for c in 0..3 {
            m[c * ns + c] = self.mass;
            for j in 0..nr {
                let v: f64 = (0..3).map(|k| r_n[c][k] * self.b[k][j]).sum();
                m[c * ns + 3 + j] = v;
                m[(3 + j) * ns + c] = v;
            }
        }
        for i in 0..nr {
            for j in i..nr {
                m[(3 + i) * ns + 3 + j] = self.c[i * nr + j];
                m[(3 + j) * ns + 3 + i] = self.c[i * nr + j];
            }
        }
        fs[..3].copy_from_slice(&mul(r_n, self.f_v));
        fs[3..ns].copy_from_slice(&self.f_r);
    }

    /// Solves eq. 14 into `ds` (length `3 + nr`, `V̇_O` inertial), with `Ω̇_z = spin_acc` given
    /// (prescribed speed) or solved for (`None`). NaN if the reduced matrix is singular.
    ///
    /// The reduced matrix `K = C − BᵀB / M` is formed straight into the lower triangle the
    /// Cholesky factor reads, without the spin's row and column when the speed is prescribed;
    /// where Cholesky meets a non-positive pivot the whole system goes to
    /// `solve_in_place` (with [`Symmetry::Symmetric`]: Cholesky, then pivoted elimination).
    #[inline(always)]
    pub fn solve(&mut self, r_n: &[V3; 3], spin_acc: Option<f64>, ds: &mut [f64]) {
        let nr = self.nr;
        let inv_m = 1.0 / self.mass;
        for i in 0..nr {
            let mut g = self.f_r[i];
            for (row, &fv) in self.b.iter().zip(&self.f_v) {
                if row[i] != 0.0 {
                    g -= inv_m * row[i] * fv;
                }
            }
            self.g[i] = g;
        }
        let skip = spin_acc.map(|acc| {
            for i in 0..nr {
                self.g[i] -= self.reduced_entry(i.min(2), i.max(2), inv_m) * acc;
            }
            2
        });
        let kept = |p: usize| match skip {
            Some(s) if p >= s => p + 1,
            _ => p,
        };
        let m = nr - usize::from(skip.is_some());
        for p in 0..m {
            let i = kept(p);
            self.rhs[p] = self.g[i];
            for q in 0..=p {
                self.k[p * m + q] = self.reduced_entry(kept(q), i, inv_m);
            }
        }
        if cholesky_in_place(&mut self.k[..m * m], m, 1e-14).is_some() {
            cholesky_solve_in_place(&self.k[..m * m], m, &mut self.rhs[..m]);
            self.s_r.fill(0.0);
            for p in 0..m {
                self.s_r[kept(p)] = self.rhs[p];
            }
        } else {
            for i in 0..nr {
                for j in i..nr {
                    let v = self.reduced_entry(i, j, inv_m);
                    self.k[i * nr + j] = v;
                    self.k[j * nr + i] = v;
                }
            }
            let (x, w) = (&mut self.s_r, &mut self.gauss);
            solve_in_place(&self.k, &self.g, nr, skip, Symmetry::Symmetric, x, w);
        }
        if let Some(acc) = spin_acc {
            self.s_r[2] = acc;
        }
        let mut a = self.f_v;
        for (k, row) in self.b.iter().enumerate() {
            a[k] -= row.iter().zip(&self.s_r).map(|(b, s)| b * s).sum::<f64>();
        }
        ds[..3].copy_from_slice(&mul(r_n, scale(inv_m, a)));
        ds[3..3 + nr].copy_from_slice(&self.s_r);
    }

    /// Entry `(i, j)`, `i ≤ j`, of `K = C − BᵀB / M` (`inv_m = 1 / M`).
    #[inline]
    fn reduced_entry(&self, i: usize, j: usize, inv_m: f64) -> f64 {
        let mut v = self.c[i * self.nr + j];
        for row in &self.b {
            if row[i] != 0.0 {
                v -= inv_m * row[i] * row[j];
            }
        }
        v
    }
}
