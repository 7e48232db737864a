//! The accuracy of a closed-loop pole as the eigen-solver computes it, so that a verdict can tell
//! a mode that merely sits on the stability boundary (undamped in the rotor file and not acted
//! on by the loop: `|z| = 1` or `Re s = 0` to round-off) from one the loop destabilises.
//!
//! The eigenvalues come from the QR algorithm on the balanced matrix `B = D⁻¹ A D`
//! ([`crate::linalg::balance::balanced_eigen`]). QR is backward stable: the computed
//! eigenvalues are exact for `B + E` with `‖E‖_F ≤ p(n) ε ‖B‖_F` (Golub & Van Loan, *Matrix
//! Computations*, §7.5.6, `p(n)` a modest function of the order; here `n`). To first order an
//! eigenvalue `λ_k` with right and left eigenvectors `x_k`, `y_k` moves by
//! `|δλ_k| ≤ κ_k ‖E‖₂`, `κ_k = ‖x_k‖ ‖y_k‖ / |y_kᴴ x_k|` (its condition number, §7.2.2), so
//!
//! ```text
//! |δλ_k| ≤ ROUND_OFF_SAFETY · κ_k · n · ε · ‖B‖_F,
//! ```
//!
//! with `κ_k` from the eigenvector matrix `X` of `B` itself (columns of unit norm): the rows
//! of `X⁻¹` are the left eigenvectors scaled to `y_kᴴ x_k = 1`, so `κ_k = ‖row_k(X⁻¹)‖`. A
//! sampled pole is stable when `|z| − 1 < −bound`, growing when `|z| − 1 > bound` and marginal
//! in between; a continuous one likewise with `Re s`.

use crate::linalg::balance::{balance, unit_columns};
use crate::linalg::error::LinalgError;
use crate::linalg::memo::{key_of, BitsMemo};
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat, MatRef};

/// Factor over the first-order bound (the second-order terms and `p(n)`'s constant).
pub const ROUND_OFF_SAFETY: f64 = 10.0;

/// Eigenvalues, eigenvectors (columns), each eigenvalue's round-off bound and the states'
/// participation in each eigenvalue ([`eigen_with_bounds`]).
pub type BoundedEigen = (Vec<c64>, Mat<c64>, Vec<f64>, Mat<f64>);

/// A solve [`eigen_with_bounds`] keeps: its result and the floor of its balanced matrix.
struct Solved {
    eigen: BoundedEigen,
    floor: f64,
}

/// The solves kept ([`crate::linalg::memo`]): where two analyses meet at one speed (the
/// verdict of PID alone on the whole rotor and its remedy's trial of PID unchanged at the
/// same speeds) they solve the same bits.
static SOLVED: BitsMemo<Solved> = BitsMemo::new(SOLVES_KEPT);
/// The eigenvalues alone kept, likewise.
static VALUES: BitsMemo<(Vec<c64>, f64)> = BitsMemo::new(SOLVES_KEPT / 8);
/// The 8-byte words of the solves kept (inputs and results).
const SOLVES_KEPT: usize = 1 << 23;

/// The eigenvalues of `a`, its eigenvectors (columns of unit norm, `a`'s coordinates), each
/// eigenvalue's round-off bound `|δλ_k|` (module doc), in `a`'s units, and the participation
/// of state `i` in eigenvalue `k`, `p_ik = |x_ik y_ki|` (`y_k` the left eigenvector with
/// `y_kᵀ x_k = 1`: `Σ_i x_ik y_ki = 1`, and `x_ik y_ki = ∂λ_k/∂a_ii`, the eigenvalue's
/// sensitivity to the state's own dynamics; unchanged by any scaling of the states, balancing
/// included, so the same in `a`'s coordinates).
pub fn eigen_with_bounds(a: MatRef<'_, f64>) -> Result<BoundedEigen, LinalgError> {
    let words = a.nrows() * (3 * a.nrows() + 3);
    let s = SOLVED.get_or_try(key_of(&[a], &[]), words, || solve(a))?;
    Ok(s.eigen.clone())
}

