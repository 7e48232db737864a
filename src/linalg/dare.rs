//! Discrete algebraic Riccati equation (DARE) and discrete LQR gains.
//!
//! Solves `X = Aᵀ X A − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q` for the stabilising solution
//! `X = Xᵀ ⪰ 0` (`A − B K` Schur stable, `K = (R + Bᵀ X B)⁻¹ Bᵀ X A`), given `Q = Qᵀ ⪰ 0` and
//! `R = Rᵀ ≻ 0`, by the structure-preserving doubling algorithm (SDA; Chu, Fan, Lin & Wang,
//! *J. Phys. A* 2004). With `G = B R⁻¹ Bᵀ` and `W_k = I + G_k H_k`:
//!
//! ```text
//! A₀ = A,  G₀ = G,  H₀ = Q,
//! A_{k+1} = A_k W_k⁻¹ A_k,
//! G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ,
//! H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k   → X  (quadratically, as ρ(A − B K)^(2^k)).
//! ```
//!
//! Before the iteration the states are scaled exactly by the power-2 diagonal `D` of the
//! symplectic balancing ([`balance_hamiltonian`]): `(A, G, Q) ↦ (D⁻¹ A D, D⁻¹ G D⁻¹, D Q D)`,
//! `X = D⁻¹ X̃ D⁻¹` (the DARE is invariant under this change of coordinates; AMB plants mix
//! 1e5 N/m, µm and ampere-level entries). The iteration stops when
//! `‖H_{k+1} − H_k‖_F ≤ 4ε ‖H_{k+1}‖_F`; the result is checked: `ρ(A − B K) < 1` by the
//! eigenvalues of the closed loop. The reported residual ([`Dare`]) is
//! `‖Aᵀ X A − X − Aᵀ X B K + Q‖_F / ‖X‖_F` in the original coordinates.
//!
//!
//! Robustness: the relative change of `H` has a rounding floor above `4ε` on badly conditioned
//! problems; once it is below `√ε` and no longer falls (less than a factor 4 a step, where the
//! doubling squares it) the iteration is taken as converged there. Every solution is then
//! checked by its residual and `ρ(A − B K)`; when the doubling stalls, diverges or its solution
//! is not accurate enough (residual above [`RESIDUAL_TOL`]) while its last gain stabilises the
//! loop, Newton's method on the DARE (Hewer 1971: `X_{k+1} = (A − B K_k)ᵀ X_{k+1} (A − B K_k)
//! + Q + K_kᵀ R K_k`, each Stein equation by Smith's doubling) refines it from that gain.
//!
//! The dual problem `(Aᵀ, Cᵀ, W, V)` gives the one-step predictor Kalman filter of
//! `x[k+1] = A x + w`, `y = C x + v`: `P = X`, `L = Kᵀ = A P Cᵀ (C P Cᵀ + V)⁻¹`.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};

use super::balance::{balance_hamiltonian, balanced_eigenvalues};
use super::error::LinalgError;
use super::riccati::{symmetrised, Equation, Problem, Riccati};

/// Stabilising solution of the DARE: K = (R + Bᵀ X B)⁻¹ Bᵀ X A (u[k] = −K x[k]); the residual
/// is ‖Aᵀ X A − X − Aᵀ X B K + Q‖_F / ‖X‖_F (0 for X = 0).
pub type Dare = Riccati<Schur>;

/// `A − B K` is Schur stable: its spectral radius, from the eigenvalues of the closed loop, is
/// below 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schur {
    /// ρ(A − B K) < 1.
    pub spectral_radius: f64,
}

/// Why the DARE could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum DareError {
    #[error(transparent)]
    Linalg(#[from] LinalgError),
    #[error("R is not symmetric positive definite")]
    RNotPositiveDefinite,
    #[error("the doubling step {iteration} met a singular I + G H")]
    Singular { iteration: usize },
    #[error("the doubling iteration did not converge in {iterations} steps (last relative change {last_change:e}): (A, B) not stabilisable or (Q, A) not detectable on the unit circle")]
    NoConvergence { iterations: usize, last_change: f64 },
    #[error(
        "the computed solution does not stabilise A − B K (spectral radius {spectral_radius})"
    )]
    NotStabilising { spectral_radius: f64 },
}

