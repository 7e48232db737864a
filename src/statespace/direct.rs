//! The transfer matrix at one point by one dense LU solve, for a system evaluated at a single
//! frequency (a 1× response at one speed: the plant changes with the speed, so nothing is
//! reused between points).
//!
//! ```text
//! G(s) = C̃ (sI − Ã)⁻¹ B̃ + D,   Ã = T⁻¹ A T,  B̃ = T⁻¹ B,  C̃ = C T,
//! ```
//!
//! with the same exact diagonal balancing `T` (powers of 2) as the Hessenberg route
//! ([`super::hessenberg`]), then `sI − Ã` factored by LU with partial pivoting. For one point
//! this costs `(8/3) n³` real flops in complex arithmetic against the Hessenberg reduction's
//! `(10/3) n³` plus the transformation of `B` and `C`; both are backward stable (Golub & Van
//! Loan, *Matrix Computations*, §3.4 and §7.4), so the two agree to round-off. A pivot
//! `≤ ε (max|Ã_ij| + |s|)` (`s` numerically a pole) or a non-finite result gives `None`, the
//! test [`super::hessenberg::HessenbergForm::evaluate`] makes on its `H`.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::model::StateSpace;

/// `G(s)` of `sys` by one balanced LU solve (module doc), `None` at a pole or on overflow.
pub(crate) fn evaluate_once(sys: &StateSpace, s: c64) -> Option<Mat<c64>> {
    let (n, m) = (sys.nstates(), sys.ninputs());
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let (bal, scale) = match crate::linalg::balance::balance(a) {
        Ok(bal) => (bal.matrix, bal.scale),
        Err(_) => (a.to_owned(), vec![1.0; n]),
    };
    let a_max = if n == 0 { 0.0 } else { bal.norm_max() };
    let shifted = Mat::from_fn(n, n, |i, j| {
        let diag = if i == j { s } else { c64::new(0.0, 0.0) };
        diag - c64::new(bal[(i, j)], 0.0)
    });
    let rhs = Mat::from_fn(n, m, |i, j| c64::new(b[(i, j)] / scale[i], 0.0));
    let lu = shifted.partial_piv_lu();
    let tol = f64::EPSILON * (a_max + s.norm());
    let u = lu.U();
    if (0..n).any(|i| u[(i, i)].re.abs() + u[(i, i)].im.abs() <= tol) {
        return None;
    }
    let x = lu.solve(&rhs);
    let ct = Mat::from_fn(c.nrows(), n, |i, j| c64::new(c[(i, j)] * scale[j], 0.0));
    let d = sys.d();
    let g = &ct * &x + Mat::from_fn(d.nrows(), d.ncols(), |i, j| c64::new(d[(i, j)], 0.0));
    let finite = g.col_iter().all(|col| col.iter().all(|v| v.is_finite()));
    finite.then_some(g)
}
