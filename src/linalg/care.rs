//! Continuous algebraic Riccati equation (CARE) and LQR gains.
//!
//! Solves Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0 for the stabilising solution X = Xᵀ ⪰ 0
//! (A − B K Hurwitz, K = R⁻¹ Bᵀ X), given Q = Qᵀ ⪰ 0 and R = Rᵀ ≻ 0. Write G = B R⁻¹ Bᵀ.
//!
//! Why hand-written: faer has no real Schur form, so the Laub/Arnold–Laub Schur method that
//! LAPACK-based tools use is unavailable, and the Riccati crates on crates.io were measured
//! unusable (random seeds, panics, ODE integration; `docs/dependencies.md`). The method
//! below needs only LU, QR and Cholesky, all of which faer has.
//!
//! Steps (1–3 are exact: every scale factor is a power of 2):
//! 1. **Input scaling** u = S ũ, S = diag(2^round(−log₂ √rᵢᵢ)): R̃ = S R S has a unit-order
//!    diagonal before its Cholesky factorisation; G = B̃ R̃⁻¹ B̃ᵀ is unchanged.
//! 2. **State scaling** by symplectic balancing ([`balance_hamiltonian`]): x = D x̃ with D a power-2
//!    diagonal, (A, G, Q) ↦ (D⁻¹ A D, D⁻¹ G D⁻¹, D Q D), X = D⁻¹ X̃ D⁻¹. AMB plants mix 1e5 N/m,
//!    1e-6 m and ampere-level currents; without this step every method failed on them.
//! 3. **Solution scaling** X̃ = β Y with β = 2^round(log₂ √(‖Q̃‖/‖G̃‖)), which equalises the
//!    off-diagonal blocks of the Hamiltonian: (G̃, Q̃) ↦ (β G̃, Q̃/β).
//! 4. **Matrix sign function** of H = [[Ã, −G̃], [−Q̃, −Ãᵀ]] by the determinant-scaled Newton
//!    iteration (LU only), with the Hamiltonian structure (J Z symmetric) re-imposed every step.
//!    The stable invariant subspace is the null space of S + I, spanned by [I; Y]: Y is the least-
//!    squares solution (column-pivoted QR) of [S₁₂; S₂₂ + I] Y = −[S₁₁ + I; S₂₁]. tr S ≠ 0 means
//!    eigenvalues on or near the imaginary axis.
//! 5. **Newton–Kleinman refinement** in correction form: with A_c = Ã − G̃ Y and the residual
//!    ℛ(Y) = Ãᵀ Y + Y Ã − Y G̃ Y + Q̃, solve A_cᵀ Δ + Δ A_c + ℛ(Y) = 0 ([`super::lyapunov`]) and set
//!    Y ← Y + Δ while that at least halves ‖ℛ‖. Each Lyapunov solve also verifies that A_c is
//!    stable, so the returned X is checked to be stabilising.
//! 6. On failure, PBH tests on the eigenvalues of A with Re λ ≥ −1e-8‖A‖ tell an uncontrollable
//!    (unstabilisable) mode or an unobservable mode on the imaginary axis (undetectable).
//!
//! The reported residual ([`Care`]) is ‖Aᵀ X + X A − X G X + Q‖_F / ‖Q‖_F in the original
//! coordinates, or the same divided by ‖Aᵀ X + X A‖_F when Q = 0.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat, MatRef, Scale, Side};

use super::balance::{balance_hamiltonian, balanced_eigenvalues};
use super::error::{check_finite, CareError, LinalgError};
use super::lyapunov::{lyapunov_balanced, sign_iteration, unstable_count};
use super::riccati::{symmetrised, Problem};
pub use super::riccati::{Equation, Hurwitz, Riccati};

/// Stabilising solution of the CARE: K = R⁻¹ Bᵀ X; the residual is
/// ‖Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q‖_F / ‖Q‖_F (divided by ‖Aᵀ X + X A‖_F instead when Q = 0).
pub type Care = Riccati<Hurwitz>;