/// [`eigen_with_bounds`] computed, with the floor.
fn solve(a: MatRef<'_, f64>) -> Result<Solved, LinalgError> {
    let b = balance(a)?;
    let n = b.scale.len();
    let (values, mut x) = crate::linalg::francis::eigen(b.matrix.as_ref())?;
    unit_columns(&mut x);
    let y = x.partial_piv_lu().inverse();
    let floor = floor(&b.matrix);
    let bounds = (0..n)
        .map(|k| {
            let kappa = y.row(k).norm_l2();
            if kappa.is_finite() {
                kappa * floor
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let participation = Mat::from_fn(n, n, |i, k| (x[(i, k)] * y[(k, i)]).norm());
    let mut v = Mat::from_fn(n, n, |i, k| x[(i, k)] * b.scale[i]);
    unit_columns(&mut v);
    Ok(Solved {
        eigen: (values, v, bounds, participation),
        floor,
    })
}

/// The bound of a perfectly conditioned eigenvalue of the balanced matrix `b` (`κ = 1`), the
/// smallest bound any of its eigenvalues has: `κ_k ≥ 1` for unit `x_k` with `y_kᴴ x_k = 1`.
fn floor(b: &Mat<f64>) -> f64 {
    ROUND_OFF_SAFETY * b.nrows() as f64 * f64::EPSILON * b.norm_l2()
}

/// The eigenvalues [`eigen_with_bounds`] gives (bit for bit: the same balancing and the same QR
/// sweeps, [`crate::linalg::francis::eigenvalues`]) without the eigenvectors, and the smallest
/// round-off bound of any of them (`κ = 1`): an eigenvalue further than that inside the
/// stability boundary is not growing, whatever its own bound. Taken from a kept full solve of
/// the same bits when there is one.
pub fn eigenvalues_with_floor(a: MatRef<'_, f64>) -> Result<(Vec<c64>, f64), LinalgError> {
    let key = key_of(&[a], &[]);
    if let Some(s) = SOLVED.get(&key) {
        return Ok((s.eigen.0.clone(), s.floor));
    }
    let kept = VALUES.get_or_try(key, 2 * a.nrows() + 1, || {
        let b = balance(a)?;
        let values = crate::linalg::francis::eigenvalues(b.matrix.as_ref())?;
        Ok::<_, LinalgError>((values, floor(&b.matrix)))
    })?;
    Ok(kept.as_ref().clone())
}

#[cfg(test)]
mod tests {
    use super::super::whole_rotor::{grows, marginal, poles};
    use faer::linalg::solvers::DenseSolveCore;
    use faer::Mat;

    /// `S · blockdiag(r · R(θ), 0.5 · R(φ), 0.9) · S⁻¹` for a fixed, well-conditioned `S`: one
    /// undamped (`r = 1`) or growing pair, one damped pair, one damped real pole; `S` mixes
    /// them so that the eigen-solver sees a full matrix and round-off moves `|z|` off 1.
    fn sampled(r: f64) -> Mat<f64> {
        let (t, f) = (0.7_f64, 1.9_f64);
        let d = Mat::from_fn(5, 5, |i, j| match (i, j) {
            (0, 0) | (1, 1) => r * t.cos(),
            (0, 1) => -r * t.sin(),
            (1, 0) => r * t.sin(),
            (2, 2) | (3, 3) => 0.5 * f.cos(),
            (2, 3) => -0.5 * f.sin(),
            (3, 2) => 0.5 * f.sin(),
            (4, 4) => 0.9,
            _ => 0.0,
        });
        let s = Mat::from_fn(5, 5, |i, j| {
            if i == j {
                1.0
            } else {
                0.3 * ((3 * i + 7 * j) % 5) as f64 / 5.0 - 0.1
            }
        });
        let inv = s.partial_piv_lu().inverse();
        &s * &d * &inv
    }

    /// Both sides of the bound on a sampled loop (T = 50 µs): an undamped pair on `|z| = 1`
    /// (to round-off) is marginal, not growing; the same pair at `|z| = 1 + 1e-9`, orders of
    /// magnitude above the bound, grows; the damped poles are neither. The bound itself is tiny
    /// (< 1e-12) and not zero.
    /// The eigenvalues alone and their floor are the same bits computed afresh and taken from
    /// a kept full solve of the same matrix, and the full solve's eigenvalues are those bits.
    #[test]
    fn eigenvalues_from_a_kept_full_solve_are_the_same_bits() {
        let a = sampled(1.013);
        let bits = |v: &[faer::c64]| -> Vec<(u64, u64)> {
            v.iter().map(|z| (z.re.to_bits(), z.im.to_bits())).collect()
        };
        let (fresh, floor) = super::eigenvalues_with_floor(a.as_ref()).unwrap();
        let (full, _, _, _) = super::eigen_with_bounds(a.as_ref()).unwrap();
        let (kept, kept_floor) = super::eigenvalues_with_floor(a.as_ref()).unwrap();
        assert_eq!(bits(&fresh), bits(&full));
        assert_eq!(bits(&fresh), bits(&kept));
        assert_eq!(floor.to_bits(), kept_floor.to_bits());
    }

    #[test]
    fn undamped_pair_is_marginal_and_a_slightly_growing_one_is_not() {
        let t = 5e-5;
        let neutral = poles(&sampled(1.0), Some(t), 0.0, None).unwrap();
        let pair: Vec<_> = neutral
            .iter()
            .filter(|p| (p.radius.unwrap() - 1.0).abs() < 1e-6)
            .collect();
        assert_eq!(pair.len(), 2, "{neutral:?}");
        for p in &pair {
            assert!(p.round_off > 0.0 && p.round_off < 1e-12, "{p:?}");
            assert!(!grows(p) && marginal(p), "{p:?}");
        }
        let damped = neutral.iter().filter(|p| p.radius.unwrap() < 0.95);
        assert_eq!(damped.clone().count(), 3);
        assert!(damped.clone().all(|p| !grows(p) && !marginal(p)));
        let growing = poles(&sampled(1.0 + 1e-9), Some(t), 0.0, None).unwrap();
        let up: Vec<_> = growing
            .iter()
            .filter(|p| p.radius.unwrap() > 1.0 + 5e-10)
            .collect();
        assert_eq!(up.len(), 2, "{growing:?}");
        assert!(up.iter().all(|p| grows(p) && !marginal(p)));
    }

    /// The continuous side: `±j 1000` exactly is marginal, `1e-6 ± j 1000` (1/s) grows.
    #[test]
    fn continuous_undamped_pair_is_marginal() {
        let a = |re: f64| {
            Mat::from_fn(3, 3, |i, j| match (i, j) {
                (0, 0) | (1, 1) => re,
                (0, 1) => 1000.0,
                (1, 0) => -1000.0,
                (2, 2) => -50.0,
                (0, 2) | (2, 0) => 3.0,
                _ => 0.0,
            })
        };
        // The coupling to the real pole moves the pair: zero it for the undamped case.
        let mut m = a(0.0);
        m[(0, 2)] = 0.0;
        let ps = poles(&m, None, 0.0, None).unwrap();
        let pair: Vec<_> = ps.iter().filter(|p| p.frequency_hz > 100.0).collect();
        assert_eq!(pair.len(), 2);
        assert!(pair.iter().all(|p| marginal(p) && !grows(p)), "{pair:?}");
        let mut g = a(1e-6);
        g[(0, 2)] = 0.0;
        let ps = poles(&g, None, 0.0, None).unwrap();
        assert!(ps
            .iter()
            .filter(|p| p.frequency_hz > 100.0)
            .all(|p| grows(p) && !marginal(p)));
    }
}
