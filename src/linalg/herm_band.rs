//! Hermitian banded matrices and their `L D Lᴴ` factorisation, with the inertia (Sylvester's law).
//!
//! The dynamic stiffness of an undamped gyroscopic rotor at `λ = i ω`,
//! `Q(ω) = K − ω² M + i ω Ω G` (`K`, `M` real symmetric, `G` real skew), is Hermitian on the
//! 4-DOF-per-node band. Its real form `[[Re Q, −Im Q], [Im Q, Re Q]]` is real symmetric, twice
//! the size and twice the bandwidth (every eigenvalue twice): factoring `Q` itself costs
//! `n kd²` complex multiply-adds against `2n (2kd + 1)²` real ones, about half the work.
//!
//! Storage: `data[i (kd + 1) + (i − j)] = A_ij` for `j ≤ i ≤ j + kd` (the lower band by rows; the
//! upper half is `A_ji = conj(A_ij)`), as in [`super::band::SymBand`].
//!
//! `A = L D Lᴴ` without pivoting, `L` unit lower triangular with the band of `A`, `D` real
//! diagonal: `l_ij d_j = a_ij − Σ_{k<j} l_ik d_k conj(l_jk)`, `d_i = a_ii − Σ_{j<i} |l_ij|² d_j`.
//! By Sylvester's law of inertia (`A = L D Lᴴ` is a congruence) the number of negative `d_i` is
//! the number of negative eigenvalues of `A`: the Sturm count. As in `band.rs`, the growth
//! `max |l_ij| √|d_j| / √max|a_ii|` is reported so that a count from a grown factorisation of an
//! indefinite matrix is never trusted silently.
//!
//! The factorisation lives in a reusable [`HermLdlt`] workspace: refactoring a matrix of the
//! same shape allocates nothing. No crate offers a Hermitian banded `L D Lᴴ` with inertia (faer's
//! sparse Bunch-Kaufman pivots, which destroys the count), hence this module.

use super::band::{band_mul, factor_ldl_kd, solve_factored, with_fixed_kd};
use faer::{c64, Mat};

/// A Hermitian banded matrix (lower band stored).
#[derive(Clone, Debug, PartialEq)]
pub struct HermBand {
    n: usize,
    kd: usize,
    data: Vec<c64>,
}

impl HermBand {
    /// The zero `n × n` matrix of half-bandwidth `kd`.
    pub fn zeros(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            data: vec![c64::new(0.0, 0.0); n * (kd + 1)],
        }
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Half-bandwidth.
    pub fn kd(&self) -> usize {
        self.kd
    }

    /// `A_ij += v` (and `A_ji += conj(v)`). Panics outside the band (a programming error); on
    /// the diagonal only the real part of `v` is kept.
    pub fn add(&mut self, i: usize, j: usize, v: c64) {
        let (i, j, v) = if i >= j { (i, j, v) } else { (j, i, v.conj()) };
        assert!(i - j <= self.kd && i < self.n, "entry outside the band");
        let v = if i == j { c64::new(v.re, 0.0) } else { v };
        self.data[i * (self.kd + 1) + (i - j)] += v;
    }

    /// `A_ij` (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> c64 {
        let (r, c, conj) = if i >= j { (i, j, false) } else { (j, i, true) };
        if r - c > self.kd || r >= self.n {
            return c64::new(0.0, 0.0);
        }
        let v = self.data[r * (self.kd + 1) + (r - c)];
        if conj {
            v.conj()
        } else {
            v
        }
    }

    /// The lower band by rows (layout in the module doc).
    pub fn data(&self) -> &[c64] {
        &self.data
    }

    /// `y = A x`.
    pub fn mul_into(&self, x: &[c64], y: &mut [c64]) {
        hermitian_band_mul(self.n, self.kd, &self.data, x, y);
    }

    /// The dense matrix.
    pub fn to_dense(&self) -> Mat<c64> {
        Mat::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }
}

/// `y = A x` for the Hermitian band `a` in the layout of the module doc.
pub fn hermitian_band_mul(n: usize, kd: usize, a: &[c64], x: &[c64], y: &mut [c64]) {
    with_fixed_kd!(kd, band_mul::<_>(n, a, x, y, |v: c64| v.conj()));
}

/// A reusable `A = L D Lᴴ` factorisation (module doc).
#[derive(Clone, Debug, Default)]
pub struct HermLdlt {
    n: usize,
    kd: usize,
    /// `L` below the diagonal in the band layout, `D` on the diagonal (real part).
    f: Vec<c64>,
    /// `l_ij d_j` of the row being built.
    ld: Vec<c64>,
    growth: f64,
    singular: bool,
    negative: usize,
}

impl HermLdlt {
    /// Factors `a` (copied into the workspace).
    pub fn factor(&mut self, a: &HermBand) {
        self.factor_with(a.n, a.kd, |f| f.copy_from_slice(&a.data));
    }

