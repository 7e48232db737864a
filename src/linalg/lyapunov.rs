//! Continuous Lyapunov equations by the matrix sign function, and the sign iteration itself.
//!
//! Conventions (A must be Hurwitz stable, Q symmetric):
//! * [`solve_lyapunov`]: Aᵀ X + X A + Q = 0 (observability form, the one Newton–Kleinman needs);
//! * [`solve_lyapunov_dual`]: A X + X Aᵀ + Q = 0 (controllability form);
//! * [`controllability_gramian`]: A W + W Aᵀ + B Bᵀ = 0; [`observability_gramian`]:
//!   Aᵀ W + W A + Cᵀ C = 0.
//!
//! Method (Roberts 1971, Byers 1987). For stable A,
//! sign([[Aᵀ, Q], [0, −A]]) = [[−I, 2X], [0, I]], and the Newton iteration for the sign function
//! Z ← (Z/c + c Z⁻¹)/2 keeps the block-triangular form, so it runs on n×n blocks:
//! A_{k+1} = (A_k/c_k + c_k A_k⁻¹)/2,  Q_{k+1} = (Q_k/c_k + c_k A_k⁻ᵀ Q_k A_k⁻¹)/2,
//! with A_k → −I and Q_k → 2X. c_k = |det A_k|^{1/n} (determinant scaling) until the relative
//! change drops below 1e-2. If A is unstable A_k tends to sign(A) ≠ −I, and the number of
//! eigenvalues in the right half-plane is (n + tr sign(A))/2: that is reported as
//! [`LinalgError::NotStable`]. The iteration needs only LU factorisations.
//!
//! Why hand-written: faer has no real Schur form (so no Bartels–Stewart) and no crate offers a
//! Lyapunov solver on faer matrices. A is balanced first ([`super::balance`]): with
//! Ã = D⁻¹ A D the equation becomes Ãᵀ X̃ + X̃ Ã + D Q D = 0 with X = D⁻¹ X̃ D⁻¹, exactly.

use faer::{Mat, MatRef, Scale};

use super::balance::balance;
use super::error::{check_finite, check_shape, check_square, check_symmetric, LinalgError};

/// Iteration cap of the sign function: with determinant scaling 10–20 iterations are typical;
/// 100 allows for eigenvalues very near the imaginary axis before giving up.
const MAX_SIGN_ITERATIONS: usize = 100;
/// Scaling is switched off once the relative change is below this (it then hampers the
/// quadratic convergence).
const SCALING_OFF: f64 = 1e-2;

/// Result of [`sign_iteration`].
pub(crate) struct Sign {
    /// The converged sign matrix.
    pub z: Mat<f64>,
    /// Iterations done.
    pub iterations: usize,
}

/// Newton iteration for the matrix sign function of `z`, with determinant scaling.
///
/// After each step `after_step(z_new, inv_old, c)` is called with the new iterate, the inverse of
/// the previous one and the scaling factor used, so that callers can carry coupled blocks (the
/// Lyapunov right-hand side) or re-impose structure (Hamiltonian symmetry). Stops when the relative
/// Frobenius change is below n·ε·10, or stagnates below 1e-6 (rounding level reached).
pub(crate) fn sign_iteration(
    mut z: Mat<f64>,
    method: &'static str,
    mut after_step: impl FnMut(&mut Mat<f64>, &Mat<f64>, f64),
) -> Result<Sign, LinalgError> {
    let n = z.nrows();
    let tol = 10.0 * n as f64 * f64::EPSILON;
    let mut scaling = true;
    let mut last = f64::INFINITY;
    for iterations in 1..=MAX_SIGN_ITERATIONS {
        let lu = z.partial_piv_lu();
        let u = lu.U();
        let log_det: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
        if !log_det.is_finite() {
            // An exactly singular iterate: an eigenvalue sits on the imaginary axis.
            return Err(LinalgError::NotStable { unstable: None });
        }
        let inv = faer::linalg::solvers::DenseSolveCore::inverse(&lu);
        let c = if scaling {
            (log_det / n as f64).exp()
        } else {
            1.0
        };
        let mut next = Mat::from_fn(n, n, |i, j| 0.5 * (z[(i, j)] / c + c * inv[(i, j)]));
        after_step(&mut next, &inv, c);
        let norm = next.norm_l2();
        if !norm.is_finite() {
            return Err(LinalgError::NotStable { unstable: None });
        }
        let change = (&next - &z).norm_l2() / norm;
        z = next;
        if change <= tol || (change < 1e-6 && change > 0.5 * last) {
            return Ok(Sign { z, iterations });
        }
        if change < SCALING_OFF {
            scaling = false;
        }
        last = change;
    }
    Err(LinalgError::NoConvergence {
        method,
        iterations: MAX_SIGN_ITERATIONS,
        last_change: last,
    })
}

