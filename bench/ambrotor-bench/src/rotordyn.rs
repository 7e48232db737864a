//! The modal and Campbell cases, and their untimed references.
//!
//! Timed: `FeModel::new` (assembly), `ReducedRotor::new` (the `max(K + 8, 16)` lowest undamped
//! plane modes, the basis) and `ReducedRotor::roots_along` over the speeds: the eigenvalues of
//! `(λ² M + λ (C + Ω G) + K) q = 0` in that basis refined by Newton's method on the full banded
//! model (so the roots are those of the full model, not of the basis), and for undamped rotors
//! followed from speed to speed with an inertia (Sturm) check. Frequencies follow
//! bench/README.md: `Im λ / 2π` of the roots with `Im λ > 0`, those under `--min-freq-hz`
//! dropped, sorted, the K lowest; no tracking in the result.
//!
//! References (untimed; skipped with `--no-references`): the same solve with every plane mode in
//! the basis (an exact reduction, `solve_without_shapes`),
//! and an independent dense one, the eigenvalues of the full first-order matrix
//! `[[0, I], [−M⁻¹K, −M⁻¹(C + Ω G)]]` of the assembled `4 n_nodes` DOF (faer `eigenvalues`).

use ambrotor::fe::FeModel;
use ambrotor::input::RotorSpec;
use ambrotor::modal::ReducedRotor;
use anyhow::{anyhow, bail, Context, Result};
use faer::{Mat, Side};
use rayon::prelude::*;
use std::f64::consts::PI;

/// The sweep of a modal or Campbell case.
pub struct Sweep {
    pub speeds_hz: Vec<f64>,
    pub modes: usize,
    pub min_freq_hz: f64,
}

/// The K lowest frequencies at or above `min` Hz.
fn pick(mut f: Vec<f64>, k: usize, min: f64, speed_hz: f64) -> Result<Vec<f64>> {
    f.retain(|&v| v >= min);
    f.sort_by(f64::total_cmp);
    if f.len() < k {
        bail!(
            "only {} lateral frequencies above {min} Hz at {speed_hz} Hz, need {k}",
            f.len()
        );
    }
    f.truncate(k);
    Ok(f)
}

/// Plane modes in the basis whose eigenvalues start the refinement: `max(K + 8, 16)` (the
/// refinement on the full model makes the roots exact, so the basis only has to hold the wanted
/// roots' estimates).
pub fn estimate_basis(sweep: &Sweep) -> usize {
    (sweep.modes + 8).max(16)
}

fn solve_reduced(reduced: &ReducedRotor, sweep: &Sweep, speeds: &[f64]) -> Result<Vec<Vec<f64>>> {
    speeds
        .par_iter()
        .map(|&s| {
            let sm = reduced
                .solve_without_shapes(2.0 * PI * s)
                .map_err(|e| anyhow!("at {s} Hz: {e}"))?;
            let f = sm.modes.iter().map(|m| m.frequency_hz).collect();
            pick(f, sweep.modes, sweep.min_freq_hz, s)
        })
        .collect()
}

/// The timed computation: frequencies per speed, `[S][K]`: the reduced rotor's eigenvalues
/// refined on the full model, followed along the speeds (`ReducedRotor::roots_along`).
pub fn frequencies(spec: &RotorSpec, sweep: &Sweep) -> Result<Vec<Vec<f64>>> {
    let model = FeModel::new(spec);
    let reduced = ReducedRotor::new(&model, Some(estimate_basis(sweep)))?;
    let speeds: Vec<f64> = sweep.speeds_hz.iter().map(|s| 2.0 * PI * s).collect();
    let roots = reduced.roots_along(&model, &speeds, sweep.modes, sweep.min_freq_hz)?;
    roots
        .into_iter()
        .zip(&sweep.speeds_hz)
        .map(|(r, &s)| {
            let f = r.iter().map(|r| r.frequency_hz).collect();
            pick(f, sweep.modes, sweep.min_freq_hz, s)
        })
        .collect()
}

/// Indices of `n` speeds: first, last and evenly between (the ROSS peer's rule).
pub fn reference_indices(n_speeds: usize, n: usize) -> Vec<usize> {
    let n = n.min(n_speeds);
    let mut idx: Vec<usize> = (0..n)
        .map(|i| ((i * (n_speeds - 1)) as f64 / (n.max(2) - 1) as f64).round() as usize)
        .collect();
    idx.dedup();
    idx
}