/// At most this many doubling steps: each squares the contraction ρ(A − B K), so 60 steps reach
/// ρ^(2^60) and only a closed loop within ~1e-16 of the unit circle needs more.
const MAX_STEPS: usize = 60;
/// The stopping test on the relative change of H (a few ε: the floor of the rounding).
const STOP_TOL: f64 = 4.0 * f64::EPSILON;

impl Equation for Schur {
    type Error = DareError;

    /// Solves the DARE for its stabilising solution (module doc; [`Dare::solve`]).
    fn solve_checked(p: Problem<'_>) -> Result<Dare, DareError> {
        solve_dare(p)
    }
}

/// The DARE of the checked `p` (module doc).
fn solve_dare(p: Problem<'_>) -> Result<Dare, DareError> {
    let Problem { a, b, q, r, n, .. } = p;
    let r = symmetrised(r);
    let llt = r
        .llt(Side::Lower)
        .map_err(|_| DareError::RNotPositiveDefinite)?;
    let g = symmetrised((b * llt.solve(b.transpose())).as_ref());

    let bal = balance_hamiltonian(a, g.as_ref(), q.as_ref())?;
    let d = &bal.scale;
    let (hk, iterations, failure) = match doubling(bal.a, bal.g, bal.q, n) {
        Ok((h, it)) => (h, it, None),
        Err((e, Some(h))) => (h, stalled_steps(&e), Some(e)),
        Err((e, None)) => return Err(e),
    };
    let x = Mat::from_fn(n, n, |i, j| hk[(i, j)] / (d[i] * d[j]));
    let (q, r) = (q.as_ref(), r.as_ref());
    match (checked_solution(a, b, q, r, x, (iterations, 0)), failure) {
        (Ok(s), None) if s.residual <= RESIDUAL_TOL => Ok(s),
        (Ok(s), None) => Ok(newton(a, b, q, r, &s).unwrap_or(s)),
        // The doubling failed but its last iterate stabilises: Newton's method from there,
        // accepted only on its residual.
        (Ok(s), Some(e)) => newton(a, b, q, r, &s)
            .or(Some(s))
            .filter(|s| s.residual <= ACCEPT_TOL)
            .ok_or(e),
        (Err(e), None) | (Err(_), Some(e)) => Err(e),
    }
}

/// The largest residual a solution is accepted with after a failed doubling.
const ACCEPT_TOL: f64 = 1e-8;

/// Residual above which a doubling solution is refined by Newton's method (relative, see
/// [`Dare`]): a thousand times the SDA's attainable accuracy on well-conditioned
/// problems.
pub const RESIDUAL_TOL: f64 = 1e-11;

/// The structure-preserving doubling on the balanced `(A, G, H)`: `H → X̃` and the steps taken;
/// on failure the error and, when it is finite, the last `H` (for the Newton fallback).
#[allow(clippy::type_complexity)]
fn doubling(
    mut ak: Mat<f64>,
    mut gk: Mat<f64>,
    mut hk: Mat<f64>,
    n: usize,
) -> Result<(Mat<f64>, usize), (DareError, Option<Mat<f64>>)> {
    let eye = Mat::<f64>::identity(n, n);
    let mut iterations = 0;
    let mut last_change = f64::INFINITY;
    while last_change > STOP_TOL {
        if iterations == MAX_STEPS {
            let e = DareError::NoConvergence {
                iterations,
                last_change,
            };
            return Err((e, Some(hk)));
        }
        iterations += 1;
        let w = &eye + &gk * &hk;
        let lu = w.partial_piv_lu();
        let wa = lu.solve(&ak);
        let wg = lu.solve(&gk);
        if !(all_finite(&wa) && all_finite(&wg)) {
            let e = DareError::Singular {
                iteration: iterations,
            };
            return Err((e, Some(hk)));
        }
        let h_next = symmetrised((&hk + ak.transpose() * &hk * &wa).as_ref());
        let g_next = symmetrised((&gk + &ak * &wg * ak.transpose()).as_ref());
        let a_next = &ak * &wa;
        let hn = h_next.norm_l2();
        let change = (&h_next - &hk).norm_l2();
        let change = if hn > 0.0 { change / hn } else { change };
        if !change.is_finite() {
            let e = DareError::NoConvergence {
                iterations,
                last_change: change,
            };
            return Err((e, all_finite(&hk).then_some(hk)));
        }
        // At the rounding floor: below √ε and no longer squared away.
        let stalled = change <= STALL_TOL && change > 0.25 * last_change;
        last_change = change;
        (ak, gk, hk) = (a_next, g_next, h_next);
        if stalled {
            break;
        }
    }
    Ok((hk, iterations))
}

