//! Typed errors of the linear-algebra kernels, and the input checks that produce them.
//!
//! [`LinalgError`] is shared by balancing, Lyapunov and the lower layers of the Riccati solver;
//! [`CareError`] adds what only a Riccati equation can get wrong (stabilisability, detectability,
//! definiteness of the weights). No kernel panics on bad input: every check below returns one of
//! these instead.

use faer::{c64, MatRef};

/// Errors of the dense kernels in [`crate::linalg`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinalgError {
    /// A matrix argument has the wrong shape.
    #[error("{what}: expected a {expected:?} (rows, cols) matrix, got {got:?}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected (rows, cols).
        expected: (usize, usize),
        /// Actual (rows, cols).
        got: (usize, usize),
    },
    /// A matrix argument contains NaN or ±∞.
    #[error("{what} contains a NaN or infinite entry")]
    NonFinite {
        /// Which argument.
        what: &'static str,
    },
    /// A matrix that must be symmetric is not, beyond rounding.
    #[error("{what} is not symmetric: ‖M − Mᵀ‖_F/‖M‖_F = {asymmetry:e}")]
    NotSymmetric {
        /// Which argument.
        what: &'static str,
        /// Relative asymmetry found.
        asymmetry: f64,
    },
    /// faer's eigenvalue iteration failed.
    #[error("the eigenvalue iteration did not converge")]
    EigenNoConvergence,
    /// A Lyapunov coefficient matrix is not (Hurwitz) stable.
    #[error("A is not stable: {} eigenvalue(s) in the closed right half-plane", match unstable { Some(k) => k.to_string(), None => "some".to_string() })]
    NotStable {
        /// How many eigenvalues have a non-negative real part, when the sign function could tell
        /// (`None` when an iterate became singular, i.e. an eigenvalue is on the imaginary axis).
        unstable: Option<usize>,
    },
    /// An iteration did not reach its tolerance.
    #[error("{method} did not converge in {iterations} iterations (last relative change {last_change:e})")]
    NoConvergence {
        /// Which iteration.
        method: &'static str,
        /// Iterations done.
        iterations: usize,
        /// Last relative change between iterates.
        last_change: f64,
    },
}

/// Errors of the continuous algebraic Riccati solver [`crate::linalg::care::Care::solve`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CareError {
    /// Shape, finiteness or a lower-level failure.
    #[error(transparent)]
    Linalg(#[from] LinalgError),
    /// Q is not symmetric positive semi-definite.
    #[error("Q is not symmetric positive semi-definite (smallest eigenvalue {min_eigenvalue:e} relative to the largest)")]
    QNotPsd {
        /// Smallest eigenvalue of the (scaled) Q divided by its largest magnitude.
        min_eigenvalue: f64,
    },
    /// R is not symmetric positive definite (its Cholesky factorisation failed).
    #[error("R is not symmetric positive definite")]
    RNotPositiveDefinite,
    /// (A, B) is not stabilisable: an eigenvalue of A in the closed right half-plane is
    /// uncontrollable (PBH test: rank [A − λI, B] < n).
    #[error("(A, B) is not stabilisable: the mode λ = {re:e}{im:+e}i is uncontrollable", re = .eigenvalue.re, im = .eigenvalue.im)]
    Unstabilisable {
        /// The uncontrollable eigenvalue of A.
        eigenvalue: c64,
    },
    /// (Q, A) has an unobservable mode on the imaginary axis (PBH test: rank [A − λI; Q] < n), so
    /// the Hamiltonian has eigenvalues on the imaginary axis and no stabilising solution exists.
    #[error("(Q, A) is not detectable: the mode λ = {re:e}{im:+e}i on the imaginary axis is unobservable", re = .eigenvalue.re, im = .eigenvalue.im)]
    Undetectable {
        /// The unobservable eigenvalue of A.
        eigenvalue: c64,
    },
    /// The Hamiltonian has eigenvalues on or too near the imaginary axis and neither PBH test
    /// identified a mode (e.g. nearly uncontrollable and nearly unobservable at once).
    #[error("the Hamiltonian has eigenvalues on or near the imaginary axis ({} of {n} eigenvalues found stable)", match stable { Some(k) => k.to_string(), None => "not all".to_string() })]
    ImaginaryAxisEigenvalues {
        /// Stable eigenvalues counted by the sign function (n when all is well; `None` when an
        /// iterate became singular).
        stable: Option<usize>,
        /// State dimension.
        n: usize,
    },
    /// The computed X does not stabilise A − B K and no cause was identified.
    #[error("the computed solution does not stabilise A − B K")]
    NotStabilising,
    /// The computed X is not symmetric positive semi-definite.
    #[error("the computed X is not symmetric positive semi-definite (smallest eigenvalue {min_eigenvalue:e} relative to the largest)")]
    NotSymmetricPsd {
        /// Smallest eigenvalue of the (scaled) X divided by its largest magnitude.
        min_eigenvalue: f64,
    },
}

/// Checks that `m` has shape `expected`.
pub(crate) fn check_shape(
    what: &'static str,
    m: MatRef<'_, f64>,
    expected: (usize, usize),
) -> Result<(), LinalgError> {
    let got = (m.nrows(), m.ncols());
    if got == expected {
        Ok(())
    } else {
        Err(LinalgError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

/// Checks that `m` is square; returns its order.
pub(crate) fn check_square(what: &'static str, m: MatRef<'_, f64>) -> Result<usize, LinalgError> {
    check_shape(what, m, (m.nrows(), m.nrows()))?;
    Ok(m.nrows())
}

/// Checks that every entry of `m` is finite.
pub(crate) fn check_finite(what: &'static str, m: MatRef<'_, f64>) -> Result<(), LinalgError> {
    let finite = (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()));
    if finite {
        Ok(())
    } else {
        Err(LinalgError::NonFinite { what })
    }
}

/// Relative asymmetry ‖M − Mᵀ‖_F / ‖M‖_F (0 for the zero matrix).
pub(crate) fn asymmetry(m: MatRef<'_, f64>) -> f64 {
    let norm = m.norm_l2();
    if norm == 0.0 {
        return 0.0;
    }
    let n = m.nrows();
    let mut s = 0.0;
    for j in 0..n {
        for i in 0..n {
            let d = m[(i, j)] - m[(j, i)];
            s += d * d;
        }
    }
    s.sqrt() / norm
}

/// Largest relative asymmetry accepted for a matrix that should be symmetric: generous enough
/// for `Cᵀ C` formed in floating point or read from a text file with 12 digits.
pub(crate) const SYMMETRY_TOL: f64 = 1e-10;

/// Checks that the square `m` is symmetric to [`SYMMETRY_TOL`].
pub(crate) fn check_symmetric(what: &'static str, m: MatRef<'_, f64>) -> Result<(), LinalgError> {
    let asymmetry = asymmetry(m);
    if asymmetry <= SYMMETRY_TOL {
        Ok(())
    } else {
        Err(LinalgError::NotSymmetric { what, asymmetry })
    }
}
