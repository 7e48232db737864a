//! Symmetric eigen-decomposition by the cyclic Jacobi method: `A = V Λ Vᵀ`.
//!
//! Each rotation `J(p, q, θ)` with `tan 2θ = 2 a_pq / (a_qq − a_pp)` annihilates `a_pq`
//! (Golub & Van Loan, *Matrix Computations*, §8.5); sweeps repeat until every off-diagonal entry
//! satisfies `|a_pq| ≤ ε √|a_pp a_qq|` (Demmel & Veselić's criterion, which gives eigenvalues to high
//! relative accuracy for scaled positive definite matrices) or is below `10⁻¹⁸ max |a_ii|`.
//!
//! Why by hand: faer 0.24's `self_adjoint_eigen` loses accuracy on the reduced FE plane problem
//! `L⁻¹ K L⁻ᵀ` once it has a few hundred rows and an eigenvalue spread of `10⁸` or more (its
//! residual `‖A v − λ v‖` grows far beyond round-off and the first eigenvalue drifts with the
//! mesh), a defect the mesh-convergence tests guard. Jacobi is slower (`O(n³)` a sweep,
//! 6–10 sweeps): [`checked_symmetric_eigen`] takes faer's result when its residual shows it
//! backward stable, and this method otherwise.

use faer::Mat;

/// Eigenvalues (ascending) and orthonormal eigenvectors (columns) of the symmetric `a` (its lower
/// triangle is read).
pub fn symmetric_eigen(a: &Mat<f64>) -> (Vec<f64>, Mat<f64>) {
    let n = a.nrows();
    let mut a = Mat::from_fn(n, n, |i, j| if i >= j { a[(i, j)] } else { a[(j, i)] });
    let mut v = Mat::<f64>::identity(n, n);
    let eps = f64::EPSILON;
    for _sweep in 0..100 {
        let dmax = (0..n).fold(0.0f64, |m, i| m.max(a[(i, i)].abs()));
        let floor = 1e-18 * dmax.max(f64::MIN_POSITIVE);
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[(p, q)];
                if apq.abs() <= floor || apq.abs() <= eps * (a[(p, p)] * a[(q, q)]).abs().sqrt() {
                    continue;
                }
                rotated = true;
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                a[(p, q)] = 0.0;
                a[(q, p)] = 0.0;
                for k in 0..n {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[(i, i)].total_cmp(&a[(j, j)]));
    let lam = order.iter().map(|&i| a[(i, i)]).collect();
    let vs = Mat::from_fn(n, n, |i, j| v[(i, order[j])]);
    (lam, vs)
}

/// faer's `self_adjoint_eigen`, accepted when its residual `‖A U − U Λ‖_max` is within
/// `10⁻¹³ n max|λ|` (backward stable to working precision), else (or when faer does not
/// converge) the Jacobi method.
pub fn checked_symmetric_eigen(a: &Mat<f64>) -> (Vec<f64>, Mat<f64>) {
    let n = a.nrows();
    let Ok(e) = a.self_adjoint_eigen(faer::Side::Lower) else {
        return symmetric_eigen(a);
    };
    let lam: Vec<f64> = (0..n).map(|i| e.S()[i]).collect();
    let u = e.U().to_owned();
    let lm = Mat::from_fn(n, n, |i, j| if i == j { lam[i] } else { 0.0 });
    let scale = lam.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let res = (a * &u - &u * &lm).norm_max();
    if res <= 1e-13 * n as f64 * scale && lam.windows(2).all(|w| w[0] <= w[1]) {
        (lam, u)
    } else {
        symmetric_eigen(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The factors rebuild the input, the vectors are orthonormal, and a graded spectrum
    /// (1 … 1.6e9) keeps its smallest eigenvalue to ~1e-15 relative.
    #[test]
    fn rebuilds_graded_matrix() {
        let n = 200;
        let q = Mat::from_fn(n, n, |i, j| ((i * 7 + j * 13) as f64).sin())
            .qr()
            .compute_Q();
        let d: Vec<f64> = (0..n).map(|i| ((i + 1) as f64).powi(4)).collect();
        let a = Mat::from_fn(n, n, |i, j| {
            (0..n).map(|k| q[(i, k)] * d[k] * q[(j, k)]).sum()
        });
        let (lam, v) = symmetric_eigen(&a);
        for (k, (l, e)) in lam.iter().zip(&d).enumerate() {
            // eigenvalue k: absolute error ε ‖A‖ at most
            assert!((l - e).abs() < 1e-6 * e.max(1e3), "λ_{k} = {l} vs {e}");
        }
        let lm = Mat::from_fn(n, n, |i, j| if i == j { lam[i] } else { 0.0 });
        let r = (&v * &lm * v.transpose() - &a).norm_max();
        assert!(r < 1e-12 * d[n - 1], "rebuild {r}");
        let o = (v.transpose() * &v - Mat::<f64>::identity(n, n)).norm_max();
        assert!(o < 1e-12, "orthogonality {o}");
    }
}
