//! The lowest plane modes by shift-invert subspace iteration (Bathe's subspace iteration) on the
//! banded Jacobi-scaled pencil `(K̃, M̃)` of `basis.rs`.
//!
//! With `F = K̃ − σ M̃` factored once as a banded `L D Lᵀ` (`O(n)` memory and work), each step is
//!
//! ```text
//! B = M̃ X,   Y = F⁻¹ B,   A_r = Yᵀ B (= Yᵀ F Y),   M_r = Yᵀ M̃ Y,
//! A_r w = μ M_r w,   X ← Y W,   λ = σ + μ,
//! ```
//!
//! Forming `A_r` from the right-hand side `B` instead of `Yᵀ K̃ Y` avoids the product of the stiff
//! matrix with smooth vectors, whose cancellation costs `ε λ_max` (the error of every full solve).
//! Mode `i` converges as `((λ_i − σ) / (λ_{q+1} − σ))^k` in `k` steps for a subspace of `q`
//! vectors. The shift is placed below the spectrum, `σ = −λ_e/2` with `λ_e` the current estimate of
//! the lowest elastic eigenvalue, so that `F` is positive definite for a stable rotor and the
//! rigid-body modes of a free rotor (`λ = 0`) converge at once.
//!
//! Completeness is checked, not assumed: the number of eigenvalues below the midpoint between the
//! last wanted and the next Ritz value is counted by the inertia of the shifted factorisation
//! (Sturm sequence); a mismatch enlarges the subspace and restarts.
//!
//! faer offers dense and sparse factorisations but no partial symmetric-definite eigensolver, and
//! no crate solves the banded pencil with a Sturm check; hence this module.

use super::basis::{ModalError, PlaneModes, ScaledPencil};
use crate::linalg::band::BandLdlt;
use crate::linalg::jacobi::checked_symmetric_eigen;
use faer::Mat;

/// Relative change of the wanted Ritz values between two steps at which they count as converged.
const TOL: f64 = 1e-12;
/// M̃-norm of the change of a wanted unit Ritz vector between two steps at which it counts as
/// converged; the shapes then carry ~1e-10 relative error (what an FRF from them needs).
const VTOL: f64 = 1e-10;
const MAX_STEPS: usize = 300;
/// Past this many steps converged values suffice (vectors of a cluster rotate within it).
const VECTOR_STEPS: usize = 150;
/// The value tolerance past `VECTOR_STEPS`, or once the values stagnate.
const LOOSE_TOL: f64 = 1e-9;
/// The values stagnate (round-off, not convergence, sets their change: fine meshes) when their
/// largest relative change has not fallen below this fraction of the previous one for
/// `STAGNANT_STEPS` steps in a row; a converging subspace shrinks it by `λ_count/λ_{q+1}` a step.
const STAGNANT_RATIO: f64 = 0.7;
const STAGNANT_STEPS: usize = 3;

/// The `count` lowest eigenpairs of the scaled pencil.
pub(crate) fn lowest(p: &ScaledPencil, count: usize) -> Result<PlaneModes, ModalError> {
    let n = p.k.n();
    let tau = p.roundoff();
    if p.count_below(-tau).is_some_and(|c| c > 0) {
        return Err(p.negative_verdict(-2.0 * tau));
    }
    let mut q = subspace_size(count, n);
    for _ in 0..4 {
        let (lam, x) = iterate(p, count, q)?;
        if let Some(&neg) = lam[p.rigid.min(count)..count].iter().find(|&&v| v < -tau) {
            return Err(p.negative_verdict(neg));
        }
        // Sturm check: exactly `count` eigenvalues below the midpoint to the next Ritz value.
        let complete = if count < lam.len() {
            let mid = 0.5 * (lam[count - 1] + lam[count]);
            p.count_below(mid).is_none_or(|c| c == count)
        } else {
            true
        };
        if complete {
            let xs = x.subcols(0, count).to_owned();
            return Ok(PlaneModes::from_scaled(p, &lam[..count], &xs));
        }
        if q == n {
            break;
        }
        q = (2 * q).min(n);
    }
    Err(ModalError::MissedModes)
}

