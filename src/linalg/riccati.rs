//! The algebraic Riccati equations of optimal control and estimation, continuous (CARE,
//! [`super::care`]) and discrete (DARE, [`super::dare`]): one solution type [`Riccati`] and one
//! entry [`Riccati::solve`], over the kind of equation. The kind is the marker `S` of
//! `Riccati<S>`, which also records how the stability of the closed loop `A − B K` was
//! established: [`Hurwitz`] (CARE, `Re λ < 0`), [`super::dare::Schur`] (DARE, `|λ| < 1`).
//!
//! ```text
//! CARE:  Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0,                     K = R⁻¹ Bᵀ X
//! DARE:  X = Aᵀ X A − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q,          K = (R + Bᵀ X B)⁻¹ Bᵀ X A
//! ```
//!
//! for the stabilising `X = Xᵀ ⪰ 0`, given `Q = Qᵀ ⪰ 0` and `R = Rᵀ ≻ 0`; `u = −K x`. The
//! CARE's gain is the linear-quadratic regulator (LQR) of `ẋ = A x + B u` for
//! `∫ xᵀ Q x + uᵀ R u dt`, the DARE's that of `x[k+1] = A x + B u` for `Σ xᵀ Q x + uᵀ R u`;
//! the dual problems `(Aᵀ, Cᵀ, W, V)` give the Kalman filters.

use faer::{Mat, MatRef};

use super::error::{check_finite, check_shape, check_square, check_symmetric, LinalgError};

/// The stabilising solution of an algebraic Riccati equation, continuous ([`super::care::Care`])
/// or discrete ([`super::dare::Dare`]), with its state-feedback gain and how it was found; `S`
/// tells how the stability of the closed loop `A − B K` was established.
#[derive(Debug, Clone)]
pub struct Riccati<S> {
    /// X = Xᵀ ⪰ 0.
    pub x: Mat<f64>,
    /// The gain of u = −K x.
    pub k: Mat<f64>,
    /// The relative residual of the equation at X, in the original coordinates.
    pub residual: f64,
    /// Iterations of the method: the Hamiltonian sign function (CARE), doubling steps (DARE).
    pub iterations: usize,
    /// Newton corrections accepted after it: Newton–Kleinman (CARE), Hewer's (DARE).
    pub newton_steps: usize,
    /// The stability of `A − B K`.
    pub closed_loop: S,
}

/// `A − B K` is Hurwitz: verified by the Lyapunov solve of the last Newton–Kleinman step (which
/// fails on a closed loop that is not stable). The marker of the CARE.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hurwitz;

/// The inputs of a Riccati equation, checked: shapes (A n×n, B n×m, Q n×n, R m×m), finite, `Q`
/// and `R` symmetric to rounding, and `Q` symmetrised.
pub struct Problem<'a> {
    pub a: MatRef<'a, f64>,
    pub b: MatRef<'a, f64>,
    /// (Q + Qᵀ)/2.
    pub q: Mat<f64>,
    pub r: MatRef<'a, f64>,
    pub n: usize,
    pub m: usize,
}

/// A kind of algebraic Riccati equation: the solver of its checked [`Problem`].
pub trait Equation: Sized {
    /// Why the equation could not be solved.
    type Error: From<LinalgError>;
    /// The stabilising solution of `problem`.
    fn solve_checked(problem: Problem<'_>) -> Result<Riccati<Self>, Self::Error>;
}

impl<S: Equation> Riccati<S> {
    /// Solves the Riccati equation of kind `S` (module doc) for its stabilising solution.
    /// Shapes: A n×n, B n×m, Q n×n, R m×m. Never panics on bad input: a typed error instead.
    pub fn solve(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
    ) -> Result<Self, S::Error> {
        let (n, m) = check_riccati_inputs(a, b, q, r)?;
        let q = symmetrised(q);
        S::solve_checked(Problem { a, b, q, r, n, m })
    }
}

/// The shapes (A n×n, B n×m, Q n×n, R m×m), finiteness and symmetry of Q and R that a Riccati
/// equation needs; returns (n, m).
fn check_riccati_inputs(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<(usize, usize), LinalgError> {
    let n = check_square("A", a)?;
    let m = b.ncols();
    check_shape("B", b, (n, m))?;
    check_shape("Q", q, (n, n))?;
    check_shape("R", r, (m, m))?;
    for (what, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(what, mat)?;
    }
    check_symmetric("Q", q)?;
    check_symmetric("R", r)?;
    Ok((n, m))
}

/// (M + Mᵀ)/2.
pub(crate) fn symmetrised(m: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}