/// Below this relative change a doubling step that no longer shrinks it ends the iteration.
const STALL_TOL: f64 = 1.5e-8;

fn stalled_steps(e: &DareError) -> usize {
    match e {
        DareError::NoConvergence { iterations, .. } => *iterations,
        DareError::Singular { iteration } => *iteration,
        _ => 0,
    }
}

/// `K`, `ρ(A − B K)` and the residual of a candidate `X` found after `(iterations,
/// newton_steps)`; `Err` unless `ρ < 1`.
fn checked_solution(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    x: Mat<f64>,
    (iterations, newton_steps): (usize, usize),
) -> Result<Dare, DareError> {
    let x = symmetrised(x.as_ref());
    let btx = b.transpose() * &x;
    let s = symmetrised((r + &btx * b).as_ref());
    let k = s
        .llt(Side::Lower)
        .map_err(|_| DareError::RNotPositiveDefinite)?
        .solve(&btx * a);
    let spectral_radius = radius(a, b, k.as_ref())?;
    if spectral_radius.is_nan() || spectral_radius >= 1.0 {
        return Err(DareError::NotStabilising { spectral_radius });
    }
    let residual = relative_residual(a, b, q, x.as_ref(), k.as_ref());
    Ok(Dare {
        x,
        k,
        residual,
        iterations,
        newton_steps,
        closed_loop: Schur { spectral_radius },
    })
}

fn radius(a: MatRef<'_, f64>, b: MatRef<'_, f64>, k: MatRef<'_, f64>) -> Result<f64, DareError> {
    let closed = a - b * k;
    Ok(balanced_eigenvalues(closed.as_ref())?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max))
}

/// Newton's method on the DARE from the stabilising gain of `start` (Hewer 1971): every iterate
/// stabilises the loop and the residual falls quadratically near the solution. The best
/// iterate by residual; None when no step improved on `start`.
fn newton(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    start: &Dare,
) -> Option<Dare> {
    let mut best: Option<Dare> = None;
    let mut k = start.k.clone();
    for step in 1..=NEWTON_STEPS {
        let f = a - b * &k;
        let w = symmetrised((q + k.transpose() * r * &k).as_ref());
        let x = stein(f.as_ref(), w.as_ref())?;
        let steps = (start.iterations, start.newton_steps + step);
        let s = checked_solution(a, b, q, r, x, steps).ok()?;
        k = s.k.clone();
        let floor = best.as_ref().map_or(start.residual, |b| b.residual);
        if s.residual < floor {
            let done = s.residual <= RESIDUAL_TOL;
            best = Some(s);
            if done {
                break;
            }
        } else if best.is_some() {
            break;
        }
    }
    best
}

const NEWTON_STEPS: usize = 20;

/// The Stein equation `X = Fᵀ X F + W` for Schur-stable `F` by Smith's doubling,
/// `X ← X + F_kᵀ X F_k`, `F_k ← F_k²` (the series `Σ F^kᵀ W F^k` in `log₂` steps). None when
/// it does not converge (ρ(F) too close to 1) or overflows.
fn stein(f: MatRef<'_, f64>, w: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let mut x = w.to_owned();
    let mut fk = f.to_owned();
    for _ in 0..MAX_STEPS {
        let add = fk.transpose() * &x * &fk;
        let (an, xn) = (add.norm_l2(), x.norm_l2());
        x = &x + &add;
        if !(an.is_finite() && xn.is_finite()) {
            return None;
        }
        if an <= STOP_TOL * xn {
            return Some(symmetrised(x.as_ref()));
        }
        fk = &fk * &fk;
    }
    None
}