/// Vectors in the subspace for `count` wanted modes.
pub(crate) fn subspace_size(count: usize, n: usize) -> usize {
    (2 * count + 8).min(n)
}

/// Deterministic start vectors: a rigid translation, a rigid tilt-like ramp, then pseudo-random
/// (a fixed linear congruential sequence), so that results do not depend on a seed.
fn start(n: usize, q: usize) -> Mat<f64> {
    start_seeded(n, q, 0)
}

pub(crate) fn start_seeded(n: usize, q: usize, seed: u64) -> Mat<f64> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15 ^ seed.wrapping_mul(0xD1B5_4A32_D192_ED03);
    let rigid_like = if seed == 0 { 2 } else { 0 };
    Mat::from_fn(n, q, |i, j| match j {
        _ if j >= rigid_like => {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        }
        0 => {
            if i % 2 == 0 {
                1.0
            } else {
                0.0
            }
        }
        _ => (i as f64 / n as f64) - 0.5,
    })
}

/// Subspace iteration with `q` vectors until the `count` lowest Ritz values settle; returns the
/// Ritz values (ascending) and the `M̃`-orthonormal Ritz vectors.
fn iterate(p: &ScaledPencil, count: usize, q: usize) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let n = p.k.n();
    let tau = p.roundoff();
    // A first shift of a millionth of the largest eigenvalue scale: far enough from the rigid-body
    // roots that one step does not collapse the subspace onto them; then σ follows the estimates.
    let mut sigma = -1e-6 * p.lambda_scale();
    let mut f = p.k.ldlt_shifted(sigma, Some(&p.m));
    let mut x = start(n, q);
    let mut refill: u64 = 1;
    let mut prev: Vec<f64> = Vec::new();
    let mut px = x.clone();
    // The rigid-body modes (λ = 0, a degenerate cluster) are exact to round-off as soon as the
    // subspace holds them; convergence is judged on the elastic ones.
    let rigid = p.rigid.min(count);
    let (mut last_change, mut stagnant) = (f64::INFINITY, 0usize);
    for step in 0..MAX_STEPS {
        let (lam, y) = ritz_step(p, &f, &x, sigma)?;
        x = y;
        if lam.len() <= count {
            x = refilled(x, lam.len(), q, refill);
            refill += 1;
        }
        let lam_e = lam.get(p.rigid).map_or(tau, |v| v.abs()).max(tau);
        let scale = |i: usize| lam[i].abs().max(lam_e);
        // The wanted values and the next one (the Sturm check's midpoint) exist in both steps.
        let comparable = lam.len() > count.min(q - 1) && prev.len() > count.min(q - 1);
        let values =
            comparable && (rigid..count).all(|i| (lam[i] - prev[i]).abs() <= TOL * scale(i));
        let vectors = values && vectors_settled(p, &x, &px, rigid, count);
        // Past VECTOR_STEPS: values settled to round-off (which on very fine meshes jitters above
        // TOL) are accepted.
        let change = if comparable {
            (rigid..count)
                .map(|i| (lam[i] - prev[i]).abs() / scale(i))
                .fold(0.0, f64::max)
        } else {
            f64::INFINITY
        };
        stagnant = if change > STAGNANT_RATIO * last_change {
            stagnant + 1
        } else {
            0
        };
        last_change = change;
        let loose = change <= LOOSE_TOL;
        if vectors || (loose && (step >= VECTOR_STEPS || stagnant >= STAGNANT_STEPS)) {
            return Ok((lam, x));
        }
        prev = lam;
        px = x.clone();
        // Shift below the spectrum: half the lowest elastic eigenvalue (refactor when it moves).
        let target = -0.5 * lam_e;
        if target < 2.0 * sigma || target > 0.5 * sigma {
            sigma = target;
            f = p.k.ldlt_shifted(sigma, Some(&p.m));
        }
    }
    Err(ModalError::NoConvergence)
}

