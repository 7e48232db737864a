//! Hessenberg form of a state-space model and the O(n²) shifted solve behind frequency responses.
//!
//! `A = Q H Qᵀ` with `Q` orthogonal and `H` upper Hessenberg (faer's blocked Householder
//! reduction), so that
//!
//! ```text
//! C (sI − A)⁻¹ B + D = C̃ (sI − H)⁻¹ B̃ + D,   B̃ = Qᵀ B,  C̃ = C Q.
//! ```
//!
//! The reduction costs O(n³) once; each shift `s` then costs O(n²) for the elimination plus
//! O(n² m) for the back-substitutions, instead of O(n³) for a dense LU.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::linalg::householder::{
    apply_block_householder_sequence_on_the_right_in_place_scratch,
    apply_block_householder_sequence_on_the_right_in_place_with_conj,
    apply_block_householder_sequence_transpose_on_the_left_in_place_scratch,
    apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj,
};
use faer::linalg::qr::no_pivoting::factor::recommended_block_size;
use faer::{c64, Conj, Mat};

use super::modal_form::ModalForm;
use super::model::StateSpace;

/// `H`, `B̃`, `C̃` (row-major) and `D` of a system.
#[derive(Debug, Clone)]
pub(crate) struct HessenbergForm {
    n: usize,
    m: usize,
    p: usize,
    /// `H`, row-major n×n (entries below the subdiagonal are zero).
    h: Vec<f64>,
    /// `Qᵀ B`, row-major n×m.
    b: Vec<f64>,
    /// `C Q`, row-major p×n.
    c: Vec<f64>,
    /// `D`, row-major p×m.
    d: Vec<f64>,
    /// `max |H_ij|`, the scale for the singularity test.
    h_max: f64,
}

/// Scratch space for [`HessenbergForm::evaluate`] (one per thread).
pub(crate) struct Workspace {
    lu: Vec<c64>,
    x: Vec<c64>,
}

fn row_major(m: &Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// `|re| + |im|`, the usual cheap modulus for pivoting.
fn abs1(z: c64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// `A`, `B`, `C` after diagonal balancing, `D⁻¹ A D`, `D⁻¹ B`, `C D` with `D` in powers of 2
/// (exact): the transfer function is unchanged, and `sI − A` of an AMB loop (1e-6 m next to
/// 1e4 A/m gains) loses far fewer digits. The matrices as given when balancing fails.
fn balanced(sys: &StateSpace) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let mut h = sys.a().to_owned();
    let mut b = sys.b().to_owned();
    let mut c = sys.c().to_owned();
    if let Ok(bal) = crate::linalg::balance::balance(h.as_ref()) {
        let d = &bal.scale;
        h = bal.matrix;
        for i in 0..n {
            for j in 0..m {
                b[(i, j)] /= d[i];
            }
            for k in 0..p {
                c[(k, i)] *= d[i];
            }
        }
    }
    (h, b, c)
}

/// `H = Qᵀ A Q` (Householder reduction to upper Hessenberg form, the entries below the
/// subdiagonal set to zero), `Qᵀ B` and `C Q` in place; `n > 2`.
fn reduce(h: &mut Mat<f64>, b: &mut Mat<f64>, c: &mut Mat<f64>) {
    let (n, m, p) = (h.nrows(), b.ncols(), c.nrows());
    let par = faer::get_global_parallelism();
    let bs = recommended_block_size::<f64>(n - 1, n - 1);
    let mut householder = Mat::<f64>::zeros(bs, n - 1);
    let req = hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default())
        .or(
            apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<f64>(
                n - 1,
                bs,
                m,
            ),
        )
        .or(apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(n - 1, bs, p));
    let mut mem = MemBuffer::new(req);
    let stack = MemStack::new(&mut mem);
    hessenberg_in_place(
        h.as_mut(),
        householder.as_mut(),
        par,
        stack,
        Default::default(),
    );
    let basis = h.as_ref().submatrix(1, 0, n - 1, n - 1);
    apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
        basis,
        householder.as_ref(),
        Conj::No,
        b.as_mut().subrows_mut(1, n - 1),
        par,
        stack,
    );
    apply_block_householder_sequence_on_the_right_in_place_with_conj(
        basis,
        householder.as_ref(),
        Conj::No,
        c.as_mut().subcols_mut(1, n - 1),
        par,
        stack,
    );
    for j in 0..n {
        for i in j + 2..n {
            h[(i, j)] = 0.0;
        }
    }
}