/// Number of eigenvalues in the right half-plane implied by a converged sign matrix (its trace
/// is #unstable − #stable), or `None` when the iterate is not a sign matrix (‖S² − I‖ large).
pub(crate) fn unstable_count(s: MatRef<'_, f64>) -> Option<usize> {
    let n = s.nrows();
    let square = s * s;
    let dist = (&square - Mat::<f64>::identity(n, n)).norm_l2() / (n as f64).sqrt();
    if dist > 1e-4 {
        return None;
    }
    let trace: f64 = (0..n).map(|i| s[(i, i)]).sum();
    Some(((n as f64 + trace) / 2.0).round().max(0.0) as usize)
}

/// Solves Aᵀ X + X A + Q = 0 for stable A without validation or balancing; returns X and the
/// number of sign iterations.
fn lyapunov_unchecked(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<(Mat<f64>, usize), LinalgError> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Mat::zeros(0, 0), 0));
    }
    let mut f = q.to_owned();
    let sign = sign_iteration(a.to_owned(), "Lyapunov sign iteration", |_, inv, c| {
        let t = inv.transpose() * &f * inv;
        f = Mat::from_fn(n, n, |i, j| {
            0.25 * ((f[(i, j)] + f[(j, i)]) / c + c * (t[(i, j)] + t[(j, i)]))
        });
    })?;
    let dist = (&sign.z + Mat::<f64>::identity(n, n)).norm_l2() / (n as f64).sqrt();
    if dist > 1e-6 {
        return Err(LinalgError::NotStable {
            unstable: unstable_count(sign.z.as_ref()),
        });
    }
    Ok((Scale(0.5) * &f, sign.iterations))
}

