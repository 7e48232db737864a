//! Diagonal balancing (Parlett–Reinsch, as LAPACK's `gebal` with `job = 'S'`).
//!
//! For a square A it finds D = diag(d₁ … dₙ), every dᵢ a power of 2, such that
//! B = D⁻¹ A D has off-diagonal row and column 2-norms of comparable size (Osborne's objective,
//! ‖off-diag(B)‖_F, reduced index by index in powers of 2 as Parlett and Reinsch do). Because the dᵢ are
//! powers of 2 the similarity is exact in floating point, and the eigenvalues of B are those of A.
//! faer's eigen-solvers do no balancing; on AMB rotor matrices (stiffnesses 1e5–1e7 N/m next to
//! 1e-6 m displacements) that loses up to 1e-8 relative accuracy in the eigenvalues and, on a
//! Riccati Hamiltonian, the count of stable eigenvalues. Hence this module.
//!
//! [`balance_hamiltonian`] is the structure-preserving variant for the Riccati Hamiltonian
//! H = [[A, −G], [−Q, −Aᵀ]] (G = B R⁻¹ Bᵀ): the similarity diag(D, D⁻¹) is symplectic, keeps H
//! Hamiltonian and maps (A, G, Q) to (D⁻¹ A D, D⁻¹ G D⁻¹, D Q D); the Riccati solution maps as
//! X ↦ D X D.

use faer::{c64, Mat, MatRef};

use super::error::{check_finite, check_square, LinalgError};

/// Result of [`balance`]: `matrix` = D⁻¹ A D with D = diag(`scale`).
#[derive(Debug, Clone)]
pub struct Balanced {
    /// Diagonal of D (powers of 2).
    pub scale: Vec<f64>,
    /// The balanced matrix D⁻¹ A D.
    pub matrix: Mat<f64>,
}

/// Result of [`balance_hamiltonian`]: the scaled blocks and D.
#[derive(Debug, Clone)]
pub struct BalancedHamiltonian {
    /// Diagonal of D (powers of 2).
    pub scale: Vec<f64>,
    /// D⁻¹ A D.
    pub a: Mat<f64>,
    /// D⁻¹ G D⁻¹.
    pub g: Mat<f64>,
    /// D Q D.
    pub q: Mat<f64>,
}

/// A step is kept only if it reduces the index's share of ‖off-diagonal‖²_F below this fraction
/// (0.9 ≈ 0.95², LAPACK's threshold on the unsquared norms).
const REDUCTION: f64 = 0.9;
/// Scale factors stay within 2^±300, so that D Q D cannot overflow through the balancing alone.
const SCALE_LIMIT: f64 = 2.037_035_976_334_486e90; // 2^300
/// Safety bound on sweeps: every kept step strictly decreases a bounded-below objective, so this
/// is never reached in practice.
const MAX_SWEEPS: usize = 200;

/// Squared norms of the entries that a scaling of index i by f multiplies by f, f⁻¹, f², f⁻².
type Weights = [f64; 4];

/// The part of ‖off-diagonal‖²_F that depends on f (exact: each entry scales by a power of f).
fn objective(w: &Weights, f: f64) -> f64 {
    let f2 = f * f;
    w[0] * f2 + w[1] / f2 + w[2] * f2 * f2 + w[3] / (f2 * f2)
}

