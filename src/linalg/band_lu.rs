//! LU factorisation with partial pivoting of a complex band matrix (the algorithm of LAPACK's
//! `zgbtf2`/`zgbtrs`), for the dynamic stiffness of the full rotor model.
//!
//! An `n × n` matrix with `kl` sub- and `ku` super-diagonals is given column by column in the
//! compact band (`kl + ku + 1` entries a column, rows `j − ku ..= j + kl`); the row interchanges
//! of partial pivoting widen `U` to `kl + ku` super-diagonals, so the working storage holds
//! `2 kl + ku + 1` rows a column. One factorisation costs `O(n kl (kl + ku))` instead of the
//! dense `O(n³)`.
//!
//! A pivot `|u_jj| ≤ n ε max_i |A_ij|` (the `|re| + |im|` norm, column `j` of the unfactored
//! matrix) is refused as singular to working precision.
//!
//! faer has no banded solver (dense and sparse LU only), hence this module.

use faer::c64;

/// `|re| + |im|`: LAPACK's pivoting norm (cheaper than `|z|`, equivalent within √2).
#[inline]
pub fn cabs1(z: c64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// A pivot at or below round-off of its column: the matrix is singular to working precision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the band matrix is singular to working precision at column {column}")]
pub struct SingularPivot {
    /// The column whose pivot vanished.
    pub column: usize,
}

/// LU factors with partial pivoting of a complex band matrix, `P A = L U`, in LAPACK band
/// storage: `kv = kl + ku`, element `(i, j)` of the working matrix at `j (2 kl + ku + 1) + kv + i − j`;
/// `U` occupies the `kv` super-diagonals and the diagonal, the multipliers of `L` the `kl`
/// sub-diagonals.
#[derive(Clone, Debug, Default)]
pub struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    ab: Vec<c64>,
    ipiv: Vec<usize>,
    /// Largest `|re| + |im|` of each column before factoring (for the singularity test).
    col_max: Vec<f64>,
}

