//! Symmetric banded matrices and their `L D Lᵀ` factorisation, with the inertia (Sylvester's law).
//!
//! An FE rotor's plane matrices couple a node only with its neighbours: with 2 DOF per node
//! `(w, θ)` the half-bandwidth is 3, whatever the number of elements. Stored dense they cost
//! `n²` memory and `n³` work; stored by band they cost `n (kd + 1)` and `n kd²`.
//!
//! Storage: `data[i * (kd + 1) + (i − j)] = A_ij` for `j ≤ i ≤ j + kd` (the lower band by rows).
//!
//! `L D Lᵀ` without pivoting (`L` unit lower triangular with the same band, `D` diagonal) is the
//! classical Sturm-sequence factorisation of structural dynamics: by Sylvester's law of inertia the
//! number of negative `d_i` of `A − σ B` is the number of eigenvalues of the pencil `(A, B)` (`B`
//! positive definite) below `σ`. Without pivoting it is backward stable when `A` is definite; for an
//! indefinite shift the growth `max |l_ij| √|d_j|` is measured and reported, so that a count
//! computed from a growing factorisation is never trusted silently.
//!
//! No crate offers a symmetric banded `L D Lᵀ` with inertia (faer has dense and sparse Cholesky,
//! and a sparse Bunch-Kaufman whose pivoting destroys the Sturm count), hence this module.

use faer::Mat;

/// Calls `$f::<KD>` with the half-bandwidth `$kd` as a constant for the rotor's bands (3: the
/// plane form, 2 DOF a node; 7: both planes, 4 DOF a node), so that the inner loops over the band
/// have fixed lengths and unroll; `KD = 0` passes any other width at run time.
macro_rules! with_fixed_kd {
    ($kd:expr, $f:ident $(::<$($g:ty),*>)? ( $($arg:expr),* )) => {
        match $kd {
            3 => $f::<$($($g,)*)? 3>(3, $($arg),*),
            7 => $f::<$($($g,)*)? 7>(7, $($arg),*),
            kd => $f::<$($($g,)*)? 0>(kd, $($arg),*),
        }
    };
}
pub(crate) use with_fixed_kd;

/// The half-bandwidth: the constant `KD`, or `kd` when `KD = 0` (see [`with_fixed_kd`]).
#[inline(always)]
pub(crate) const fn width<const KD: usize>(kd: usize) -> usize {
    if KD == 0 {
        kd
    } else {
        KD
    }
}

/// A symmetric banded matrix (lower band stored).
#[derive(Clone, Debug, PartialEq)]
pub struct SymBand {
    n: usize,
    kd: usize,
    data: Vec<f64>,
}

static ZERO: f64 = 0.0;

impl SymBand {
    /// The zero `n × n` matrix of half-bandwidth `kd`.
    pub fn zeros(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            data: vec![0.0; n * (kd + 1)],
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

    #[inline]
    fn at(&self, i: usize, j: usize) -> Option<usize> {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        (i - j <= self.kd && i < self.n).then(|| i * (self.kd + 1) + (i - j))
    }

    /// `A_ij` (zero outside the band).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.at(i, j).map_or(0.0, |k| self.data[k])
    }

    /// `A_ij += v` and, by symmetry, `A_ji`. Panics outside the band (a programming error).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.at(i, j).expect("entry outside the band");
        self.data[k] += v;
    }

    /// `A += s B` (same shape).
    pub fn add_scaled(&mut self, s: f64, b: &SymBand) {
        assert_eq!((self.n, self.kd), (b.n, b.kd), "band shapes differ");
        for (a, b) in self.data.iter_mut().zip(&b.data) {
            *a += s * b;
        }
    }

    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.data[i * (self.kd + 1)]).collect()
    }

    /// `D A D` for the diagonal `D = diag(d)`.
    pub fn scaled(&self, d: &[f64]) -> SymBand {
        let mut out = self.clone();
        for i in 0..self.n {
            for k in 0..=self.kd.min(i) {
                out.data[i * (self.kd + 1) + k] *= d[i] * d[i - k];
            }
        }
        out
    }

    /// `y = A x` for the columns of `x` (`n × p`).
    pub fn mul(&self, x: &Mat<f64>) -> Mat<f64> {
        let mut y = Mat::<f64>::zeros(self.n, x.ncols());
        for c in 0..x.ncols() {
            self.mul_into(x.col_as_slice(c), y.col_as_slice_mut(c));
        }
        y
    }

    /// `y = A x` for one vector (no allocation).
    pub fn mul_into(&self, x: &[f64], y: &mut [f64]) {
        with_fixed_kd!(self.kd, band_mul::<_>(self.n, &self.data, x, y, |v| v));
    }

    /// The dense matrix.
    pub fn to_dense(&self) -> Mat<f64> {
        Mat::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }

    /// `L D Lᵀ` of `self − σ B` (`B` of the same shape, or `None` for `σ = 0`).
    pub fn ldlt_shifted(&self, sigma: f64, b: Option<&SymBand>) -> BandLdlt {
        let mut a = self.clone();
        if let Some(b) = b {
            a.add_scaled(-sigma, b);
        }
        BandLdlt::factor(a)
    }
}