/// The Parlett–Reinsch sweep with Osborne's Frobenius objective, shared by the plain and the
/// Hamiltonian variants: for each index in turn, move fᵢ by powers of 2 downhill on the
/// (convex in log f) objective and keep the step if it reduces it below [`REDUCTION`].
///
/// `weights(state, i)` returns the [`Weights`] of index i; `apply(state, i, f)` performs the
/// scaling. Returns D's diagonal.
fn parlett_reinsch<S>(
    n: usize,
    state: &mut S,
    weights: impl Fn(&S, usize) -> Weights,
    apply: impl Fn(&mut S, usize, f64),
) -> Vec<f64> {
    let mut scale = vec![1.0; n];
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for (i, si) in scale.iter_mut().enumerate() {
            let w = weights(state, i);
            if w[0] + w[2] == 0.0 || w[1] + w[3] == 0.0 {
                continue; // nothing to balance against: any scaling is as good
            }
            let before = objective(&w, 1.0);
            let (mut f, mut best) = (1.0, before);
            for step in [2.0, 0.5] {
                loop {
                    let trial = objective(&w, f * step);
                    let within = (*si * f * step).abs() <= SCALE_LIMIT
                        && (*si * f * step).abs() >= 1.0 / SCALE_LIMIT;
                    if trial < best && within {
                        f *= step;
                        best = trial;
                    } else {
                        break; // also on NaN from 0·∞ at extreme f
                    }
                }
                if f != 1.0 {
                    break;
                }
            }
            if best < REDUCTION * before {
                *si *= f;
                apply(state, i, f);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    scale
}

/// Sum of squares of column `j` of `m`, leaving out row `skip`.
fn col_sq(m: &Mat<f64>, j: usize, skip: Option<usize>) -> f64 {
    (0..m.nrows())
        .filter(|&k| Some(k) != skip)
        .map(|k| m[(k, j)] * m[(k, j)])
        .sum()
}

/// Sum of squares of row `i` of `m`, leaving out column `skip`.
fn row_sq(m: &Mat<f64>, i: usize, skip: Option<usize>) -> f64 {
    (0..m.ncols())
        .filter(|&k| Some(k) != skip)
        .map(|k| m[(i, k)] * m[(i, k)])
        .sum()
}

/// `[col_sq(m, i, Some(i)), row_sq(m, i, Some(i))]` of the square `m` in one pass: the two sums
/// run side by side, each adding the same terms in the same order (from 0.0, index 0 first) as
/// its own pass, so the same bits; independent of each other, they overlap in the pipeline.
fn off_diagonal_sq(m: &Mat<f64>, i: usize) -> [f64; 2] {
    let col = m.col_as_slice(i);
    let (mut c, mut r) = (0.0, 0.0);
    for (k, &v) in col.iter().enumerate() {
        if k != i {
            let w = m[(i, k)];
            c += v * v;
            r += w * w;
        }
    }
    [c, r]
}

/// Balances the square matrix `a`: returns D (powers of 2) and D⁻¹ A D.
///
/// Minimises the Frobenius norm of the off-diagonal part (diagonal entries are invariant under
/// the similarity), index by index, in powers of 2.
pub fn balance(a: MatRef<'_, f64>) -> Result<Balanced, LinalgError> {
    let n = check_square("A", a)?;
    check_finite("A", a)?;
    let mut m = a.to_owned();
    let scale = parlett_reinsch(
        n,
        &mut m,
        |m, i| {
            let [c, r] = off_diagonal_sq(m, i);
            [c, r, 0.0, 0.0]
        },
        |m, i, f| {
            for k in 0..n {
                m[(i, k)] /= f;
                m[(k, i)] *= f;
            }
        },
    );
    Ok(Balanced { scale, matrix: m })
}

/// Symplectic balancing of the Hamiltonian [[A, −G], [−Q, −Aᵀ]] given its blocks (G, Q
/// symmetric). Scaling state i by f multiplies column i of A and row/column i of Q by f (Qᵢᵢ by
/// f²) and divides row i of A and row/column i of G by f (Gᵢᵢ by f²); each off-diagonal block
/// entry appears twice in H, Qᵢᵢ and Gᵢᵢ once, which gives the exact change of ‖H‖²_F.
pub fn balance_hamiltonian(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<BalancedHamiltonian, LinalgError> {
    let n = check_square("A", a)?;
    super::error::check_shape("G", g, (n, n))?;
    super::error::check_shape("Q", q, (n, n))?;
    for (what, m) in [("A", a), ("G", g), ("Q", q)] {
        check_finite(what, m)?;
    }
    let mut blocks = (a.to_owned(), g.to_owned(), q.to_owned());
    let scale = parlett_reinsch(
        n,
        &mut blocks,
        |(a, g, q), i| {
            let grows = col_sq(a, i, Some(i)) + col_sq(q, i, Some(i));
            let shrinks = row_sq(a, i, Some(i)) + row_sq(g, i, Some(i));
            [
                2.0 * grows,
                2.0 * shrinks,
                q[(i, i)].powi(2),
                g[(i, i)].powi(2),
            ]
        },
        |(a, g, q), i, f| {
            for k in 0..n {
                a[(i, k)] /= f;
                a[(k, i)] *= f;
                g[(i, k)] /= f;
                g[(k, i)] /= f;
                q[(i, k)] *= f;
                q[(k, i)] *= f;
            }
        },
    );
    let (a, g, q) = blocks;
    Ok(BalancedHamiltonian { scale, a, g, q })
}

/// Eigenvalues of `a` computed by faer after [`balance`].
pub fn balanced_eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<c64>, LinalgError> {
    let b = balance(a)?;
    b.matrix
        .eigenvalues()
        .map_err(|_| LinalgError::EigenNoConvergence)
}

/// Eigenvalues and right eigenvectors of `a` computed after [`balance`].
///
/// The eigenvectors V_B of D⁻¹ A D are mapped back as V = D V_B and every column is normalised to
/// unit 2-norm, so `a · V[:, k] = λ_k V[:, k]` in the original coordinates.
pub fn balanced_eigen(a: MatRef<'_, f64>) -> Result<(Vec<c64>, Mat<c64>), LinalgError> {
    let b = balance(a)?;
    let evd = b
        .matrix
        .eigen()
        .map_err(|_| LinalgError::EigenNoConvergence)?;
    let n = b.scale.len();
    let values: Vec<c64> = (0..n).map(|k| evd.S()[k]).collect();
    let mut v = Mat::from_fn(n, n, |i, k| evd.U()[(i, k)] * b.scale[i]);
    unit_columns(&mut v);
    Ok((values, v))
}

/// Every nonzero column of `v` scaled to unit 2-norm.
pub fn unit_columns(v: &mut Mat<c64>) {
    for k in 0..v.ncols() {
        let norm = v.col(k).norm_l2();
        if norm > 0.0 {
            for i in 0..v.nrows() {
                v[(i, k)] /= norm;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// The one-pass sums of the balancing are the two separate sums bit for bit.
    #[test]
    fn one_pass_sums_are_the_separate_sums_bit_for_bit() {
        let m = faer::Mat::from_fn(37, 37, |i, j| {
            let x = ((7 * i + 13 * j) % 19) as f64 - 9.0;
            x * 10f64.powi(((i * j) % 9) as i32 - 4) / 3.0
        });
        for i in 0..37 {
            let [c, r] = super::off_diagonal_sq(&m, i);
            assert_eq!(c.to_bits(), super::col_sq(&m, i, Some(i)).to_bits());
            assert_eq!(r.to_bits(), super::row_sq(&m, i, Some(i)).to_bits());
        }
    }

    use super::*;

    /// Tridiagonal Toeplitz T (diagonal `d`, super `up`, sub `low`) similarity-transformed by
    /// S = diag(10^e_i), e alternating in ±4, so the entries of S T S⁻¹ span 1e-8 … 1e8. The
    /// eigenvalues d + 2√(up·low) cos(kπ/(n+1)) are known in closed form.
    fn scaled_toeplitz(n: usize, d: f64, up: f64, low: f64) -> (Mat<f64>, Vec<c64>) {
        let e: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 4.0 } else { -4.0 })
            .collect();
        let s: Vec<f64> = e.iter().map(|&e| 10f64.powf(e)).collect();
        let t = |i: usize, j: usize| match (i as isize) - (j as isize) {
            0 => d,
            -1 => up,
            1 => low,
            _ => 0.0,
        };
        let a = Mat::from_fn(n, n, |i, j| s[i] * t(i, j) / s[j]);
        let root = c64::new(up * low, 0.0).sqrt();
        let exact = (1..=n)
            .map(|k| {
                c64::new(d, 0.0)
                    + root * (2.0 * (k as f64 * std::f64::consts::PI / (n as f64 + 1.0)).cos())
            })
            .collect();
        (a, exact)
    }

    /// Largest distance from each exact eigenvalue to the nearest computed one.
    fn max_match_error(computed: &[c64], exact: &[c64]) -> f64 {
        exact
            .iter()
            .map(|e| {
                computed
                    .iter()
                    .map(|c| (c - e).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn balancing_is_exact_similarity_by_powers_of_two() {
        let (a, _) = scaled_toeplitz(7, -1.0, 2.0, -0.5);
        let b = balance(a.as_ref()).unwrap();
        for &s in &b.scale {
            assert_eq!(s.log2().fract(), 0.0, "scale {s} is not a power of 2");
        }
        // Exactness: D B D⁻¹ reproduces A bit for bit (tolerance 0, powers of 2 are exact).
        for i in 0..7 {
            for j in 0..7 {
                assert_eq!(b.scale[i] * b.matrix[(i, j)] / b.scale[j], a[(i, j)]);
            }
        }
    }

    #[test]
    fn eigenvalues_of_matrix_spanning_1e_minus8_to_1e8() {
        // Complex pairs -1 ± 2i cos(kπ/(n+1)) (up·low < 0) and a real spectrum.
        // Tolerance 1e-12 absolute on eigenvalues of modulus ≤ 3: the balanced matrix is the
        // well-conditioned Toeplitz matrix up to powers of 2, so faer's backward-stable QR reaches
        // ~1e-15; 1e-12 leaves margin for the residual scaling by 10^±4 that powers of 2 cannot
        // undo exactly. (faer without balancing was off by 0.44 on these matrices when written.)
        for (d, up, low) in [(-1.0, 2.0, -0.5), (0.5, 1.0, 1.0)] {
            let (a, exact) = scaled_toeplitz(9, d, up, low);
            let max_abs = a.norm_max();
            let min_abs = (0..9)
                .flat_map(|i| (0..9).map(move |j| (i, j)))
                .map(|(i, j)| a[(i, j)].abs())
                .filter(|&x| x > 0.0)
                .fold(f64::INFINITY, f64::min);
            assert!(
                max_abs >= 1e8 && min_abs <= 1e-8,
                "test matrix not badly scaled"
            );
            let err = max_match_error(&balanced_eigenvalues(a.as_ref()).unwrap(), &exact);
            assert!(err < 1e-12, "balanced eigenvalue error {err:e}");
        }
    }

    #[test]
    fn eigenvectors_map_back_to_original_coordinates() {
        // ‖A v − λ v‖ / ‖A‖ with unit v: 1e-12 for the same reason as above.
        let (a, _) = scaled_toeplitz(6, -1.0, 2.0, -0.5);
        let (values, v) = balanced_eigen(a.as_ref()).unwrap();
        let ac = Mat::from_fn(6, 6, |i, j| c64::new(a[(i, j)], 0.0));
        let av = &ac * &v;
        for (k, &lambda) in values.iter().enumerate() {
            let res: f64 = (0..6)
                .map(|i| (av[(i, k)] - lambda * v[(i, k)]).norm_sqr())
                .sum::<f64>()
                .sqrt();
            assert!((v.col(k).norm_l2() - 1.0).abs() < 1e-14);
            assert!(res / a.norm_l2() < 1e-12, "eigenpair {k}: residual {res:e}");
        }
    }

    #[test]
    fn hamiltonian_balancing_preserves_structure() {
        // G and Q stay symmetric and the Riccati map X ↦ D X D holds exactly (tolerance 0).
        let a = Mat::from_fn(3, 3, |i, j| {
            [[0.0, 1e6, 0.0], [-1e-3, 0.0, 1.0], [0.0, 2.0, -3.0]][i][j]
        });
        let g = Mat::from_fn(3, 3, |i, j| if i == j { [1e-8, 1.0, 4.0][i] } else { 0.0 });
        let q = Mat::from_fn(3, 3, |i, j| if i == j { [1e12, 0.0, 1.0][i] } else { 0.0 });
        let h = balance_hamiltonian(a.as_ref(), g.as_ref(), q.as_ref()).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let (di, dj) = (h.scale[i], h.scale[j]);
                assert_eq!(h.a[(i, j)], a[(i, j)] / di * dj);
                assert_eq!(h.g[(i, j)], g[(i, j)] / di / dj);
                assert_eq!(h.q[(i, j)], q[(i, j)] * di * dj);
                assert_eq!(h.g[(i, j)], h.g[(j, i)]);
            }
        }
        assert!(h.scale.iter().any(|&s| s != 1.0), "nothing was balanced");
    }

    #[test]
    fn rejects_bad_input() {
        let a = Mat::from_fn(2, 2, |i, j| if i == j { f64::NAN } else { 1.0 });
        assert_eq!(
            balance(a.as_ref()).unwrap_err(),
            LinalgError::NonFinite { what: "A" }
        );
        let r = Mat::<f64>::zeros(2, 3);
        assert!(matches!(
            balanced_eigenvalues(r.as_ref()),
            Err(LinalgError::DimensionMismatch { .. })
        ));
    }
}