/// One step of the module doc from the subspace `x` with the factorisation `f` of
/// `K̃ − σ M̃`: `B = M̃ X`, `Y = F⁻¹ B` (columns scaled, `F Y = B` kept), the Ritz pairs of
/// `(Yᵀ B, Yᵀ M̃ Y)`; returns `λ = σ + μ` and `X = Y W`.
fn ritz_step(
    p: &ScaledPencil,
    f: &BandLdlt,
    x: &Mat<f64>,
    sigma: f64,
) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let mut b = p.m.mul(x);
    let mut y = b.clone();
    f.solve_in_place(&mut y);
    // Column scaling (F Y = B is kept): the columns differ in size by the ratios of the μ.
    for j in 0..y.ncols() {
        let s = y.col(j).norm_l2();
        let s = if s > 0.0 { 1.0 / s } else { 1.0 };
        for i in 0..y.nrows() {
            y[(i, j)] *= s;
            b[(i, j)] *= s;
        }
    }
    let ar = y.transpose() * &b;
    let mr = y.transpose() * p.m.mul(&y);
    let (mu, w) = ritz(&ar, &mr)?;
    let lam: Vec<f64> = mu.iter().map(|m| m + sigma).collect();
    Ok((lam, &y * &w))
}

/// The subspace `x` with its first `kept` columns and fresh start vectors (seed `refill`) up to
/// `q`: directions lost to round-off, down to the wanted modes, are refilled.
///
/// Above the wanted modes the subspace goes on with what it kept: a fresh vector's `F⁻¹ M x`
/// lies in the span of the lowest modes to `(λ_1 − σ)/(λ_q − σ)`, so on a spectrum as spread as
/// a fine mesh's it would be dropped again, and its near-dependence, kept just above the drop
/// threshold, made the Ritz values jitter at 1e-7 (no convergence: 28 modes of the 100-element
/// free-free beam, `ambrotor modes`' default basis).
fn refilled(x: Mat<f64>, kept: usize, q: usize, refill: u64) -> Mat<f64> {
    let n = x.nrows();
    let extra = start_seeded(n, q - kept, refill);
    Mat::from_fn(n, q, |i, j| {
        if j < kept {
            x[(i, j)]
        } else {
            extra[(i, j - kept)]
        }
    })
}

/// The vectors converge as the square root of the values: checked on their own, by the
/// `M̃`-norm of the change of each wanted (sign-aligned) unit Ritz vector from `px` to `x`,
/// at most [`VTOL`] for the elastic ones (`rigid..count`).
fn vectors_settled(
    p: &ScaledPencil,
    x: &Mat<f64>,
    px: &Mat<f64>,
    rigid: usize,
    count: usize,
) -> bool {
    let n = x.nrows();
    let sign: Vec<f64> = (0..count)
        .map(|j| {
            let dot: f64 = (0..n).map(|k| x[(k, j)] * px[(k, j)]).sum();
            if dot < 0.0 {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    let d = Mat::from_fn(n, count, |i, j| x[(i, j)] - sign[j] * px[(i, j)]);
    let md = p.m.mul(&d);
    (rigid..count).all(|j| (0..n).map(|k| d[(k, j)] * md[(k, j)]).sum::<f64>() <= VTOL * VTOL)
}

/// Eigenpairs of the small pencil `(A, M)`, `M` positive semi-definite: `M = V S Vᵀ`, directions
/// with `s < 1e-10 s_max` dropped (lost to round-off), `T = V S^{-1/2}`, eigen of `Tᵀ A T`;
/// returns ascending `μ` and `W = T U` (`Wᵀ M W = I`).
fn ritz(a: &Mat<f64>, m: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let q = a.nrows();
    let sym =
        |x: &Mat<f64>| Mat::from_fn(x.nrows(), x.ncols(), |i, j| 0.5 * (x[(i, j)] + x[(j, i)]));
    let (sm, um) = checked_symmetric_eigen(&sym(m));
    let smax = sm.iter().fold(0.0f64, |s, &v| s.max(v));
    let keep: Vec<usize> = (0..q).filter(|&i| sm[i] > 1e-10 * smax).collect();
    let r = keep.len();
    if r == 0 {
        return Err(ModalError::NoConvergence);
    }
    let t = Mat::from_fn(q, r, |i, j| um[(i, keep[j])] / sm[keep[j]].sqrt());
    let at = t.transpose() * a * &t;
    let (mu, ua) = checked_symmetric_eigen(&sym(&at));
    Ok((mu, &t * ua))
}