/// At most this many Newton–Kleinman corrections (each should square the error; 1–2 are usual).
const MAX_NEWTON_STEPS: usize = 8;
/// A correction is kept only if it at least halves ‖ℛ‖_F; smaller gains are rounding noise at the
/// attainable floor, and each costs a Lyapunov solve.
const NEWTON_MIN_DECREASE: f64 = 0.5;
/// Q may have eigenvalues down to −PSD_TOL_Q·‖Q‖ (rounding in forming Cᵀ C).
const PSD_TOL_Q: f64 = 1e-10;
/// X may have eigenvalues down to −PSD_TOL_X·‖X‖ (its tiny eigenvalues carry ε·κ errors).
const PSD_TOL_X: f64 = 1e-8;
/// Re λ ≥ −AXIS_TOL·‖A‖ counts as "on the imaginary axis" in the diagnosis.
const AXIS_TOL: f64 = 1e-8;
/// σ_min/σ_max of a PBH matrix below this counts as rank deficient.
const RANK_TOL: f64 = 1e-8;

impl Equation for Hurwitz {
    type Error = CareError;

    /// Solves the CARE Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0 for its stabilising solution (module
    /// doc; [`Care::solve`]).
    fn solve_checked(p: Problem<'_>) -> Result<Care, CareError> {
        solve_care(p)
    }
}

/// The CARE of the checked `p` (module doc, steps 1–6).
fn solve_care(p: Problem<'_>) -> Result<Care, CareError> {
    let Problem { a, b, q, r, n, m } = p;

    // 1. Input scaling and G = B R⁻¹ Bᵀ.
    if (0..m).any(|i| r[(i, i)] <= 0.0) {
        return Err(CareError::RNotPositiveDefinite);
    }
    let s: Vec<f64> = (0..m).map(|i| pow2(1.0 / r[(i, i)].sqrt())).collect();
    let rs = Mat::from_fn(m, m, |i, j| s[i] * 0.5 * (r[(i, j)] + r[(j, i)]) * s[j]);
    let bs = Mat::from_fn(n, m, |i, j| b[(i, j)] * s[j]);
    let llt = rs
        .llt(Side::Lower)
        .map_err(|_| CareError::RNotPositiveDefinite)?;
    let g = symmetrised((&bs * llt.solve(bs.transpose())).as_ref());

    // 2.–3. State and solution scaling.
    let bal = balance_hamiltonian(a, g.as_ref(), q.as_ref())?;
    let d = &bal.scale;
    let (gn, qn) = (bal.g.norm_l2(), bal.q.norm_l2());
    let beta = if gn > 0.0 && qn > 0.0 {
        pow2((qn / gn).sqrt())
    } else {
        1.0
    };
    let (at, gt, qt) = (bal.a, Scale(beta) * &bal.g, Scale(1.0 / beta) * &bal.q);
    let q_min = min_relative_eigenvalue(qt.as_ref())?;
    if q_min < -PSD_TOL_Q {
        return Err(CareError::QNotPsd {
            min_eigenvalue: q_min,
        });
    }

    // 4.–5. Sign function, then Newton–Kleinman; diagnose any failure.
    let solved = stable_subspace(&at, &gt, &qt)
        .and_then(|(y0, iterations)| {
            newton_kleinman(&at, &gt, &qt, y0).map(|(y, steps)| (y, iterations, steps))
        })
        .map_err(|e| diagnose(&at, &gt, &qt).unwrap_or(e));
    let (y, iterations, newton_steps) = solved?;
    let x_min = min_relative_eigenvalue(y.as_ref())?;
    if x_min < -PSD_TOL_X {
        return Err(CareError::NotSymmetricPsd {
            min_eigenvalue: x_min,
        });
    }

    // Back to the original coordinates: X = β D⁻¹ Y D⁻¹, K = S R̃⁻¹ B̃ᵀ X.
    let x = Mat::from_fn(n, n, |i, j| beta * y[(i, j)] / (d[i] * d[j]));
    let ks = llt.solve(bs.transpose() * &x);
    let k = Mat::from_fn(m, n, |i, j| s[i] * ks[(i, j)]);
    let residual = relative_residual(a, g.as_ref(), q.as_ref(), x.as_ref());
    Ok(Care {
        x,
        k,
        residual,
        iterations,
        newton_steps,
        closed_loop: Hurwitz,
    })
}

