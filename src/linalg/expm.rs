//! Matrix exponential `e^A` of a dense real square matrix.
//!
//! # Method
//! Higham's scaling and squaring with Padé approximants (N. J. Higham, "The scaling and squaring
//! method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005,
//! Algorithm 2.3). With `‖A‖₁` the operator 1-norm (largest absolute column sum):
//!
//! 1. if `‖A‖₁ ≤ θ_m` for the smallest `m ∈ {3, 5, 7, 9}`, return the diagonal Padé approximant
//!    `r_m(A) = q_m(A)⁻¹ p_m(A)`;
//! 2. otherwise scale `A ← A / 2^s` with `s = max(0, ⌈log₂(‖A‖₁ / θ₁₃)⌉)`, form `r₁₃(A)` and square
//!    it `s` times: `e^A = r₁₃(A / 2^s)^{2^s}`.
//!
//! The thresholds `θ_m` are the largest norms for which the backward error of `r_m` is at most the
//! unit round-off `u = 2⁻⁵³` in exact arithmetic, so the result is the exponential of a matrix
//! within `u‖A‖` of `A`. The approximant is evaluated as `p_m = V + U`, `q_m = V − U` with `U`
//! holding the odd and `V` the even powers, and `(V − U) R = V + U` is solved by LU with partial
//! pivoting (`q_m` is well conditioned for `‖A‖₁ ≤ θ_m`, Higham 2005 §2).
//!
//! Not implemented: the 2009 refinement of Al-Mohy and Higham that reduces `s` for strongly
//! non-normal matrices (overscaling), and balancing. For matrices such as `[[a, b], [0, c]]` with
//! `|b| ≫ |a|, |c|` the 2005 algorithm can lose a few digits to overscaling.
//!
//! # Why hand-written
//! faer 0.24 has no matrix exponential, and zero-order-hold discretisation
//! ([`crate::statespace`]) needs one.

use super::memo::{key_of, BitsMemo};
use faer::linalg::solvers::Solve;
use faer::prelude::*;
use faer::{Mat, MatRef};

/// Errors reported by [`try_expm`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExpmError {
    /// The matrix is not square.
    #[error("matrix exponential needs a square matrix, got {nrows}×{ncols}")]
    NotSquare {
        /// Number of rows of the input.
        nrows: usize,
        /// Number of columns of the input.
        ncols: usize,
    },
    /// An entry of the input is NaN or infinite.
    #[error("matrix exponential input has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// Row of the first non-finite entry found (column-major scan).
        row: usize,
        /// Column of that entry.
        col: usize,
    },
    /// The exponential overflowed `f64` (e.g. `e^{1000}`).
    #[error("matrix exponential overflowed (result has non-finite entries)")]
    Overflow,
}

/// `θ_m` of Higham (2005), Table 2.3, for `m = 3, 5, 7, 9, 13`.
const THETA_3: f64 = 1.495_585_217_958_292e-2;
const THETA_5: f64 = 2.539_398_330_063_23e-1;
const THETA_7: f64 = 9.504_178_996_162_932e-1;
const THETA_9: f64 = 2.097_847_961_257_068e0;
const THETA_13: f64 = 5.371_920_351_148_152e0;

/// Padé coefficients `b_0..b_m` of `p_m(x) = Σ b_k x^k` (Higham 2005, eq. 2.4 scaled to integers).
const PADE_3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE_5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE_7: [f64; 8] = [
    17_297_280.0,
    8_648_640.0,
    1_995_840.0,
    277_200.0,
    25_200.0,
    1_512.0,
    56.0,
    1.0,
];
const PADE_9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3_960.0,
    90.0,
    1.0,
];
const PADE_13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// Matrix exponential `e^A` (see the module documentation for the method).
///
/// Non-finite input gives an all-NaN result and overflow gives infinite entries, as in
/// `scipy.linalg.expm`; use [`try_expm`] to have both reported as errors.
///
/// # Panics
/// If `a` is not square.
pub fn expm(a: MatRef<'_, f64>) -> Mat<f64> {
    assert_eq!(a.nrows(), a.ncols(), "expm needs a square matrix");
    if first_non_finite(a).is_some() {
        return Mat::from_fn(a.nrows(), a.ncols(), |_, _| f64::NAN);
    }
    expm_finite(a)
}