impl HessenbergForm {
    /// Reduces `sys.a()` to Hessenberg form and transforms `B` and `C` with the same `Q`.
    pub(crate) fn new(sys: &StateSpace) -> Self {
        let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
        let (mut h, mut b, mut c) = balanced(sys);
        if n > 2 {
            reduce(&mut h, &mut b, &mut c);
        }
        let h_max = if n == 0 { 0.0 } else { h.norm_max() };
        Self {
            n,
            m,
            p,
            h: row_major(&h),
            b: row_major(&b),
            c: row_major(&c),
            d: row_major(&sys.d().to_owned()),
            h_max,
        }
    }

    /// The modal form of this system ([`ModalForm::new`]), `None` where it is not accurate.
    pub(crate) fn modal(&self) -> Option<ModalForm> {
        let dims = (self.n, self.m, self.p);
        ModalForm::new(dims, &self.h, &self.b, &self.c, &self.d, self.h_max)
    }

    pub(crate) fn workspace(&self) -> Workspace {
        Workspace {
            lu: vec![c64::new(0.0, 0.0); self.n * self.n],
            x: vec![c64::new(0.0, 0.0); self.n * self.m],
        }
    }

    /// `C̃ (sI − H)⁻¹ B̃ + D` (p×m), or `None` if `sI − H` is singular to working precision (a
    /// pivot `≤ ε (max|H_ij| + |s|)`, i.e. `s` is numerically a pole) or the result overflows.
    ///
    /// Gaussian elimination with partial pivoting between rows `k` and `k + 1` (the only candidates
    /// in a Hessenberg matrix), then back-substitution, all on row-major buffers.
    pub(crate) fn evaluate(&self, s: c64, ws: &mut Workspace) -> Option<Mat<c64>> {
        let (n, m) = (self.n, self.m);
        let lu = &mut ws.lu;
        let x = &mut ws.x;
        for i in 0..n {
            let first = i.saturating_sub(1);
            for j in first..n {
                lu[i * n + j] = c64::new(-self.h[i * n + j], 0.0);
            }
            lu[i * n + i] += s;
        }
        for (xi, &bi) in x.iter_mut().zip(&self.b) {
            *xi = c64::new(bi, 0.0);
        }
        for k in 0..n.saturating_sub(1) {
            if abs1(lu[(k + 1) * n + k]) > abs1(lu[k * n + k]) {
                for j in k..n {
                    lu.swap(k * n + j, (k + 1) * n + j);
                }
                for j in 0..m {
                    x.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let pivot = lu[k * n + k];
            if pivot == c64::new(0.0, 0.0) {
                return None;
            }
            let l = lu[(k + 1) * n + k] / pivot;
            let (upper, lower) = lu.split_at_mut((k + 1) * n);
            for (dst, src) in lower[k + 1..n]
                .iter_mut()
                .zip(&upper[k * n + k + 1..k * n + n])
            {
                *dst -= l * *src;
            }
            let (xu, xl) = x.split_at_mut((k + 1) * m);
            for (dst, src) in xl[..m].iter_mut().zip(&xu[k * m..k * m + m]) {
                *dst -= l * *src;
            }
        }
        let tol = f64::EPSILON * (self.h_max + s.norm());
        for i in (0..n).rev() {
            let pivot = lu[i * n + i];
            if abs1(pivot) <= tol {
                return None;
            }
            let (xu, xl) = x.split_at_mut((i + 1) * m);
            let xi = &mut xu[i * m..];
            for j in i + 1..n {
                let u = lu[i * n + j];
                for (dst, src) in xi.iter_mut().zip(&xl[(j - i - 1) * m..(j - i) * m]) {
                    *dst -= u * *src;
                }
            }
            let inv = pivot.inv();
            for v in xi.iter_mut() {
                *v *= inv;
            }
        }
        let g = Mat::from_fn(self.p, m, |i, j| {
            let mut acc = c64::new(self.d[i * m + j], 0.0);
            for k in 0..n {
                acc += x[k * m + j] * self.c[i * n + k];
            }
            acc
        });
        let finite = (0..self.p).all(|i| (0..m).all(|j| g[(i, j)].is_finite()));
        finite.then_some(g)
    }
}