/// Nearest power of 2 to the positive `x` (in the log sense).
fn pow2(x: f64) -> f64 {
    2f64.powi(x.log2().round() as i32)
}

/// Smallest eigenvalue of the symmetric `m` divided by its largest |eigenvalue| (0 for m = 0).
fn min_relative_eigenvalue(m: MatRef<'_, f64>) -> Result<f64, LinalgError> {
    let ev = m
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| LinalgError::EigenNoConvergence)?;
    let max = ev.iter().fold(0.0f64, |acc, e| acc.max(e.abs()));
    let min = ev.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(if max > 0.0 { min / max } else { 0.0 })
}

/// Aᵀ X + X A − X G X + Q for symmetric X, symmetrised, and Aᵀ X + X A.
fn riccati_residual(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
) -> (Mat<f64>, Mat<f64>) {
    let atx = a.transpose() * x;
    let xgx = x * g * x;
    let n = a.nrows();
    let lin = Mat::from_fn(n, n, |i, j| atx[(i, j)] + atx[(j, i)]);
    let res = Mat::from_fn(n, n, |i, j| {
        lin[(i, j)] - 0.5 * (xgx[(i, j)] + xgx[(j, i)]) + 0.5 * (q[(i, j)] + q[(j, i)])
    });
    (res, lin)
}

/// The relative residual reported in a [`Care`].
fn relative_residual(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
) -> f64 {
    let (res, lin) = riccati_residual(a, g, q, x);
    let num = res.norm_l2();
    let den = match q.norm_l2() {
        0.0 => lin.norm_l2(),
        qn => qn,
    };
    if num == 0.0 {
        0.0
    } else {
        num / den
    }
}

/// Steps 4 of the module doc: Y from the sign function of the scaled Hamiltonian.
fn stable_subspace(
    a: &Mat<f64>,
    g: &Mat<f64>,
    q: &Mat<f64>,
) -> Result<(Mat<f64>, usize), CareError> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Mat::zeros(0, 0), 0));
    }
    let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    });
    let sign = sign_iteration(h, "Hamiltonian sign iteration", |z, _, _| {
        make_hamiltonian(z, n)
    })
    .map_err(|e| match e {
        LinalgError::NotStable { .. } => CareError::ImaginaryAxisEigenvalues { stable: None, n },
        other => other.into(),
    })?;
    let s = sign.z;
    match unstable_count(s.as_ref()) {
        Some(k) if k == n => {}
        counted => {
            return Err(CareError::ImaginaryAxisEigenvalues {
                stable: counted.map(|k| 2 * n - k),
                n,
            })
        }
    }
    let delta = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let lhs = Mat::from_fn(2 * n, n, |i, j| {
        s[(i, j + n)] + if i >= n { delta(i - n, j) } else { 0.0 }
    });
    let rhs = Mat::from_fn(2 * n, n, |i, j| -(s[(i, j)] + delta(i, j)));
    let y = faer::linalg::solvers::SolveLstsq::solve_lstsq(&lhs.col_piv_qr(), &rhs);
    check_finite("the sign-function solution", y.as_ref())?;
    Ok((symmetrised(y.as_ref()), sign.iterations))
}

/// Re-imposes the Hamiltonian structure of `z` (J z symmetric): z₁₂, z₂₁ symmetric and
/// z₂₂ = −z₁₁ᵀ, by orthogonal projection.
fn make_hamiltonian(z: &mut Mat<f64>, n: usize) {
    for j in 0..n {
        for i in 0..n {
            let e = 0.5 * (z[(i, j)] - z[(j + n, i + n)]);
            z[(i, j)] = e;
            z[(j + n, i + n)] = -e;
        }
        for i in 0..j {
            let u = 0.5 * (z[(i, j + n)] + z[(j, i + n)]);
            z[(i, j + n)] = u;
            z[(j, i + n)] = u;
            let l = 0.5 * (z[(i + n, j)] + z[(j + n, i)]);
            z[(i + n, j)] = l;
            z[(j + n, i)] = l;
        }
    }
}