fn all_finite(m: &Mat<f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()))
}

/// `‖Aᵀ X A − X − Aᵀ X B K + Q‖_F / ‖X‖_F` (the residual of a [`Dare`]).
fn relative_residual(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> f64 {
    let xa = x * a;
    let res = a.transpose() * &xa - x - a.transpose() * (x * b) * k + q;
    let num = res.norm_l2();
    match x.norm_l2() {
        0.0 => num,
        xn => num / xn,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible uniform number in [−1, 1) (64-bit LCG, Knuth's MMIX constants).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random(rows: usize, cols: usize, state: &mut u64) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| uniform(state))
    }

    #[test]
    fn scalar_closed_form() {
        // x = a² x − a² b² x² / (r + b² x) + q  ⇔  b² x² + (r − a² r − q b²) x − q r = 0:
        // x = [−(r − a² r − q b²) + √((r − a² r − q b²)² + 4 b² q r)] / (2 b²).
        // a = 1.5 (unstable), b = 2, q = 3, r = 0.5: c = 0.5 − 1.125 − 12 = −12.625,
        // x = (12.625 + √(159.390625 + 24))/8. Tolerance 1e-14 relative: a handful of roundings.
        let (a, b, q, r) = (1.5, 2.0, 3.0, 0.5);
        let c: f64 = r - a * a * r - q * b * b;
        let exact = (-c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        let one = |v: f64| Mat::from_fn(1, 1, |_, _| v);
        let s = Dare::solve(
            one(a).as_ref(),
            one(b).as_ref(),
            one(q).as_ref(),
            one(r).as_ref(),
        )
        .unwrap();
        assert!(
            (s.x[(0, 0)] - exact).abs() <= 1e-14 * exact,
            "{}",
            s.x[(0, 0)]
        );
        // K = b x a / (r + b² x), and |a − b K| < 1.
        let k = b * exact * a / (r + b * b * exact);
        assert!((s.k[(0, 0)] - k).abs() <= 1e-14 * k.abs());
        assert!((a - b * k).abs() < 1.0);
        assert!(s.residual <= 1e-14);
    }

    #[test]
    fn random_stabilisable_systems_have_small_residual_and_a_stable_loop() {
        // Random A scaled to spectral radius about 1.3 (some modes unstable), random B, Q = Cᵀ C
        // + Cholesky-safe R: generically stabilisable and detectable. Residual within 1e-10
        // relative (the SDA's attainable accuracy is a few ε κ; these are well conditioned).
        let mut state = 0x5eed_u64;
        for (n, m) in [(2, 1), (4, 2), (8, 3), (12, 1), (20, 4)] {
            let a0 = random(n, n, &mut state);
            let rho = balanced_eigenvalues(a0.as_ref())
                .unwrap()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let a = a0 * faer::Scale(1.3 / rho);
            let b = random(n, m, &mut state);
            let c = random(n.div_ceil(2), n, &mut state);
            let q = c.transpose() * &c;
            let rr = random(m, m, &mut state);
            let r = &rr * rr.transpose() + Mat::<f64>::identity(m, m);
            let s = Dare::solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
            assert!(s.residual <= 1e-10, "n = {n}: residual {:e}", s.residual);
            assert!(s.closed_loop.spectral_radius < 1.0);
            // X symmetric positive semi-definite.
            let ev = s.x.self_adjoint_eigenvalues(Side::Lower).unwrap();
            let max = ev.iter().copied().fold(0.0, f64::max);
            assert!(ev.iter().all(|e| *e >= -1e-10 * max), "n = {n}: {ev:?}");
        }
    }

    #[test]
    fn badly_scaled_states_are_balanced() {
        // The scalar problem embedded with states scaled by 1e6 and 1e-6 (a diagonal similarity
        // leaves the closed-form X only rescaled): X = D⁻¹ diag(x₁, x₂) D⁻¹ exactly.
        let (a, b, q, r) = (1.5, 2.0, 3.0, 0.5);
        let c: f64 = r - a * a * r - q * b * b;
        let exact = (-c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        let dd = [1e6, 1e-6];
        let am = Mat::from_fn(2, 2, |i, j| if i == j { a } else { 0.0 });
        let bm = Mat::from_fn(2, 2, |i, j| if i == j { b / dd[i] } else { 0.0 });
        let qm = Mat::from_fn(2, 2, |i, j| if i == j { q * dd[i] * dd[i] } else { 0.0 });
        let rm = Mat::from_fn(2, 2, |i, j| if i == j { r } else { 0.0 });
        let s = Dare::solve(am.as_ref(), bm.as_ref(), qm.as_ref(), rm.as_ref()).unwrap();
        for (i, di) in dd.iter().enumerate() {
            let want = exact * di * di;
            assert!((s.x[(i, i)] - want).abs() <= 1e-13 * want);
        }
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let one = Mat::from_fn(1, 1, |_, _| 1.0);
        let neg = Mat::from_fn(1, 1, |_, _| -1.0);
        assert!(matches!(
            Dare::solve(one.as_ref(), one.as_ref(), one.as_ref(), neg.as_ref()),
            Err(DareError::RNotPositiveDefinite)
        ));
        // An unstable mode the input cannot reach: no stabilising solution.
        let a = Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { 0.0 });
        let b = Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let q = Mat::<f64>::identity(2, 2);
        assert!(Dare::solve(a.as_ref(), b.as_ref(), q.as_ref(), one.as_ref()).is_err());
        let nan = Mat::from_fn(1, 1, |_, _| f64::NAN);
        assert!(matches!(
            Dare::solve(nan.as_ref(), one.as_ref(), one.as_ref(), one.as_ref()),
            Err(DareError::Linalg(_))
        ));
    }
}

#[cfg(test)]
mod fallback_tests {
    use super::*;

    fn one(v: f64) -> Mat<f64> {
        Mat::from_fn(1, 1, |_, _| v)
    }

    /// Newton's method from a stabilising but wrong gain reaches the scalar closed form (the
    /// same as `scalar_closed_form`'s) to [`RESIDUAL_TOL`] relative: it stops once the residual
    /// is below that, and for this scalar problem the error equals the residual (4.3e-13 after
    /// three steps, computed independently).
    #[test]
    fn newton_from_a_stabilising_gain_reaches_the_closed_form() {
        let (a, b, q, r) = (1.5, 2.0, 3.0, 0.5);
        let c: f64 = r - a * a * r - q * b * b;
        let exact = (-c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        // K = 0.6: a − b K = 0.3, stable, far from the optimal gain.
        let start = Dare {
            x: one(1.0),
            k: one(0.6),
            residual: 1.0,
            iterations: 0,
            newton_steps: 0,
            closed_loop: Schur {
                spectral_radius: 0.3,
            },
        };
        let s = newton(
            one(a).as_ref(),
            one(b).as_ref(),
            one(q).as_ref(),
            one(r).as_ref(),
            &start,
        )
        .unwrap();
        assert!(
            (s.x[(0, 0)] - exact).abs() <= RESIDUAL_TOL * exact,
            "{}",
            s.x[(0, 0)]
        );
        assert!(s.residual <= RESIDUAL_TOL);
    }

    /// Smith's doubling against the scalar Stein closed form `x = w / (1 − f²)` (1e-15).
    #[test]
    fn stein_scalar() {
        let x = stein(one(0.9).as_ref(), one(2.0).as_ref()).unwrap();
        assert!((x[(0, 0)] - 2.0 / (1.0 - 0.81)).abs() <= 1e-15 * 20.0);
        assert!(stein(one(1.0).as_ref(), one(1.0).as_ref()).is_none());
    }
}