impl std::ops::Index<(usize, usize)> for SymBand {
    type Output = f64;
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        self.at(i, j).map_or(&ZERO, |k| &self.data[k])
    }
}

/// `A = L D Lᵀ` of a symmetric banded matrix, without pivoting.
#[derive(Clone, Debug)]
pub struct BandLdlt {
    /// `L` below the diagonal in the band layout of [`SymBand`], `D` on the diagonal.
    f: SymBand,
    /// `max_ij |l_ij| √|d_j| / √max|a_ii|`: 1 for a definite matrix, large when the factorisation
    /// of an indefinite matrix has grown (then its inertia is not to be trusted).
    growth: f64,
    /// A pivot vanished to round-off: the matrix is singular (to working precision).
    singular: bool,
}

impl BandLdlt {
    fn factor(a: SymBand) -> Self {
        let mut f = Self {
            f: a,
            growth: 0.0,
            singular: false,
        };
        f.factor_in_place();
        f
    }

    /// An empty workspace for [`BandLdlt::factor_combination`].
    pub fn workspace() -> Self {
        Self::factor(SymBand::zeros(0, 0))
    }

    /// Refactors this workspace as `L D Lᵀ` of `Σ c_t A_t` (every `A_t` of one shape), reusing
    /// its storage: no allocation when the shape is unchanged.
    pub fn factor_combination(&mut self, terms: &[(f64, &SymBand)]) {
        let Some(&(_, first)) = terms.first() else {
            return;
        };
        if (self.f.n, self.f.kd) != (first.n, first.kd) {
            self.f = SymBand::zeros(first.n, first.kd);
        }
        self.f.data.fill(0.0);
        for &(c, a) in terms {
            assert_eq!((a.n, a.kd), (first.n, first.kd), "band shapes differ");
            for (d, v) in self.f.data.iter_mut().zip(&a.data) {
                *d += c * v;
            }
        }
        self.factor_in_place();
    }

    fn factor_in_place(&mut self) {
        let (n, kd) = (self.f.n, self.f.kd);
        let mut ld = vec![0.0; kd + 1]; // l_ik d_k for the row being built, by i − k
        let (growth, singular, _) =
            with_fixed_kd!(kd, factor_ldl_kd::<f64>(n, &mut self.f.data, &mut ld));
        self.growth = growth;
        self.singular = singular;
    }

    /// Number of negative pivots: the number of eigenvalues below the shift (Sylvester).
    pub fn negative_pivots(&self) -> usize {
        let w = self.f.kd + 1;
        (0..self.f.n).filter(|&i| self.f.data[i * w] < 0.0).count()
    }

    /// Growth of the factors (see the field); below ~1e3 the inertia is reliable.
    pub fn growth(&self) -> f64 {
        self.growth
    }

    /// A pivot was zero to working precision.
    pub fn is_singular(&self) -> bool {
        self.singular
    }

    /// Solves `A X = B` in place, column by column.
    pub fn solve_in_place(&self, x: &mut Mat<f64>) {
        for c in 0..x.ncols() {
            self.solve_slice(x.col_as_slice_mut(c));
        }
    }

    /// Solves `A x = b` in place for one vector (no allocation).
    pub fn solve_slice(&self, x: &mut [f64]) {
        with_fixed_kd!(
            self.f.kd,
            solve_factored::<_>(self.f.n, &self.f.data, x, |v| v, |d| d)
        );
    }
}