/// Step 5: Newton–Kleinman corrections while they halve the residual. Every returned Y has had
/// its closed loop A − G Y verified stable by a Lyapunov solve.
fn newton_kleinman(
    a: &Mat<f64>,
    g: &Mat<f64>,
    q: &Mat<f64>,
    mut y: Mat<f64>,
) -> Result<(Mat<f64>, usize), CareError> {
    let (mut res, _) = riccati_residual(a.as_ref(), g.as_ref(), q.as_ref(), y.as_ref());
    let mut norm = res.norm_l2();
    let mut previous: Option<Mat<f64>> = None;
    let mut steps = 0;
    loop {
        let closed = a - g * &y;
        let delta = match lyapunov_balanced(closed.as_ref(), res.as_ref()) {
            Ok((delta, _)) => delta,
            Err(e) => {
                return match previous {
                    // Kleinman's theorem says this cannot happen in exact arithmetic; keep the
                    // last verified iterate.
                    Some(p) => Ok((p, steps - 1)),
                    None => Err(match e {
                        LinalgError::NotStable { .. } => CareError::NotStabilising,
                        other => other.into(),
                    }),
                };
            }
        };
        if steps == MAX_NEWTON_STEPS {
            return Ok((y, steps));
        }
        let next = Mat::from_fn(y.nrows(), y.ncols(), |i, j| {
            y[(i, j)] + 0.5 * (delta[(i, j)] + delta[(j, i)])
        });
        let (next_res, _) = riccati_residual(a.as_ref(), g.as_ref(), q.as_ref(), next.as_ref());
        let next_norm = next_res.norm_l2();
        let halved = next_norm < NEWTON_MIN_DECREASE * norm; // false on NaN too
        if !halved {
            return Ok((y, steps));
        }
        previous = Some(std::mem::replace(&mut y, next));
        res = next_res;
        norm = next_norm;
        steps += 1;
    }
}

