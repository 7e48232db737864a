//! Small dense kernels shared by the modules: the one place for a checked linear solve.
//!
//! [`solve_nonsingular`]: LU with partial pivoting (faer), refusing a numerically singular
//! matrix instead of returning infinities.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

/// Solves `M X = R` by LU with partial pivoting; `None` if `M` is numerically singular (a pivot
/// at most `n·ε·max|M|`) or the solution is not finite.
pub fn solve_nonsingular(m: MatRef<'_, f64>, rhs: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let n = m.nrows();
    if n == 0 {
        return Some(Mat::zeros(0, rhs.ncols()));
    }
    let lu = m.partial_piv_lu();
    let tol = n as f64 * f64::EPSILON * m.norm_max();
    let u = lu.U();
    if (0..n).any(|i| u[(i, i)].abs() <= tol) {
        return None;
    }
    let x = lu.solve(rhs);
    let finite = (0..x.nrows()).all(|i| (0..x.ncols()).all(|j| x[(i, j)].is_finite()));
    finite.then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;

    /// The faer way: the factors rebuild the input (`P⁻¹ L U = M` to 1e-14 of |M|), and the
    /// solution satisfies `M X = R` to round-off; a singular matrix is `None`, not infinities.
    #[test]
    fn lu_factors_rebuild_the_input_and_singular_is_refused() {
        let m = Mat::from_fn(4, 4, |i, j| {
            1.0 / (1.0 + i as f64 + 2.0 * j as f64) + f64::from(u8::from(i == j))
        });
        let lu = m.partial_piv_lu();
        let rebuilt = lu.reconstruct();
        let scale = m.norm_max();
        assert!((&rebuilt - &m).norm_max() <= 1e-14 * scale);
        let r = Mat::from_fn(4, 2, |i, j| (i + 3 * j) as f64 - 2.0);
        let x = solve_nonsingular(m.as_ref(), r.as_ref()).unwrap();
        assert!((&m * &x - &r).norm_max() <= 1e-13 * r.norm_max());
        let singular = Mat::from_fn(3, 3, |i, j| (i * 3 + j) as f64);
        assert!(solve_nonsingular(singular.as_ref(), r.subrows(0, 3)).is_none());
    }
}