/// The scalar of a banded `L D Lᴴ` ([`factor_ldl_kd`]): `f64` (a symmetric matrix, `L D Lᵀ`)
/// or `c64` (a Hermitian one); `D` is real either way.
pub(crate) trait BandScalar:
    Copy
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<f64, Output = Self>
{
    /// The real part.
    fn re(self) -> f64;
    /// The scalar of real part `d` and no imaginary part.
    fn from_re(d: f64) -> Self;
    /// The complex conjugate.
    fn conj(self) -> Self;
    /// `Re(a conj(b))`.
    fn re_mul_conj(a: Self, b: Self) -> f64;
    /// A measure of the growth of `l_ij` on the pivot `d_j`, increasing with `|l_ij| √|d_j|`;
    /// [`BandScalar::growth`] turns the largest back into `max |l_ij| √|d_j|`.
    fn growth_term(l: Self, dj: f64) -> f64;
    fn growth(largest_term: f64) -> f64;
}

impl BandScalar for f64 {
    fn re(self) -> f64 {
        self
    }
    fn from_re(d: f64) -> f64 {
        d
    }
    fn conj(self) -> f64 {
        self
    }
    fn re_mul_conj(a: f64, b: f64) -> f64 {
        a * b
    }
    fn growth_term(l: f64, dj: f64) -> f64 {
        l.abs() * dj.abs().sqrt()
    }
    fn growth(largest_term: f64) -> f64 {
        largest_term
    }
}

impl BandScalar for faer::c64 {
    fn re(self) -> f64 {
        self.re
    }
    fn from_re(d: f64) -> Self {
        faer::c64::new(d, 0.0)
    }
    fn conj(self) -> Self {
        faer::c64::new(self.re, -self.im)
    }
    fn re_mul_conj(a: Self, b: Self) -> f64 {
        a.re * b.re + a.im * b.im
    }
    /// `|l_ij|² |d_j|`: no square root per entry.
    fn growth_term(l: Self, dj: f64) -> f64 {
        l.norm_sqr() * dj.abs()
    }
    fn growth(largest_term: f64) -> f64 {
        largest_term.sqrt()
    }
}

/// `L D Lᴴ` in place of the lower band `f` (layout of [`SymBand`]; `L D Lᵀ` for real `T`), `ld`
/// scratch of `kd + 1`: `l_ij d_j = a_ij − Σ_{k<j} l_ik d_k conj(l_jk)`,
/// `d_i = a_ii − Σ_{j<i} Re(l_ij d_j conj(l_ij))`, a pivot within `ε max|a_ii|` of zero set to
/// that floor (and the matrix flagged singular). Returns the growth
/// `max |l_ij| √|d_j| / √max|a_ii|`, whether a pivot vanished and the number of negative pivots.
/// Called through [`with_fixed_kd`].
#[inline(always)]
pub(crate) fn factor_ldl_kd<T: BandScalar, const KD: usize>(
    kd: usize,
    n: usize,
    f: &mut [T],
    ld: &mut [T],
) -> (f64, bool, usize) {
    let kd = width::<KD>(kd);
    let w = kd + 1;
    let amax = (0..n).fold(0.0f64, |m, i| m.max(f[i * w].re().abs()));
    let tiny = f64::EPSILON * amax.max(f64::MIN_POSITIVE);
    let mut st = Pivots {
        tiny,
        singular: false,
        growth: 0.0,
        negative: 0,
    };
    for i in 0..kd.min(n) {
        ldl_row(f, ld, &mut st, w, i, i);
    }
    for i in kd.min(n)..n {
        ldl_row(f, ld, &mut st, w, i, kd);
    }
    let growth = T::growth(st.growth) / amax.sqrt().max(f64::MIN_POSITIVE);
    (growth, st.singular, st.negative)
}

/// Running state of [`factor_ldl_kd`]: the pivot floor, the singular flag, the largest
/// [`BandScalar::growth_term`] and the negative pivots so far.
struct Pivots {
    tiny: f64,
    singular: bool,
    growth: f64,
    negative: usize,
}

