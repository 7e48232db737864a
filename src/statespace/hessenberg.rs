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

/// Scratch space for [`HessenbergForm::evaluate`] (one per thread): the shifted matrix and the
/// right-hand sides with real and imaginary parts in separate arrays, so that the row updates
/// run on contiguous reals (the same operations as on complex numbers, in the same order).
pub(crate) struct Workspace {
    lu_re: Vec<f64>,
    lu_im: Vec<f64>,
    x_re: Vec<f64>,
    x_im: Vec<f64>,
}

/// `dst −= l · src` elementwise on split complex arrays (`l` complex): the products and
/// differences of complex arithmetic, written out.
fn sub_scaled(l: c64, dst: (&mut [f64], &mut [f64]), src: (&[f64], &[f64])) {
    let (dr, di) = dst;
    let (sr, si) = src;
    for (((dr, di), &sr), &si) in dr.iter_mut().zip(di.iter_mut()).zip(sr).zip(si) {
        *dr -= l.re * sr - l.im * si;
        *di -= l.re * si + l.im * sr;
    }
}

/// Swaps entries `a` and `b` of both parts.
fn swap2(re: &mut [f64], im: &mut [f64], a: usize, b: usize) {
    re.swap(a, b);
    im.swap(a, b);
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

impl HessenbergForm {
    /// Reduces `sys.a()` to Hessenberg form and transforms `B` and `C` with the same `Q`.
    pub(crate) fn new(sys: &StateSpace) -> Self {
        let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
        let mut h = sys.a().to_owned();
        let mut b = sys.b().to_owned();
        let mut c = sys.c().to_owned();
        // Diagonal balancing first, D⁻¹ A D, D⁻¹ B, C D with D in powers of 2 (exact): the
        // transfer function is unchanged, and sI − A of an AMB loop (1e-6 m next to 1e4 A/m
        // gains) loses far fewer digits.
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
        if n > 2 {
            let par = faer::get_global_parallelism();
            let bs = recommended_block_size::<f64>(n - 1, n - 1);
            let mut householder = Mat::<f64>::zeros(bs, n - 1);
            let req =
                hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default())
                    .or(
                        apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<
                            f64,
                        >(n - 1, bs, m),
                    )
                    .or(
                        apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(
                            n - 1,
                            bs,
                            p,
                        ),
                    );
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

    pub(crate) fn workspace(&self) -> Workspace {
        let (nn, nm) = (self.n * self.n, self.n * self.m);
        Workspace {
            lu_re: vec![0.0; nn],
            lu_im: vec![0.0; nn],
            x_re: vec![0.0; nm],
            x_im: vec![0.0; nm],
        }
    }

    /// `C̃ (sI − H)⁻¹ B̃ + D` (p×m), or `None` if `sI − H` is singular to working precision (a
    /// pivot `≤ ε (max|H_ij| + |s|)`, i.e. `s` is numerically a pole) or the result overflows.
    ///
    /// Gaussian elimination with partial pivoting between rows `k` and `k + 1` (the only candidates
    /// in a Hessenberg matrix), then back-substitution, all on row-major buffers.
    pub(crate) fn evaluate(&self, s: c64, ws: &mut Workspace) -> Option<Mat<c64>> {
        let (n, m) = (self.n, self.m);
        let (lr, li) = (&mut ws.lu_re, &mut ws.lu_im);
        let (xr, xi) = (&mut ws.x_re, &mut ws.x_im);
        let at = |re: &[f64], im: &[f64], k: usize| c64::new(re[k], im[k]);
        for i in 0..n {
            let first = i.saturating_sub(1);
            for j in first..n {
                lr[i * n + j] = -self.h[i * n + j];
                li[i * n + j] = 0.0;
            }
            lr[i * n + i] += s.re;
            li[i * n + i] += s.im;
        }
        xr.copy_from_slice(&self.b);
        xi.fill(0.0);
        for k in 0..n.saturating_sub(1) {
            if abs1(at(lr, li, (k + 1) * n + k)) > abs1(at(lr, li, k * n + k)) {
                for j in k..n {
                    swap2(lr, li, k * n + j, (k + 1) * n + j);
                }
                for j in 0..m {
                    swap2(xr, xi, k * m + j, (k + 1) * m + j);
                }
            }
            let pivot = at(lr, li, k * n + k);
            if pivot == c64::new(0.0, 0.0) {
                return None;
            }
            let l = at(lr, li, (k + 1) * n + k) / pivot;
            let ((ur, lwr), (ui, lwi)) =
                (lr.split_at_mut((k + 1) * n), li.split_at_mut((k + 1) * n));
            let row = k * n + k + 1..k * n + n;
            sub_scaled(
                l,
                (&mut lwr[k + 1..n], &mut lwi[k + 1..n]),
                (&ur[row.clone()], &ui[row]),
            );
            let ((xur, xlr), (xui, xli)) =
                (xr.split_at_mut((k + 1) * m), xi.split_at_mut((k + 1) * m));
            let row = k * m..k * m + m;
            sub_scaled(
                l,
                (&mut xlr[..m], &mut xli[..m]),
                (&xur[row.clone()], &xui[row]),
            );
        }
        let tol = f64::EPSILON * (self.h_max + s.norm());
        for i in (0..n).rev() {
            let pivot = at(lr, li, i * n + i);
            if abs1(pivot) <= tol {
                return None;
            }
            let ((xur, xlr), (xui, xli)) =
                (xr.split_at_mut((i + 1) * m), xi.split_at_mut((i + 1) * m));
            let (dr, di) = (&mut xur[i * m..], &mut xui[i * m..]);
            for j in i + 1..n {
                let u = at(lr, li, i * n + j);
                let src = (j - i - 1) * m..(j - i) * m;
                sub_scaled(u, (&mut *dr, &mut *di), (&xlr[src.clone()], &xli[src]));
            }
            let inv = pivot.inv();
            for (r, im) in dr.iter_mut().zip(di.iter_mut()) {
                let v = c64::new(*r, *im) * inv;
                (*r, *im) = (v.re, v.im);
            }
        }
        let x = (&*xr, &*xi);
        let g = Mat::from_fn(self.p, m, |i, j| {
            let mut acc = c64::new(self.d[i * m + j], 0.0);
            for k in 0..n {
                acc += c64::new(x.0[k * m + j], x.1[k * m + j]) * self.c[i * n + k];
            }
            acc
        });
        let finite = (0..self.p).all(|i| (0..m).all(|j| g[(i, j)].is_finite()));
        finite.then_some(g)
    }
}
