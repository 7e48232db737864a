//! Rank-checked minimum-norm least squares and the Moore–Penrose pseudo-inverse, by SVD.
//!
//! For `A = U Σ Vᵀ` (thin SVD, faer) and the singular values above `tol · σ_max`:
//!
//! ```text
//! A⁺ = V Σ⁺ Uᵀ                 (pseudo-inverse)
//! x  = A⁺ b                    (the exact solution of least norm when A has full row rank,
//!                               the least-squares solution when A has full column rank)
//! ```
//!
//! faer gives the SVD; what it does not give is the rank decision (a singular value at most
//! `tol · σ_max` counts as zero) reported as an error with the rank and `σ_min/σ_max`, which the
//! EROM identification (eq. 1-4) needs to tell the user that the stations cannot represent a mode.

use faer::{Mat, MatRef};

/// The thin SVD of `A` did not exist (non-finite entries, no convergence) or `A` is rank
/// deficient.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RankError {
    #[error("the SVD did not converge (or the matrix is not finite)")]
    NoSvd,
    #[error("rank {rank} of {needed} (σ_min/σ_max = {ratio:.1e})")]
    Deficient {
        rank: usize,
        needed: usize,
        ratio: f64,
    },
}

/// A thin SVD with the rank decided at `tol · σ_max`.
struct RankedSvd {
    u: Mat<f64>,
    s: Vec<f64>,
    v: Mat<f64>,
    rank: usize,
}

fn ranked_svd(a: MatRef<'_, f64>, tol: f64) -> Result<RankedSvd, RankError> {
    let finite = (0..a.nrows()).all(|i| (0..a.ncols()).all(|j| a[(i, j)].is_finite()));
    if !finite {
        return Err(RankError::NoSvd);
    }
    let svd = a.thin_svd().map_err(|_| RankError::NoSvd)?;
    let k = a.nrows().min(a.ncols());
    let s: Vec<f64> = (0..k).map(|i| svd.S()[i]).collect();
    let smax = s.iter().copied().fold(0.0, f64::max);
    let rank = s.iter().filter(|&&v| v > tol * smax).count();
    Ok(RankedSvd {
        u: svd.U().to_owned(),
        s,
        v: svd.V().to_owned(),
        rank,
    })
}

/// `x = A⁺ b` for a matrix of full rank (`min(rows, cols)`): the exact minimum-norm solution of
/// an underdetermined system, the least-squares one of an overdetermined system. A rank below
/// full (a singular value at most `tol · σ_max`) is an error, never a silently truncated answer.
pub fn min_norm_solve(a: MatRef<'_, f64>, b: &[f64], tol: f64) -> Result<Vec<f64>, RankError> {
    let svd = ranked_svd(a, tol)?;
    let k = svd.s.len();
    if svd.rank < k {
        let smax = svd.s.iter().copied().fold(0.0, f64::max);
        let smin = svd.s.iter().copied().fold(f64::INFINITY, f64::min);
        return Err(RankError::Deficient {
            rank: svd.rank,
            needed: k,
            ratio: if smax > 0.0 { smin / smax } else { 0.0 },
        });
    }
    let mut x = vec![0.0; a.ncols()];
    for i in 0..k {
        let coef = (0..a.nrows()).map(|r| svd.u[(r, i)] * b[r]).sum::<f64>() / svd.s[i];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += coef * svd.v[(j, i)];
        }
    }
    Ok(x)
}

