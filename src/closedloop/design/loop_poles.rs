//! The poles of a closed loop of the whole-rotor verdicts (`whole_rotor.rs`), each with the
//! eigen-solver's round-off bound (`round_off.rs`) and, on a rotor of plane modes, the mode and
//! whirl its eigenvector names; and the same poles from the eigenvalues alone where no
//! eigenvector can change what the caller asks:
//!
//! - [`poles`]: every eigenvalue with its eigenvector (mode, whirl) and its own bound;
//! - [`judged_poles`]: for a caller that asks only which poles grow ([`grows`]): the eigenvalues
//!   alone when none is beyond the stability boundary by more than half the smallest bound any
//!   eigenvalue has (a growing pole is beyond it by more than its own bound, `κ_k ≥ 1` times
//!   that smallest one; the half covers the round-off of `κ_k` itself), else [`poles`];
//! - [`eigenvalue_poles`]: the eigenvalues alone (frequency, damping, growth), for a caller that
//!   asks nothing else (the convergence in modes).
//!
//! The eigenvalues are the same bits in all three ([`eigenvalues_with_floor`]).

use super::round_off::{eigen_with_bounds, eigenvalues_with_floor};
#[cfg(doc)]
use super::whole_rotor::{grows, marginal};
use super::whole_rotor::{whirl_of, LoopPole};
use super::DesignError;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// Per plane mode the indices of its states (x, y, ẋ, ẏ) in the loop, and `ω_r`.
pub(super) type Modes<'a> = Option<(&'a [[usize; 4]], &'a [f64])>;

/// A way to solve a loop for its poles: [`poles`], [`judged_poles`] or [`eigenvalue_poles`].
pub(super) type Solve =
    fn(&Mat<f64>, Option<f64>, f64, Modes) -> Result<Vec<LoopPole>, DesignError>;

/// The poles of a loop `a` (sample time `t` for a sampled one), each named by its dominant
/// plane mode when `modes` (state indices and `ω_r`) are given.
pub(super) fn poles(
    a: &Mat<f64>,
    t: Option<f64>,
    speed_hz: f64,
    modes: Modes,
) -> Result<Vec<LoopPole>, DesignError> {
    let (ev, v, bound) = eigen_with_bounds(a.as_ref()).map_err(eigen_error)?;
    let mut out = Vec::with_capacity(ev.len());
    for (k, z) in ev.iter().enumerate() {
        let mut p = pole_of(*z, t, speed_hz, bound[k]);
        p.mode = modes.and_then(|(idx, w)| dominant(&v, k, idx, w));
        let s_im = if t.is_some() { z.im.atan2(z.re) } else { z.im };
        p.whirl = modes
            .filter(|_| p.mode.is_some() && s_im != 0.0)
            .and_then(|(idx, _)| whirl_of(&v, k, idx, s_im > 0.0));
        out.push(p);
    }
    Ok(out)
}

/// The poles of loop `a` for a caller that asks only [`grows`] of them (module doc): without
/// eigenvectors (no mode, no whirl) when no eigenvalue is beyond the stability boundary by
/// more than half the smallest round-off bound (each then carries that bound, so none grows,
/// and [`marginal`] is not to be asked of them), else [`poles`] without modes.
pub(super) fn judged_poles(
    a: &Mat<f64>,
    t: Option<f64>,
    speed_hz: f64,
    _modes: Modes,
) -> Result<Vec<LoopPole>, DesignError> {
    let cheap = eigenvalue_poles(a, t, speed_hz, None)?;
    let excess = |p: &LoopPole| p.radius.map_or(p.growth_per_s, |r| r - 1.0);
    if cheap.iter().all(|p| excess(p) <= 0.5 * p.round_off) {
        Ok(cheap)
    } else {
        poles(a, t, speed_hz, None)
    }
}

/// The poles of loop `a` from its eigenvalues alone (no mode, no whirl; each carries the
/// smallest round-off bound, module doc): their frequency, damping and growth only.
pub(super) fn eigenvalue_poles(
    a: &Mat<f64>,
    t: Option<f64>,
    speed_hz: f64,
    _modes: Modes,
) -> Result<Vec<LoopPole>, DesignError> {
    let (ev, floor) = eigenvalues_with_floor(a.as_ref()).map_err(eigen_error)?;
    Ok(ev.iter().map(|z| pole_of(*z, t, speed_hz, floor)).collect())
}

fn eigen_error(source: crate::linalg::error::LinalgError) -> DesignError {
    DesignError::Eigen {
        of: "the whole-rotor loop",
        source,
    }
}