/// [`lyapunov_unchecked`] after balancing A (exact, powers of 2); Q must be symmetric.
pub(crate) fn lyapunov_balanced(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<(Mat<f64>, usize), LinalgError> {
    let n = a.nrows();
    let bal = balance(a)?;
    let d = &bal.scale;
    let qs = Mat::from_fn(n, n, |i, j| d[i] * q[(i, j)] * d[j]);
    let (xs, iterations) = lyapunov_unchecked(bal.matrix.as_ref(), qs.as_ref())?;
    Ok((
        Mat::from_fn(n, n, |i, j| xs[(i, j)] / (d[i] * d[j])),
        iterations,
    ))
}

/// Solves Aᵀ X + X A + Q = 0 for Hurwitz-stable A and symmetric Q; X is symmetric.
///
/// Errors: shape mismatch, non-finite entries, Q not symmetric (relative asymmetry > 1e-10),
/// [`LinalgError::NotStable`] when A has eigenvalues in the closed right half-plane,
/// [`LinalgError::NoConvergence`] when the sign iteration does not converge.
pub fn solve_lyapunov(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>, LinalgError> {
    let n = check_square("A", a)?;
    check_shape("Q", q, (n, n))?;
    check_finite("A", a)?;
    check_finite("Q", q)?;
    check_symmetric("Q", q)?;
    Ok(lyapunov_balanced(a, q)?.0)
}

/// Solves A X + X Aᵀ + Q = 0 (the dual form, used for controllability Gramians).
pub fn solve_lyapunov_dual(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<Mat<f64>, LinalgError> {
    solve_lyapunov(a.transpose(), q)
}

/// Controllability Gramian W: A W + W Aᵀ + B Bᵀ = 0, A stable.
pub fn controllability_gramian(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
) -> Result<Mat<f64>, LinalgError> {
    let n = check_square("A", a)?;
    check_shape("B", b, (n, b.ncols()))?;
    check_finite("B", b)?;
    solve_lyapunov_dual(a, (b * b.transpose()).as_ref())
}

/// Observability Gramian W: Aᵀ W + W A + Cᵀ C = 0, A stable.
pub fn observability_gramian(
    a: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Result<Mat<f64>, LinalgError> {
    let n = check_square("A", a)?;
    check_shape("C", c, (c.nrows(), n))?;
    check_finite("C", c)?;
    solve_lyapunov(a, (c.transpose() * c).as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_closed_form() {
        // a x + x a + q = 0 → x = −q / (2a). Tolerance 4 ulp: the sign iteration on a scalar is
        // exact after one determinant-scaled step (c = |a|), up to rounding.
        let a = Mat::from_fn(1, 1, |_, _| -3.0);
        let q = Mat::from_fn(1, 1, |_, _| 2.0);
        let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
        assert!((x[(0, 0)] - 1.0 / 3.0).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn two_state_closed_form_and_dual() {
        // A = [[0, 1], [-2, -3]], Q = I: Aᵀ X + X A + I = 0 has X = [[5/4, 1/4], [1/4, 1/4]]
        // (solved by hand); the dual A X + X Aᵀ + I = 0 is checked through its residual.
        // Tolerance 1e-14: a well-conditioned 2×2, rounding is ~1e-16.
        let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-2.0, -3.0]][i][j]);
        let q = Mat::<f64>::identity(2, 2);
        let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
        let exact = Mat::from_fn(2, 2, |i, j| [[1.25, 0.25], [0.25, 0.25]][i][j]);
        assert!((&x - &exact).norm_max() < 1e-14, "{:?}", x);
        let y = solve_lyapunov_dual(a.as_ref(), q.as_ref()).unwrap();
        let res = &a * &y + &y * a.transpose() + &q;
        assert!(res.norm_l2() < 1e-14, "dual residual {:e}", res.norm_l2());
    }

    #[test]
    fn unstable_a_is_a_typed_error() {
        // One eigenvalue at +2: the sign iteration converges to diag(−1, 1, −1): unstable = 1.
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) => -1.0,
            (1, 1) => 2.0,
            (2, 2) => -5.0,
            (0, 1) => 3.0,
            _ => 0.0,
        });
        let q = Mat::<f64>::identity(3, 3);
        assert_eq!(
            solve_lyapunov(a.as_ref(), q.as_ref()).unwrap_err(),
            LinalgError::NotStable { unstable: Some(1) }
        );
        // An eigenvalue exactly at 0 makes an iterate singular.
        let z = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
        assert!(matches!(
            solve_lyapunov(z.as_ref(), q.submatrix(0, 0, 2, 2)),
            Err(LinalgError::NotStable { .. })
        ));
    }

    #[test]
    fn rejects_asymmetric_q_and_bad_shapes() {
        let a = Mat::from_fn(2, 2, |i, j| if i == j { -1.0 } else { 0.0 });
        let q = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
        assert!(matches!(
            solve_lyapunov(a.as_ref(), q.as_ref()),
            Err(LinalgError::NotSymmetric { what: "Q", .. })
        ));
        let b = Mat::<f64>::zeros(3, 1);
        assert!(matches!(
            controllability_gramian(a.as_ref(), b.as_ref()),
            Err(LinalgError::DimensionMismatch { what: "B", .. })
        ));
    }
}