/// Matrix exponential `e^A`, reporting non-square or non-finite input and overflow as errors.
pub fn try_expm(a: MatRef<'_, f64>) -> Result<Mat<f64>, ExpmError> {
    if a.nrows() != a.ncols() {
        return Err(ExpmError::NotSquare {
            nrows: a.nrows(),
            ncols: a.ncols(),
        });
    }
    if let Some((row, col)) = first_non_finite(a) {
        return Err(ExpmError::NonFinite { row, col });
    }
    let e = expm_finite(a);
    if first_non_finite(e.as_ref()).is_some() {
        return Err(ExpmError::Overflow);
    }
    Ok(e)
}

/// `(e^{Ah}, ∫₀^h e^{As} ds B)` for every column of `b` at once, from one exponential of the
/// augmented matrix (Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC
/// 23(3), 1978):
///
/// ```text
/// exp([[A, B], [0, 0]] h) = [[e^{Ah}, ∫₀^h e^{As} ds B], [0, I]]
/// ```
///
/// The zero-order hold of a system and each delayed input's share of it. No inverse of `A` is
/// needed (it may be singular). Errors as [`try_expm`], and [`ExpmError::NotSquare`] if `a` is
/// not square or `b` has not `a`'s rows.
///
/// A result is kept ([`super::memo`]): the sampled plant of one rotor at one speed is formed by
/// several analyses (the verdicts, the crossings, the remedy trials), the same bits each time.
pub fn hold_integrals(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    h: f64,
) -> Result<(Mat<f64>, Mat<f64>), ExpmError> {
    static KEPT: BitsMemo<(Mat<f64>, Mat<f64>)> = BitsMemo::new(HOLDS_KEPT);
    let words = a.nrows() * (a.ncols() + b.ncols());
    let kept = KEPT.get_or_try(key_of(&[a, b], &[h]), words, || hold_anew(a, b, h))?;
    Ok((kept.0.clone(), kept.1.clone()))
}

/// The 8-byte words of the hold integrals [`hold_integrals`] keeps (inputs and results).
const HOLDS_KEPT: usize = 1 << 22;

/// [`hold_integrals`] computed.
fn hold_anew(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    h: f64,
) -> Result<(Mat<f64>, Mat<f64>), ExpmError> {
    let (n, m) = (a.nrows(), b.ncols());
    if a.ncols() != n || b.nrows() != n {
        return Err(ExpmError::NotSquare {
            nrows: n,
            ncols: a.ncols().max(b.nrows()),
        });
    }
    let aug = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)] * h,
        (true, false) => b[(i, j - n)] * h,
        _ => 0.0,
    });
    let e = try_expm(aug.as_ref())?;
    Ok((
        e.as_ref().submatrix(0, 0, n, n).to_owned(),
        e.as_ref().submatrix(0, n, n, m).to_owned(),
    ))
}

fn first_non_finite(a: MatRef<'_, f64>) -> Option<(usize, usize)> {
    (0..a.ncols())
        .flat_map(|j| (0..a.nrows()).map(move |i| (i, j)))
        .find(|&(i, j)| !a[(i, j)].is_finite())
}