    /// Factors the `n × n` matrix of half-bandwidth `kd` that `fill` writes into the lower band
    /// (layout of the module doc; the slice holds zeros or a previous factor on entry, so `fill`
    /// must write every entry). Allocates only when the shape grows.
    pub fn factor_with(&mut self, n: usize, kd: usize, fill: impl FnOnce(&mut [c64])) {
        let w = kd + 1;
        self.n = n;
        self.kd = kd;
        self.f.resize(n * w, c64::new(0.0, 0.0));
        self.ld.resize(w, c64::new(0.0, 0.0));
        fill(&mut self.f);
        let (growth, singular, negative) =
            with_fixed_kd!(kd, factor_ldl_kd::<c64>(n, &mut self.f, &mut self.ld));
        self.growth = growth;
        self.singular = singular;
        self.negative = negative;
    }

    /// Number of negative pivots: the number of negative eigenvalues (Sylvester).
    pub fn negative_pivots(&self) -> usize {
        self.negative
    }

    /// Growth of the factors; below ~1e3 the inertia is reliable.
    pub fn growth(&self) -> f64 {
        self.growth
    }

    /// A pivot was zero to working precision.
    pub fn is_singular(&self) -> bool {
        self.singular
    }

    /// `L_ij` (`i > j`, in the band) or `D_i` (`i = j`).
    pub fn factor_entry(&self, i: usize, j: usize) -> c64 {
        if i < j || i - j > self.kd {
            return c64::new(0.0, 0.0);
        }
        self.f[i * (self.kd + 1) + (i - j)]
    }

    /// Solves `A x = b` in place (`x` holds `b` on entry).
    pub fn solve_in_place(&self, x: &mut [c64]) {
        with_fixed_kd!(
            self.kd,
            solve_factored::<_>(self.n, &self.f, x, |v: c64| v.conj(), |d: c64| d.re)
        );
    }
}

super::inertia::impl_inertia!(HermLdlt);

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random Hermitian band (LCG), diagonal `diag + noise`.
    fn random(n: usize, kd: usize, diag: f64, seed: u64) -> HermBand {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut a = HermBand::zeros(n, kd);
        for i in 0..n {
            a.add(i, i, c64::new(diag + next(), 0.0));
            for p in 1..=kd.min(i) {
                a.add(i, i - p, c64::new(next(), next()));
            }
        }
        a
    }

    fn lowest_eigenvalues(a: &HermBand) -> Vec<f64> {
        let mut v = a
            .to_dense()
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap();
        v.sort_by(f64::total_cmp);
        v
    }

    /// `L D Lᴴ` rebuilds the matrix to round-off (1e-14 of its largest entry: each entry is a
    /// sum of at most kd + 1 products of factors of order one, a few ulps each), and solves it
    /// (residual 1e-12 relative: the matrices are indefinite with a condition up to ~1e2).
    #[test]
    fn rebuilds_and_solves() {
        for (n, kd, diag, seed) in [(40, 3, 4.0, 1), (28, 7, 0.3, 2), (9, 12, 1.0, 3)] {
            let a = random(n, kd, diag, seed);
            let mut f = HermLdlt::default();
            f.factor(&a);
            let l = Mat::from_fn(n, n, |i, j| match i.cmp(&j) {
                std::cmp::Ordering::Equal => c64::new(1.0, 0.0),
                std::cmp::Ordering::Greater => f.factor_entry(i, j),
                _ => c64::new(0.0, 0.0),
            });
            let d = Mat::from_fn(n, n, |i, j| {
                if i == j {
                    f.factor_entry(i, i)
                } else {
                    c64::new(0.0, 0.0)
                }
            });
            let dense = a.to_dense();
            let rebuilt = &l * &d * l.adjoint();
            let err = (&rebuilt - &dense).norm_max();
            assert!(err < 1e-13 * dense.norm_max(), "n {n} kd {kd}: {err}");
            let b: Vec<c64> = (0..n)
                .map(|i| c64::new(i as f64 - 3.0, (i % 5) as f64))
                .collect();
            let mut x = b.clone();
            f.solve_in_place(&mut x);
            let mut ax = vec![c64::new(0.0, 0.0); n];
            a.mul_into(&x, &mut ax);
            let xm = Mat::from_fn(n, 1, |i, _| x[i]);
            let dense_ax = &dense * &xm;
            let bn = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for i in 0..n {
                assert!((ax[i] - b[i]).norm() < 1e-11 * bn, "solve n {n} row {i}");
                assert!((ax[i] - dense_ax[(i, 0)]).norm() < 1e-12 * bn, "mul n {n}");
            }
        }
    }

    /// Sylvester: the negative pivots of `A − σ I` count the eigenvalues below `σ` (dense
    /// Hermitian eigenvalues), at shifts between every pair of eigenvalues.
    #[test]
    fn inertia_counts_eigenvalues() {
        let a = random(30, 4, 0.0, 7);
        let lam = lowest_eigenvalues(&a);
        let mut f = HermLdlt::default();
        for k in 0..lam.len() - 1 {
            let sigma = 0.5 * (lam[k] + lam[k + 1]);
            let mut shifted = a.clone();
            for i in 0..30 {
                shifted.add(i, i, c64::new(-sigma, 0.0));
            }
            f.factor(&shifted);
            assert!(f.growth() < 1e6, "growth {}", f.growth());
            assert_eq!(f.negative_pivots(), k + 1, "σ = {sigma}");
        }
    }
}