impl BandLu {
    fn ld(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Factors the `n × n` matrix of `kl` sub- and `ku` super-diagonals in place of this
    /// workspace (its storage reused): `fill(j, col)` writes column `j`'s compact band, rows
    /// `j − ku ..= j + kl` (`kl + ku + 1` entries, those outside the matrix zero).
    pub fn factor_with(
        &mut self,
        n: usize,
        kl: usize,
        ku: usize,
        mut fill: impl FnMut(usize, &mut [c64]),
    ) -> Result<(), SingularPivot> {
        let rows = kl + ku + 1;
        let ld = 2 * kl + ku + 1;
        self.n = n;
        self.kl = kl;
        self.ku = ku;
        self.ab.clear();
        self.ab.resize(ld * n, c64::new(0.0, 0.0));
        self.ipiv.clear();
        self.ipiv.resize(n, 0);
        self.col_max.clear();
        self.col_max.resize(n, 0.0);
        for j in 0..n {
            let col = &mut self.ab[j * ld + kl..j * ld + kl + rows];
            fill(j, col);
            self.col_max[j] = col.iter().fold(0.0f64, |big, &v| big.max(cabs1(v)));
        }
        self.factor()
    }

    /// In-place factorisation (`zgbtf2`); `Err` at the first pivot at or below `n ε` of its
    /// column's size.
    fn factor(&mut self) -> Result<(), SingularPivot> {
        let (n, kl, ku, ld) = (self.n, self.kl, self.ku, self.ld());
        let kv = kl + ku;
        let ab = &mut self.ab;
        let tol = n as f64 * f64::EPSILON;
        // Last column touched by the row interchanges so far.
        let mut ju = 0usize;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let col = j * ld + kv;
            let mut jp = 0;
            let mut best = cabs1(ab[col]);
            for t in 1..=km {
                let v = cabs1(ab[col + t]);
                if v > best {
                    best = v;
                    jp = t;
                }
            }
            self.ipiv[j] = j + jp;
            if !best.is_finite() || best <= tol * self.col_max[j] {
                return Err(SingularPivot { column: j });
            }
            ju = ju.max((j + ku + jp).min(n - 1));
            if jp != 0 {
                for c in j..=ju {
                    let base = c * ld + kv;
                    ab.swap(base + j - c, base + j + jp - c);
                }
            }
            if km == 0 {
                continue;
            }
            let inv = c64::new(1.0, 0.0) / ab[col];
            // Column j (the multipliers) and the columns right of it, as disjoint slices.
            let (left, right) = ab.split_at_mut((j + 1) * ld);
            let l = &mut left[col + 1..=col + km];
            l.iter_mut().for_each(|v| *v *= inv);
            // Rank-1 update of the trailing block, column by column (contiguous in memory).
            for c in j + 1..=ju {
                let base = c * ld + kv + j - c - (j + 1) * ld;
                let u = right[base];
                if u == c64::new(0.0, 0.0) {
                    continue;
                }
                for (a, &l) in right[base + 1..=base + km].iter_mut().zip(l.iter()) {
                    *a -= l * u;
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place (`zgbtrs`, no transpose).
    pub fn solve_in_place(&self, b: &mut [c64]) {
        let (n, kl, ld) = (self.n, self.kl, self.ld());
        let kv = kl + self.ku;
        assert_eq!(b.len(), n, "right-hand side of the wrong length");
        let ab = &self.ab;
        // L y = P b
        for j in 0..n {
            let p = self.ipiv[j];
            if p != j {
                b.swap(p, j);
            }
            let bj = b[j];
            if bj == c64::new(0.0, 0.0) {
                continue;
            }
            let km = kl.min(n - 1 - j);
            let col = j * ld + kv;
            for (x, &l) in b[j + 1..=j + km].iter_mut().zip(&ab[col + 1..=col + km]) {
                *x -= l * bj;
            }
        }
        // U x = y
        for j in (0..n).rev() {
            let col = j * ld + kv;
            b[j] /= ab[col];
            let bj = b[j];
            if bj == c64::new(0.0, 0.0) {
                continue;
            }
            let r0 = j.saturating_sub(kv);
            for (x, &u) in b[r0..j].iter_mut().zip(&ab[col + r0 - j..col]) {
                *x -= u * bj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic complex band matrix (LCG entries in [−1, 1]), dense copy beside it.
    fn random_band(n: usize, kl: usize, ku: usize, seed: u64) -> Vec<Vec<c64>> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut a = vec![vec![c64::new(0.0, 0.0); n]; n];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                if i <= j + kl && j <= i + ku {
                    *v = c64::new(next(), next());
                }
            }
        }
        a
    }

    /// `A x = b` with pivoting forced (random entries, no diagonal dominance): the residual
    /// `|A x − b|∞ / (|A|∞ |x|∞)` stays at round-off (≤ 1e-13: 30 unknowns, growth of partial
    /// pivoting small for random matrices).
    #[test]
    fn solves_a_random_band_with_pivoting() {
        let (n, kl, ku) = (30, 3, 2);
        let a = random_band(n, kl, ku, 7);
        let mut lu = BandLu::default();
        lu.factor_with(n, kl, ku, |j, col| {
            for (r, v) in col.iter_mut().enumerate() {
                let i = (j + r).checked_sub(ku).filter(|&i| i < n);
                *v = i.map_or(c64::new(0.0, 0.0), |i| a[i][j]);
            }
        })
        .unwrap();
        let b: Vec<c64> = (0..n).map(|i| c64::new(i as f64, 1.0)).collect();
        let mut x = b.clone();
        lu.solve_in_place(&mut x);
        let norm_a = a
            .iter()
            .map(|r| r.iter().map(|v| v.norm()).sum::<f64>())
            .fold(0.0, f64::max);
        let norm_x = x.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for (i, row) in a.iter().enumerate() {
            let ax: c64 = row.iter().zip(&x).map(|(a, x)| a * x).sum();
            let r = (ax - b[i]).norm() / (norm_a * norm_x);
            assert!(r < 1e-13, "row {i}: relative residual {r:e}");
        }
    }

    /// A zero column is refused at that column (the pivot test is relative, so 0 ≤ n ε · 0).
    #[test]
    fn refuses_a_singular_matrix() {
        let (n, kl, ku) = (6, 1, 1);
        let mut lu = BandLu::default();
        let err = lu.factor_with(n, kl, ku, |j, col| {
            let v = if j == 4 { 0.0 } else { 2.0 };
            col.iter_mut().for_each(|c| *c = c64::new(0.0, 0.0));
            col[ku] = c64::new(v, 0.0);
        });
        assert_eq!(err, Err(SingularPivot { column: 4 }));
    }
}