/// Row `i` of [`factor_ldl_kd`], coupled to the `pmax` columns before it (band width `w`).
#[inline(always)]
fn ldl_row<T: BandScalar>(
    f: &mut [T],
    ld: &mut [T],
    st: &mut Pivots,
    w: usize,
    i: usize,
    pmax: usize,
) {
    let (before, rest) = f.split_at_mut(i * w);
    let row_i = &mut rest[..=pmax];
    // p = i − j from the farthest column in: l_ij d_j needs l_ik d_k for k < j, i.e. ld[q] for
    // q = i − k > p, already computed; l_jk is row j's entry q − p.
    for p in (1..=pmax).rev() {
        let j = i - p;
        let row_j = &before[j * w..j * w + pmax - p + 1];
        let mut s = row_i[p];
        for (&x, &y) in ld[p + 1..=pmax].iter().zip(&row_j[1..]) {
            s = s - x * y.conj();
        }
        ld[p] = s; // = l_ij d_j
        let dj = row_j[0].re();
        let l = s / dj;
        row_i[p] = l;
        st.growth = st.growth.max(T::growth_term(l, dj));
    }
    let mut d = row_i[0].re();
    for (&x, &l) in ld[1..=pmax].iter().zip(&row_i[1..]) {
        d -= T::re_mul_conj(x, l);
    }
    if d.abs() <= st.tiny {
        st.singular = true;
        d = if d < 0.0 { -st.tiny } else { st.tiny };
    }
    if d < 0.0 {
        st.negative += 1;
    }
    row_i[0] = T::from_re(d);
}

/// `y = A x` for the lower band `a` (layout of [`SymBand`]) of a symmetric (`conj` the
/// identity) or Hermitian (`conj` the conjugate) matrix: `A_ji = conj(A_ij)`; call it through
/// [`with_fixed_kd`] (`with_fixed_kd!(kd, band_mul::<_>(n, a, x, y, conj))`).
#[inline(always)]
pub(crate) fn band_mul<T, const KD: usize>(
    kd: usize,
    n: usize,
    a: &[T],
    x: &[T],
    y: &mut [T],
    conj: impl Fn(T) -> T,
) where
    T: Copy + Default + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    let kd = width::<KD>(kd);
    let w = kd + 1;
    assert!(
        a.len() >= n * w && x.len() >= n && y.len() >= n,
        "sizes differ"
    );
    y[..n].fill(T::default());
    // Row i couples to the `pmax = min(kd, i)` columns before it (a fixed `kd` past the first).
    for i in 0..kd.min(n) {
        band_mul_row(a, x, y, &conj, w, i, i);
    }
    for i in kd.min(n)..n {
        band_mul_row(a, x, y, &conj, w, i, kd);
    }
}

/// Row `i` of [`band_mul`] (and, by symmetry, its column above the diagonal).
#[inline(always)]
fn band_mul_row<T>(
    a: &[T],
    x: &[T],
    y: &mut [T],
    conj: &impl Fn(T) -> T,
    w: usize,
    i: usize,
    pmax: usize,
) where
    T: Copy + Default + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    let row = &a[i * w..i * w + pmax + 1];
    let xi = x[i];
    let mut s = row[0] * xi;
    for (&a, (&xj, yj)) in row[1..]
        .iter()
        .zip(x[i - pmax..i].iter().zip(&mut y[i - pmax..i]).rev())
    {
        s = s + a * xj;
        *yj = *yj + conj(a) * xi;
    }
    y[i] = y[i] + s;
}

/// Solves `L D Lᴴ x = b` in place (`x` holds `b`) for factors in the band layout of
/// [`SymBand`]: `L` strictly below the diagonal, `D_i = pivot(f_ii)` on it; `conj` is the
/// scalar's conjugate (the identity for real factors). Forward `L y = b`, `y /= D`, backward
/// `Lᴴ x = y` by rows of `L`. Called through [`with_fixed_kd`].
#[inline(always)]
pub(crate) fn solve_factored<T, const KD: usize>(
    kd: usize,
    n: usize,
    f: &[T],
    x: &mut [T],
    conj: impl Fn(T) -> T,
    pivot: impl Fn(T) -> f64,
) where
    T: Copy
        + std::ops::Sub<Output = T>
        + std::ops::Mul<Output = T>
        + std::ops::Div<f64, Output = T>,
{
    let kd = width::<KD>(kd);
    let w = kd + 1;
    assert!(
        x.len() >= n && f.len() >= n * w,
        "vector shorter than the matrix"
    );
    let edge = kd.min(n);
    for i in 0..edge {
        forward_row(f, x, w, i, i);
    }
    for i in edge..n {
        forward_row(f, x, w, i, kd);
    }
    for i in 0..n {
        x[i] = x[i] / pivot(f[i * w]);
    }
    for i in (edge..n).rev() {
        backward_row(f, x, &conj, w, i, kd);
    }
    for i in (0..edge).rev() {
        backward_row(f, x, &conj, w, i, i);
    }
}