/// Step 6: PBH tests on the eigenvalues of (scaled) A that are not clearly stable. Returns the
/// identified cause, or `None` to keep the original error.
fn diagnose(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> Option<CareError> {
    let n = a.nrows();
    let a_norm = a.norm_l2();
    let axis = AXIS_TOL * a_norm.max(f64::MIN_POSITIVE);
    let mut candidates: Vec<c64> = balanced_eigenvalues(a.as_ref())
        .ok()?
        .into_iter()
        .filter(|l| l.re >= -axis && l.im >= 0.0)
        .collect();
    candidates.sort_by(|x, y| y.re.total_cmp(&x.re));
    // rank [A − λI, M]: the columns of M are rescaled to ‖A‖ (rank is unchanged) so that a small
    // G or Q does not look rank deficient.
    let deficient = |at: bool, m: &Mat<f64>, l: c64| {
        let mn = m.norm_l2();
        if mn == 0.0 {
            return true;
        }
        let w = a_norm.max(1.0) / mn;
        let pbh = Mat::from_fn(n, 2 * n, |i, j| {
            if j < n {
                let aij = if at { a[(j, i)] } else { a[(i, j)] };
                c64::new(aij, 0.0) - if i == j { l } else { c64::new(0.0, 0.0) }
            } else {
                c64::new(w * m[(i, j - n)], 0.0)
            }
        });
        match pbh.singular_values() {
            Ok(sv) => {
                let max = sv.iter().copied().fold(0.0, f64::max);
                let min = sv.iter().copied().fold(f64::INFINITY, f64::min);
                min <= RANK_TOL * max
            }
            Err(_) => false,
        }
    };
    for l in candidates {
        if deficient(false, g, l) {
            return Some(CareError::Unstabilisable { eigenvalue: l });
        }
        // rank [A − λI; Q] = rank [Aᵀ − λI, Q] (Q symmetric).
        if l.re.abs() <= axis && deficient(true, q, l) {
            return Some(CareError::Undetectable { eigenvalue: l });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat<const R: usize, const C: usize>(rows: [[f64; C]; R]) -> Mat<f64> {
        Mat::from_fn(R, C, |i, j| rows[i][j])
    }

    #[test]
    fn scalar_closed_form() {
        // 2 a x − x² b²/r + q = 0 → x = r (a + √(a² + b² q / r)) / b².
        // a = 1 (unstable), b = 2, q = 3, r = 0.5: x = (1 + √25)/8 = 0.75. Tolerance 1e-15
        // relative: a 1×1 problem, rounding only.
        let care = Care::solve(
            mat([[1.0]]).as_ref(),
            mat([[2.0]]).as_ref(),
            mat([[3.0]]).as_ref(),
            mat([[0.5]]).as_ref(),
        )
        .unwrap();
        assert!((care.x[(0, 0)] - 0.75).abs() < 1e-15, "{:?}", care.x);
        assert!((care.k[(0, 0)] - 3.0).abs() < 1e-14, "{:?}", care.k);
    }

    #[test]
    fn double_integrator_closed_form() {
        // A = [[0,1],[0,0]], B = [0;1], Q = I, R = 1: X = [[√3, 1], [1, √3]], K = [1, √3].
        // Tolerance 1e-14 absolute: entries O(1), conditioning O(1).
        let care = Care::solve(
            mat([[0.0, 1.0], [0.0, 0.0]]).as_ref(),
            mat([[0.0], [1.0]]).as_ref(),
            Mat::<f64>::identity(2, 2).as_ref(),
            mat([[1.0]]).as_ref(),
        )
        .unwrap();
        let s3 = 3f64.sqrt();
        let exact = mat([[s3, 1.0], [1.0, s3]]);
        assert!((&care.x - &exact).norm_max() < 1e-14, "{:?}", care.x);
        assert!((care.k[(0, 0)] - 1.0).abs() < 1e-14 && (care.k[(0, 1)] - s3).abs() < 1e-14);
        assert!(care.residual < 1e-15, "residual {:e}", care.residual);
    }

    #[test]
    fn no_inputs_reduces_to_lyapunov_and_empty_state_is_trivial() {
        // m = 0: G = 0 and the CARE is Aᵀ X + X A + Q = 0; for A = −1, Q = 2: X = 1. Tolerance
        // 1e-15: scalar arithmetic. n = 0: an empty solution, not a panic.
        let care = Care::solve(
            mat([[-1.0]]).as_ref(),
            Mat::<f64>::zeros(1, 0).as_ref(),
            mat([[2.0]]).as_ref(),
            Mat::<f64>::zeros(0, 0).as_ref(),
        )
        .unwrap();
        assert!((care.x[(0, 0)] - 1.0).abs() < 1e-15 && care.k.nrows() == 0);
        let empty = Mat::<f64>::zeros(0, 0);
        let care = Care::solve(
            empty.as_ref(),
            Mat::<f64>::zeros(0, 1).as_ref(),
            empty.as_ref(),
            mat([[1.0]]).as_ref(),
        )
        .unwrap();
        assert_eq!((care.x.nrows(), care.k.nrows(), care.k.ncols()), (0, 1, 0));
    }

    #[test]
    fn hamiltonian_projection_is_exact_on_hamiltonians() {
        // A Hamiltonian matrix is a fixed point of the projection (tolerance 0: the averages of
        // equal numbers are exact).
        let a = mat([[1.0, 2.0], [3.0, 4.0]]);
        let g = mat([[5.0, 6.0], [6.0, 7.0]]);
        let q = mat([[8.0, 9.0], [9.0, 10.0]]);
        let h = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
            (true, true) => a[(i, j)],
            (true, false) => -g[(i, j - 2)],
            (false, true) => -q[(i - 2, j)],
            (false, false) => -a[(j - 2, i - 2)],
        });
        let mut z = h.clone();
        make_hamiltonian(&mut z, 2);
        assert_eq!(z, h);
    }
}