/// The Moore–Penrose pseudo-inverse `A⁺ = V Σ⁺ Uᵀ`, singular values at most `tol · σ_max`
/// treated as zero (a rank-deficient `A` has a pseudo-inverse too).
pub fn pseudo_inverse(a: MatRef<'_, f64>, tol: f64) -> Result<Mat<f64>, RankError> {
    let svd = ranked_svd(a, tol)?;
    let k = svd.s.len();
    let smax = svd.s.iter().copied().fold(0.0, f64::max);
    Ok(Mat::from_fn(a.ncols(), a.nrows(), |r, j| {
        (0..k)
            .filter(|&i| svd.s[i] > tol * smax)
            .map(|i| svd.v[(r, i)] * svd.u[(j, i)] / svd.s[i])
            .sum::<f64>()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(rows: usize, cols: usize) -> Mat<f64> {
        Mat::from_fn(rows, cols, |i, j| {
            ((1 + i * cols + j) as f64 * 0.7).sin() + if i == j { 2.0 } else { 0.0 }
        })
    }

    /// The faer way: the factors rebuild the input (`U Σ Vᵀ = A` to 1e-14 |A|), and the
    /// pseudo-inverse satisfies the four Moore–Penrose conditions to 1e-13 (round-off of
    /// products of O(1) matrices of this size).
    #[test]
    fn svd_rebuilds_the_input_and_pseudo_inverse_is_moore_penrose() {
        for (r, c) in [(3, 5), (5, 3), (4, 4)] {
            let a = sample(r, c);
            let svd = ranked_svd(a.as_ref(), 1e-12).unwrap();
            let k = svd.s.len();
            let rebuilt = Mat::from_fn(r, c, |i, j| {
                (0..k)
                    .map(|p| svd.u[(i, p)] * svd.s[p] * svd.v[(j, p)])
                    .sum::<f64>()
            });
            assert!((&rebuilt - &a).norm_max() <= 1e-14 * a.norm_max() * 10.0);
            let p = pseudo_inverse(a.as_ref(), 1e-12).unwrap();
            let tol = 1e-13;
            assert!((&a * &p * &a - &a).norm_max() <= tol);
            assert!((&p * &a * &p - &p).norm_max() <= tol);
            let ap = &a * &p;
            let pa = &p * &a;
            assert!((&ap - ap.transpose()).norm_max() <= tol);
            assert!((&pa - pa.transpose()).norm_max() <= tol);
        }
    }

    /// Underdetermined: the solution is exact and of least norm (orthogonal to the null space,
    /// i.e. in the row space: `x = Aᵀ (A Aᵀ)⁻¹ b`); overdetermined: the residual is orthogonal to
    /// the columns (normal equations `Aᵀ(Ax − b) = 0`).
    #[test]
    fn min_norm_and_least_squares() {
        let a = sample(2, 4);
        let b = [1.0, -2.0];
        let x = min_norm_solve(a.as_ref(), &b, 1e-12).unwrap();
        let xm = Mat::from_fn(4, 1, |i, _| x[i]);
        let ax = &a * &xm;
        assert!((ax[(0, 0)] - 1.0).abs() < 1e-13 && (ax[(1, 0)] + 2.0).abs() < 1e-13);
        let aat = &a * a.transpose();
        let bm = Mat::from_fn(2, 1, |i, _| b[i]);
        let y = crate::linalg::dense::solve_nonsingular(aat.as_ref(), bm.as_ref()).unwrap();
        let expect = a.transpose() * &y;
        assert!((&expect - &xm).norm_max() < 1e-13);

        let a = sample(5, 2);
        let b = [1.0, 0.5, -1.0, 2.0, 0.0];
        let x = min_norm_solve(a.as_ref(), &b, 1e-12).unwrap();
        let xm = Mat::from_fn(2, 1, |i, _| x[i]);
        let r = &a * &xm - Mat::from_fn(5, 1, |i, _| b[i]);
        assert!((a.transpose() * &r).norm_max() < 1e-13);
    }

    /// A rank-deficient matrix is refused with its rank, a non-finite one as no SVD.
    #[test]
    fn rank_deficiency_and_non_finite_are_errors() {
        let a = Mat::from_fn(2, 3, |i, j| (1 + j) as f64 * (1 + i) as f64);
        match min_norm_solve(a.as_ref(), &[1.0, 2.0], 1e-10) {
            Err(RankError::Deficient { rank, needed, .. }) => assert_eq!((rank, needed), (1, 2)),
            other => panic!("{other:?}"),
        }
        let p = pseudo_inverse(a.as_ref(), 1e-10).unwrap();
        assert!((&a * &p * &a - &a).norm_max() < 1e-12);
        let mut bad = sample(2, 2);
        bad[(0, 1)] = f64::NAN;
        assert_eq!(
            pseudo_inverse(bad.as_ref(), 1e-12).unwrap_err(),
            RankError::NoSvd
        );
    }
}
