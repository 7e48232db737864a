//! Dense `A = L D Lᵀ` of a small symmetric matrix without pivoting, with its inertia and growth
//! ([`super::inertia`]), for the modal-coordinate pencils whose pivot order is chosen by the
//! caller (pivoting would destroy it).
//!
//! A pivot counts as zero only against the terms it was computed from: `|d_i| ≤ 4 ε (|a_ii| +
//! Σ_k |l_ik² d_k|)`, so a Schur complement that is small but accurate to its own size (a rigid
//! mode's pivot after the elastic ones) is kept. faer's dense `L D Lᵀ` pivots (Bunch-Kaufman),
//! hence this kernel.

/// A reusable dense `L D Lᵀ` workspace: `L` strictly below the diagonal (row-major), `D` on it.
#[derive(Clone, Debug, Default)]
pub struct DenseLdlt {
    n: usize,
    a: Vec<f64>,
    /// `l_ik d_k` of the row being factored.
    ld: Vec<f64>,
    growth: f64,
    singular: bool,
}

impl DenseLdlt {
    /// Factors the `n × n` symmetric matrix that `fill` writes row-major into the workspace
    /// (every entry; the lower triangle is read). Allocates only when `n` grows.
    pub fn factor_with(&mut self, n: usize, fill: impl FnOnce(&mut [f64])) {
        self.n = n;
        self.a.resize(n * n, 0.0);
        self.ld.resize(n, 0.0);
        fill(&mut self.a);
        let (a, ld, m) = (&mut self.a, &mut self.ld, n);
        let amax = (0..m).fold(0.0f64, |s, i| s.max(a[i * m + i].abs()));
        let (mut lmax, mut singular) = (0.0f64, false);
        for i in 0..m {
            // Row i: l_ij d_j = a_ij − Σ_{k<j} (l_ik d_k) l_jk, then d_i = a_ii − Σ l_ik² d_k.
            for j in 0..i {
                let (above, row_i) = a.split_at_mut(i * m);
                let row_j = &above[j * m..j * m + j];
                let s = row_i[j] - ld[..j].iter().zip(row_j).map(|(x, y)| x * y).sum::<f64>();
                ld[j] = s; // l_ij d_j
                let dj = above[j * m + j];
                row_i[j] = s / dj;
                lmax = lmax.max((s / dj).abs() * dj.abs().sqrt());
            }
            let (mut d, mut size) = (a[i * m + i], a[i * m + i].abs());
            for k in 0..i {
                let t = ld[k] * a[i * m + k];
                d -= t;
                size += t.abs();
            }
            // Zero against the terms it was computed from (module doc).
            let tiny = 4.0 * f64::EPSILON * size.max(f64::MIN_POSITIVE);
            if d.abs() <= tiny {
                singular = true;
                d = if d < 0.0 { -tiny } else { tiny };
            }
            a[i * m + i] = d;
        }
        self.growth = lmax / amax.sqrt().max(f64::MIN_POSITIVE);
        self.singular = singular;
    }

    /// Number of negative pivots: the number of negative eigenvalues (Sylvester).
    pub fn negative_pivots(&self) -> usize {
        (0..self.n)
            .filter(|&i| self.a[i * self.n + i] < 0.0)
            .count()
    }

    /// Solves `A x = b` in place with the last factorisation (`x` holds `b` on entry).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (a, m) = (&self.a, self.n);
        for i in 0..m {
            let s: f64 = (0..i).map(|k| a[i * m + k] * x[k]).sum();
            x[i] -= s;
        }
        for i in 0..m {
            x[i] /= a[i * m + i];
        }
        for i in (0..m).rev() {
            let s: f64 = (i + 1..m).map(|k| a[k * m + i] * x[k]).sum();
            x[i] -= s;
        }
    }
}

super::inertia::impl_inertia!(DenseLdlt);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::inertia::Inertia;

    /// `A`: diagonal 3, −2, 5, 4 coupled (Gershgorin: exactly one negative eigenvalue): rebuilds `L D Lᵀ = A` to round-off (1e-14 of
    /// max|A|: a 4 × 4 elimination with growth of order 1), counts one negative eigenvalue, and
    /// solves `A x = b` to the same relative residual.
    #[test]
    fn rebuilds_counts_and_solves() {
        let a = [
            3.0, 1.0, 0.5, 0.0, //
            1.0, -2.0, 0.25, 0.5, //
            0.5, 0.25, 5.0, 1.0, //
            0.0, 0.5, 1.0, 4.0,
        ];
        let mut f = DenseLdlt::default();
        f.factor_with(4, |m| m.copy_from_slice(&a));
        assert_eq!(f.usable(), Ok(()));
        assert_eq!(f.trusted_count(), Some(1));
        let l = |i: usize, k: usize| match i.cmp(&k) {
            std::cmp::Ordering::Equal => 1.0,
            std::cmp::Ordering::Greater => f.a[i * 4 + k],
            std::cmp::Ordering::Less => 0.0,
        };
        for i in 0..4 {
            for j in 0..4 {
                let r: f64 = (0..4).map(|k| l(i, k) * f.a[k * 4 + k] * l(j, k)).sum();
                assert!(
                    (r - a[i * 4 + j]).abs() < 1e-14 * 5.0,
                    "({i}, {j}): {r} vs {}",
                    a[i * 4 + j]
                );
            }
        }
        let b = [1.0, 2.0, 3.0, 4.0];
        let mut x = b;
        f.solve_in_place(&mut x);
        for i in 0..4 {
            let ax: f64 = (0..4).map(|j| a[i * 4 + j] * x[j]).sum();
            assert!(
                (ax - b[i]).abs() < 1e-14 * 5.0 * 4.0,
                "row {i}: {ax} vs {}",
                b[i]
            );
        }
    }

    /// A singular matrix (rank 1) is flagged and refused for a solve.
    #[test]
    fn flags_a_singular_matrix() {
        let mut f = DenseLdlt::default();
        f.factor_with(2, |m| m.copy_from_slice(&[1.0, 2.0, 2.0, 4.0]));
        assert!(f.is_singular());
        assert_eq!(f.usable(), Err(crate::linalg::inertia::Breakdown::Singular));
    }
}