/// The pole of eigenvalue `z` (`s = ln z / T` when sampled every `t`) with round-off bound
/// `bound`, not yet named by a mode.
fn pole_of(z: c64, t: Option<f64>, speed_hz: f64, bound: f64) -> LoopPole {
    let s = match t {
        Some(t) => c64::new(z.norm().ln() / t, z.im.atan2(z.re) / t),
        None => z,
    };
    LoopPole {
        speed_hz,
        frequency_hz: s.im.abs() / (2.0 * PI),
        damping_ratio: if s.norm() > 0.0 {
            -s.re / s.norm()
        } else {
            0.0
        },
        growth_per_s: s.re,
        radius: t.map(|_| z.norm()),
        round_off: bound,
        mode: None,
        whirl: None,
    }
}

/// The plane mode with the largest energy share of eigenvector `k` (None if the plant states
/// carry under 1e-6 of the eigenvector's norm: a controller or chain pole).
fn dominant(v: &Mat<c64>, k: usize, idx: &[[usize; 4]], w: &[f64]) -> Option<usize> {
    let mut best = (0.0, None);
    let mut total_plant = 0.0;
    for (r, st) in idx.iter().enumerate() {
        let e = w[r] * w[r] * (v[(st[0], k)].norm_sqr() + v[(st[1], k)].norm_sqr())
            + v[(st[2], k)].norm_sqr()
            + v[(st[3], k)].norm_sqr();
        let raw: f64 = st.iter().map(|&i| v[(i, k)].norm_sqr()).sum();
        total_plant += raw;
        if e > best.0 {
            best = (e, Some(r + 1));
        }
    }
    (total_plant > 1e-12).then_some(best.1).flatten()
}

#[cfg(test)]
mod tests {
    use super::super::whole_rotor::grows;
    use super::{eigenvalue_poles, judged_poles, poles};
    use faer::linalg::solvers::DenseSolveCore;
    use faer::Mat;

    /// `S · blockdiag(r_k R(θ_k)) · S⁻¹` of order 8 for a fixed well-conditioned `S`: four
    /// sampled pairs of radii `radii`.
    fn loop_of(radii: [f64; 4]) -> Mat<f64> {
        let d = Mat::from_fn(8, 8, |i, j| {
            let (b, th) = (i / 2, 0.3 + 0.5 * (i / 2) as f64);
            if j / 2 != b {
                return 0.0;
            }
            let r = radii[b];
            match (i % 2, j % 2) {
                (0, 0) | (1, 1) => r * th.cos(),
                (0, 1) => -r * th.sin(),
                _ => r * th.sin(),
            }
        });
        let s = Mat::from_fn(8, 8, |i, j| {
            f64::from(u8::from(i == j)) + 0.25 * (((5 * i + 3 * j) % 7) as f64 / 7.0 - 0.4)
        });
        &s * &d * s.partial_piv_lu().inverse()
    }

    /// On a stable loop (`|z|` 0.5-0.99) the eigenvalues alone answer: no pole grows, and
    /// every pole's frequency, damping and `|z|` are the full solve's bit for bit. On a loop
    /// with one pair at `|z| = 1 + 1e-6` (far beyond its round-off bound, about 1e-14) and one
    /// on `|z| = 1` (marginal), `judged_poles` falls back to the full solve: the same poles
    /// grow, with the same bounds.
    #[test]
    fn judged_poles_answer_grows_as_the_full_solve() {
        let t = Some(1e-4);
        let bits = |p: &super::LoopPole| {
            (
                p.frequency_hz.to_bits(),
                p.damping_ratio.to_bits(),
                p.radius.map(f64::to_bits),
            )
        };
        let stable = loop_of([0.5, 0.9, 0.95, 0.99]);
        let full = poles(&stable, t, 10.0, None).unwrap();
        for cheap in [
            judged_poles(&stable, t, 10.0, None).unwrap(),
            eigenvalue_poles(&stable, t, 10.0, None).unwrap(),
        ] {
            assert_eq!(cheap.len(), full.len());
            assert!(!cheap.iter().any(grows) && !full.iter().any(grows));
            for (a, b) in cheap.iter().zip(&full) {
                assert_eq!(bits(a), bits(b));
                assert!(
                    a.round_off > 0.0 && a.round_off <= b.round_off,
                    "{a:?} {b:?}"
                );
            }
        }
        let growing = loop_of([0.5, 1.0 + 1e-6, 1.0, 0.9]);
        let full = poles(&growing, t, 10.0, None).unwrap();
        let judged = judged_poles(&growing, t, 10.0, None).unwrap();
        assert_eq!(full.iter().filter(|p| grows(p)).count(), 2);
        for (a, b) in judged.iter().zip(&full) {
            assert_eq!(bits(a), bits(b));
            assert_eq!(a.round_off.to_bits(), b.round_off.to_bits());
            assert_eq!(grows(a), grows(b));
        }
    }
}