/// Row `i` of the forward substitution `L y = b` (`pmax` entries of `L` left of the diagonal).
#[inline(always)]
fn forward_row<T>(f: &[T], x: &mut [T], w: usize, i: usize, pmax: usize)
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Mul<Output = T>,
{
    let row = &f[i * w + 1..i * w + pmax + 1];
    let mut s = x[i];
    for (&l, &xv) in row.iter().zip(x[i - pmax..i].iter().rev()) {
        s = s - l * xv;
    }
    x[i] = s;
}

/// Row `i` of `L` in the backward substitution `Lᴴ x = y` (by rows: `x_j −= conj(l_ij) x_i`).
#[inline(always)]
fn backward_row<T>(f: &[T], x: &mut [T], conj: &impl Fn(T) -> T, w: usize, i: usize, pmax: usize)
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Mul<Output = T>,
{
    let row = &f[i * w + 1..i * w + pmax + 1];
    let xi = x[i];
    for (&l, xv) in row.iter().zip(x[i - pmax..i].iter_mut().rev()) {
        *xv = *xv - conj(l) * xi;
    }
}

super::inertia::impl_inertia!(BandLdlt);

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize, kd: usize, shift: f64) -> SymBand {
        let mut a = SymBand::zeros(n, kd);
        for i in 0..n {
            a.add(i, i, 4.0 + (i as f64).sin() - shift);
            for k in 1..=kd.min(i) {
                a.add(i, i - k, ((i * 7 + k * 3) as f64).cos() / (k as f64 + 1.0));
            }
        }
        a
    }

    /// The factors rebuild the input to round-off, and solve it.
    #[test]
    fn ldlt_rebuilds_and_solves() {
        let a = test_matrix(40, 3, 0.0);
        let f = a.ldlt_shifted(0.0, None);
        let n = 40;
        let l = Mat::from_fn(n, n, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Equal => 1.0,
            std::cmp::Ordering::Greater => f.f.get(i, j),
            _ => 0.0,
        });
        let d = Mat::from_fn(n, n, |i, j| if i == j { f.f.get(i, i) } else { 0.0 });
        let rebuilt = &l * &d * l.transpose();
        let dense = a.to_dense();
        let err = (&rebuilt - &dense).norm_max();
        assert!(err < 1e-14 * dense.norm_max(), "{err}");
        let b = Mat::from_fn(n, 2, |i, c| (i + c) as f64);
        let mut x = b.clone();
        f.solve_in_place(&mut x);
        let r = (&dense * &x - &b).norm_max();
        assert!(r < 1e-12 * b.norm_max(), "{r}");
        // mul agrees with dense
        assert!((a.mul(&b) - &dense * &b).norm_max() < 1e-13 * dense.norm_max() * b.norm_max());
    }

    /// Sylvester's law: the negative pivots of A − σI count the eigenvalues below σ.
    #[test]
    fn inertia_counts_eigenvalues() {
        let a = test_matrix(30, 2, 0.0);
        let eig = a.to_dense().self_adjoint_eigen(faer::Side::Lower).unwrap();
        let mut lam: Vec<f64> = (0..30).map(|i| eig.S()[i]).collect();
        lam.sort_by(f64::total_cmp);
        let mut eye = SymBand::zeros(30, 2);
        for i in 0..30 {
            eye.add(i, i, 1.0);
        }
        for k in [0usize, 5, 13, 28] {
            let sigma = 0.5 * (lam[k] + lam[k + 1].min(lam[k] + 1.0));
            let f = a.ldlt_shifted(sigma, Some(&eye));
            assert_eq!(f.negative_pivots(), k + 1, "σ = {sigma}");
        }
    }
}