/// `L⁻¹ A L⁻ᵀ` for the Cholesky factor `L` of `M`.
fn congruence(l: faer::MatRef<'_, f64>, a: &Mat<f64>) -> Mat<f64> {
    use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
    let mut x = a.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), faer::Par::Seq);
    let mut y = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, y.as_mut(), faer::Par::Seq);
    y.transpose().to_owned()
}

/// The same K frequencies from the dense first-order matrix at `speed_hz`.
///
/// `[[0, I], [−M⁻¹K, −M⁻¹B]]` (`B = C + Ω G`) is used in a similar, better scaled form: with
/// `M = L Lᵀ`, `q = L⁻ᵀ p` and the state `(s p, ṗ)`, `A = [[0, s I], [−K̃ / s, −B̃]]`,
/// `K̃ = L⁻¹ K L⁻ᵀ`, `B̃ = L⁻¹ B L⁻ᵀ`, `s = ‖K̃‖_F^½ ≈ ω_max`. Unscaled, `‖A‖ ≈ ω_max²` and an
/// unbalanced eigen-solver (faer does not balance) loses `ε ω_max² / ω` relative on a mode at `ω`:
/// 9e-4 at shaft30's first mode, more than the modal truncation under test.
pub fn dense_frequencies(model: &FeModel, sweep: &Sweep, speed_hz: f64) -> Result<Vec<f64>> {
    let n = model.n_dof();
    let llt = model
        .mass_matrix()
        .llt(Side::Lower)
        .map_err(|e| anyhow!("mass matrix not SPD: {e:?}"))?;
    let l = llt.L();
    let b = model.damping_matrix() + model.gyroscopic_matrix() * faer::Scale(2.0 * PI * speed_hz);
    let kt = congruence(l, &model.stiffness_matrix());
    let bt = congruence(l, &b);
    let s = kt.norm_l2().sqrt().max(f64::MIN_POSITIVE);
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => s * f64::from(i == j - n),
        (false, true) => -kt[(i - n, j)] / s,
        (false, false) => -bt[(i - n, j - n)],
    });
    let ev = a
        .eigenvalues()
        .map_err(|e| anyhow!("dense eigenvalues: {e:?}"))?;
    let f = ev
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.im / (2.0 * PI))
        .collect();
    pick(f, sweep.modes, sweep.min_freq_hz, speed_hz)
}

/// Untimed references: the exact-reduction and dense errors of `got` (the timed result).
pub struct References {
    pub speeds_hz: Vec<f64>,
    pub dense_max_rel_err: f64,
    /// None when skipped (large models: as expensive as the dense solve).
    pub exact_reduction_max_rel_err: Option<f64>,
    pub seconds: f64,
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs())
        .fold(0.0, f64::max)
}

/// Dense references at 3 speeds (1 above 400 DOF, where one dense solve of the 2n first-order
/// matrix takes seconds); the exact reduction only up to 400 DOF.
pub fn references(spec: &RotorSpec, sweep: &Sweep, got: &[Vec<f64>]) -> Result<References> {
    let t0 = std::time::Instant::now();
    let model = FeModel::new(spec);
    let big = model.n_dof() > 400;
    let idx = reference_indices(sweep.speeds_hz.len(), if big { 1 } else { 3 });
    let speeds: Vec<f64> = idx.iter().map(|&i| sweep.speeds_hz[i]).collect();
    let dense: Vec<Vec<f64>> = speeds
        .par_iter()
        .map(|&s| dense_frequencies(&model, sweep, s))
        .collect::<Result<_>>()
        .context("dense reference")?;
    let dense_err = idx
        .iter()
        .zip(&dense)
        .map(|(&i, d)| max_rel(&got[i], d))
        .fold(0.0, f64::max);
    let exact_err = if big {
        None
    } else {
        let full = ReducedRotor::new(&model, Some(usize::MAX))?;
        let exact = solve_reduced(&full, sweep, &speeds)?;
        Some(
            idx.iter()
                .zip(&exact)
                .map(|(&i, e)| max_rel(&got[i], e))
                .fold(0.0, f64::max),
        )
    };
    Ok(References {
        speeds_hz: speeds,
        dense_max_rel_err: dense_err,
        exact_reduction_max_rel_err: exact_err,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