/// Operator 1-norm: the largest absolute column sum.
fn norm_one(a: MatRef<'_, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `e^A` for a square matrix with finite entries.
fn expm_finite(a: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    if n == 0 {
        return Mat::zeros(0, 0);
    }
    let norm = norm_one(a);
    let a2 = a * a;
    if norm <= THETA_9 {
        let coeffs: &[f64] = if norm <= THETA_3 {
            &PADE_3
        } else if norm <= THETA_5 {
            &PADE_5
        } else if norm <= THETA_7 {
            &PADE_7
        } else {
            &PADE_9
        };
        let (u, v) = pade_low(a, &a2, coeffs);
        return pade_solve(&u, &v);
    }
    let s = (norm / THETA_13).log2().ceil().max(0.0) as i32;
    let scale = 2f64.powi(-s);
    let a_scaled = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let a2_scaled = Mat::from_fn(n, n, |i, j| a2[(i, j)] * (scale * scale));
    let (u, v) = pade_13(a_scaled.as_ref(), &a2_scaled);
    let mut r = pade_solve(&u, &v);
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

/// `U = A Σ_{k odd} b_k A^{k−1}`, `V = Σ_{k even} b_k A^k` for `m ≤ 9`, from powers of `A²`.
fn pade_low(a: MatRef<'_, f64>, a2: &Mat<f64>, b: &[f64]) -> (Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let m = b.len() - 1;
    let mut u_inner = Mat::<f64>::identity(n, n) * Scale(b[1]);
    let mut v = Mat::<f64>::identity(n, n) * Scale(b[0]);
    let mut power = a2.clone();
    for k in (2..=m).step_by(2) {
        // `power` = A^k here.
        v += &power * Scale(b[k]);
        u_inner += &power * Scale(b[k + 1]);
        if k + 2 <= m {
            power = &power * a2;
        }
    }
    (a * &u_inner, v)
}

/// `U` and `V` of the degree-13 approximant with Higham's 6-multiplication evaluation.
fn pade_13(a: MatRef<'_, f64>, a2: &Mat<f64>) -> (Mat<f64>, Mat<f64>) {
    let b = &PADE_13;
    let n = a.nrows();
    let id = Mat::<f64>::identity(n, n);
    let a4 = a2 * a2;
    let a6 = &a4 * a2;
    let u_high = &a6 * Scale(b[13]) + &a4 * Scale(b[11]) + a2 * Scale(b[9]);
    let u_inner = &a6 * &u_high
        + &a6 * Scale(b[7])
        + &a4 * Scale(b[5])
        + a2 * Scale(b[3])
        + &id * Scale(b[1]);
    let v_high = &a6 * Scale(b[12]) + &a4 * Scale(b[10]) + a2 * Scale(b[8]);
    let v = &a6 * &v_high
        + &a6 * Scale(b[6])
        + &a4 * Scale(b[4])
        + a2 * Scale(b[2])
        + &id * Scale(b[0]);
    (a * &u_inner, v)
}

/// Solves `(V − U) R = V + U`.
fn pade_solve(u: &Mat<f64>, v: &Mat<f64>) -> Mat<f64> {
    let q = v - u;
    let p = v + u;
    q.partial_piv_lu().solve(&p)
}

#[cfg(test)]
mod tests {
    //! Closed forms are evaluated with libm's `exp`, `sin`, `cos` (≤ 1 ulp). Backward-stable
    //! `expm` gives a relative error of about `κ_exp(A) · u`, where the condition number
    //! `κ_exp(A) ≥ ‖A‖` for these normal matrices, so tolerances are `1e-13` for `‖A‖ ≲ 10`
    //! (about 500 u, room for the up-to-8 matrix products and the LU solve), and scale with the
    //! number of squarings for the large-norm case.
    use super::*;

    fn max_rel_err(got: &Mat<f64>, want: &Mat<f64>) -> f64 {
        let scale = want.norm_max();
        (got - want).norm_max() / scale
    }

    fn rotation_generator(theta: f64) -> Mat<f64> {
        Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => -theta,
            (1, 0) => theta,
            _ => 0.0,
        })
    }

    fn rotation(theta: f64) -> Mat<f64> {
        let (s, c) = theta.sin_cos();
        Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) | (1, 1) => c,
            (0, 1) => -s,
            _ => s,
        })
    }

    #[test]
    fn diagonal_matches_scalar_exponentials() {
        // Entries span all Padé degrees (via the norm) and a result range of e^-30..e^12; each
        // entry is compared with its own scale (1e-13 relative per entry).
        for diag in [
            vec![0.01, -0.005],
            vec![0.2, -0.1, 0.05],
            vec![-0.9, 0.3],
            vec![2.0, -1.5],
            vec![-30.0, 0.5, 2.0, 12.0],
        ] {
            let n = diag.len();
            let a = Mat::from_fn(n, n, |i, j| if i == j { diag[i] } else { 0.0 });
            let e = expm(a.as_ref());
            for i in 0..n {
                for j in 0..n {
                    if i == j {
                        let want = diag[i].exp();
                        assert!(
                            (e[(i, i)] - want).abs() <= 1e-13 * want,
                            "diag {diag:?}: e[{i},{i}] = {} vs {want}",
                            e[(i, i)]
                        );
                    } else {
                        assert_eq!(e[(i, j)], 0.0);
                    }
                }
            }
        }
    }

    #[test]
    fn nilpotent_gives_exact_polynomial() {
        // Strictly upper triangular N (N⁴ = 0): e^N = I + N + N²/2 + N³/6. Norms 0.6 and 60 hit the
        // degree-7 Padé branch and the scaled degree-13 branch. 1e-13 relative to max |entry|.
        for scale in [0.1, 10.0] {
            let n = Mat::from_fn(4, 4, |i, j| {
                if j > i {
                    scale * (1.0 + i as f64 + 2.0 * j as f64) / 10.0
                } else {
                    0.0
                }
            });
            let n2 = &n * &n;
            let n3 = &n2 * &n;
            let want = Mat::<f64>::identity(4, 4) + &n + &n2 * Scale(0.5) + &n3 * Scale(1.0 / 6.0);
            let got = expm(n.as_ref());
            let err = max_rel_err(&got, &want);
            assert!(err < 1e-13, "scale {scale}: rel err {err:e}");
        }
    }

    #[test]
    fn rotation_generator_gives_cos_sin() {
        // θ chosen so that every branch (m = 3, 5, 7, 9, 13 unscaled, 13 with squaring) is used.
        // Tolerance 1e-13 (see module comment).
        for theta in [0.01, 0.2, 0.9, 2.0, 5.0, 40.0] {
            let got = expm(rotation_generator(theta).as_ref());
            let err = max_rel_err(&got, &rotation(theta));
            assert!(err < 1e-13, "θ = {theta}: rel err {err:e}");
        }
    }

    #[test]
    fn large_norm_rotation_and_triangular() {
        // ‖A‖ ≈ 1e3 needs s = 8 squarings. The rotation's relative condition number is ≈ θ = 1e3,
        // so the attainable accuracy is ≈ 1e3 u ≈ 1e-13; allow 1e-12.
        let theta = 1000.0;
        let got = expm(rotation_generator(theta).as_ref());
        let err = max_rel_err(&got, &rotation(theta));
        assert!(err < 1e-12, "rotation θ = 1e3: rel err {err:e}");

        // Upper triangular [[a, b], [0, c]]: e^A = [[e^a, b (e^a − e^c)/(a − c)], [0, e^c]].
        // Moderate non-normality (b = 1e3, eigenvalues −1 and −3): 1e-13 relative per entry.
        let (a, b, c) = (-1.0, 1000.0, -3.0);
        let m = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => a,
            (0, 1) => b,
            (1, 1) => c,
            _ => 0.0,
        });
        let got = expm(m.as_ref());
        let want12 = b * (f64::exp(a) - f64::exp(c)) / (a - c);
        for (g, w) in [
            (got[(0, 0)], a.exp()),
            (got[(0, 1)], want12),
            (got[(1, 1)], c.exp()),
        ] {
            assert!((g - w).abs() <= 1e-13 * w.abs(), "{g} vs {w}");
        }
        assert_eq!(got[(1, 0)], 0.0);
    }

    #[test]
    fn inverse_property_on_general_matrix() {
        // e^A e^{−A} = I for a dense non-symmetric matrix with ‖A‖₁ ≈ 7 (scaled branch).
        // Error ≈ ‖e^A‖ ‖e^{−A}‖ u; 1e-12 absolute.
        let a = Mat::from_fn(5, 5, |i, j| ((3 * i + 7 * j) % 11) as f64 / 8.0 - 0.6);
        let neg = &a * Scale(-1.0);
        let prod = expm(a.as_ref()) * expm(neg.as_ref());
        let err = (&prod - Mat::<f64>::identity(5, 5)).norm_max();
        assert!(err < 1e-12, "‖e^A e^-A − I‖ = {err:e}");
    }

    #[test]
    fn errors_and_edge_cases() {
        assert_eq!(
            try_expm(Mat::<f64>::zeros(2, 3).as_ref()),
            Err(ExpmError::NotSquare { nrows: 2, ncols: 3 })
        );
        let mut a = Mat::<f64>::zeros(3, 3);
        a[(2, 1)] = f64::NAN;
        assert_eq!(
            try_expm(a.as_ref()),
            Err(ExpmError::NonFinite { row: 2, col: 1 })
        );
        let nan = expm(a.as_ref());
        assert!((0..3).all(|i| (0..3).all(|j| nan[(i, j)].is_nan())));
        let big = Mat::from_fn(1, 1, |_, _| 1000.0);
        assert_eq!(try_expm(big.as_ref()), Err(ExpmError::Overflow));
        assert_eq!(expm(Mat::<f64>::zeros(0, 0).as_ref()).nrows(), 0);
        let zero = expm(Mat::<f64>::zeros(3, 3).as_ref());
        assert_eq!(zero, Mat::<f64>::identity(3, 3));
    }
}
