//! The stability of PID + LQG judged on the loop as built, against the same loop with the
//! full-state LQ: the realisable controller must leave the loop as quick to settle as the ideal
//! one does ("as good as the full-state one").
//!
//! The decay of a loop at one speed is the slowest decay rate of its modes, 1/s:
//!
//! ```text
//! sampled (the DSP's loop, `super::sampled_loop`):  d = −ln ρ(M) / T
//! continuous (the design model, the chain's Padé):   d = −max Re λ(A_cl)
//! ```
//!
//! PID + LQG passes when its loop is stable at every judged speed (`d > 0`) and its slowest
//! decay over them is at least `(1 − DECAY_TOLERANCE)` times that of PID + LQ on the same
//! loop model (full state fed back, no filter): `min_i d_LQG,i ≥ (1 − τ) min_i d_LQ,i`. With
//! the filter's prescribed degree of stability set to that LQ decay
//! ([`super::lqg::Estimator::min_decay_per_s`]) the separation principle makes the two equal
//! wherever the filter's model is the loop's; the check measures what the signal chain, the
//! hold and the speed changes leave of it.

use super::analysis::closed_loop_modes;
use super::lq::lqg_closed;
use super::lqg::{kalman_filter, Estimator, LqgCase, LqgError};

/// The part of the full-state loop's decay PID + LQG may lose, as a fraction (10 %: the
/// difference between two designs that settle alike, well above the eigenvalue round-off).
pub const DECAY_TOLERANCE: f64 = 0.1;

/// The stability verdict of one filter on the loop as built (module doc).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LoopCheck {
    /// `"sampled"` or `"continuous"`.
    pub loop_model: &'static str,
    pub speeds_hz: Vec<f64>,
    /// Sampled: the sample time, s.
    pub sample_time_s: Option<f64>,
    /// Slowest decay of PID + LQG at each speed, 1/s (negative: unstable).
    pub decay_per_s: Vec<f64>,
    /// Slowest decay of PID + LQ on the same loop model at each speed, 1/s.
    pub full_state_decay_per_s: Vec<f64>,
    /// The decay asked of PID + LQG: `(1 − τ)` × the slowest full-state decay, 1/s.
    pub required_decay_per_s: f64,
    pub stable: bool,
    /// The same filter on the whole rotor as built, when the search judged it there
    /// ([`WholeRotorCheck`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub whole_rotor: Option<WholeRotorCheck>,
}

/// A candidate filter's PID + LQG closed around the whole rotor as built at the judged speeds:
/// stable when no pole grows beyond its round-off bound.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WholeRotorCheck {
    /// Plane modes of the whole-rotor model.
    pub plane_modes: usize,
    pub speeds_hz: Vec<f64>,
    /// Per speed, the least damping ratio of a growing pole (None: none grows there).
    pub least_growing_damping: Vec<Option<f64>>,
    pub stable: bool,
}

impl WholeRotorCheck {
    /// The check from the least growing damping ratio at each of `speeds_hz` (a NaN counts
    /// as unstable).
    pub fn new(
        plane_modes: usize,
        speeds_hz: Vec<f64>,
        least_growing_damping: Vec<Option<f64>>,
    ) -> Self {
        let stable = least_growing_damping.iter().all(Option::is_none);
        Self {
            plane_modes,
            speeds_hz,
            least_growing_damping,
            stable,
        }
    }

    /// The least damping ratio of a growing pole over the speeds (0 when none grows; NaN as
    /// −∞).
    pub fn worst_damping(&self) -> f64 {
        self.least_growing_damping
            .iter()
            .flatten()
            .map(|&z| if z.is_nan() { f64::NEG_INFINITY } else { z })
            .fold(0.0, f64::min)
    }
}

impl LoopCheck {
    /// The verdict from the decays of PID + LQG and PID + LQ at `speeds_hz`.
    pub fn new(
        loop_model: &'static str,
        speeds_hz: Vec<f64>,
        sample_time_s: Option<f64>,
        decay_per_s: Vec<f64>,
        full_state_decay_per_s: Vec<f64>,
    ) -> Self {
        let required = (1.0 - DECAY_TOLERANCE) * slowest(&full_state_decay_per_s);
        let stable = decay_per_s.iter().all(|d| *d > 0.0) && slowest(&decay_per_s) >= required;
        Self {
            loop_model,
            speeds_hz,
            sample_time_s,
            decay_per_s,
            full_state_decay_per_s,
            required_decay_per_s: required,
            stable,
            whole_rotor: None,
        }
    }

    /// This verdict with the whole rotor's beside it.
    pub fn with_whole_rotor(mut self, w: WholeRotorCheck) -> Self {
        self.whole_rotor = Some(w);
        self
    }

    /// True when the filter passes on the design model and, when judged there, on the whole
    /// rotor.
    pub fn accepted(&self) -> bool {
        self.stable && self.whole_rotor.as_ref().is_none_or(|w| w.stable)
    }

    /// How close a rejected filter comes, larger is better: the least damping ratio of a
    /// growing pole on the whole rotor (0 when it is stable there and only the design model's
    /// decay fails; −∞ when not judged on the whole rotor).
    pub fn rejected_rank(&self) -> f64 {
        self.whole_rotor
            .as_ref()
            .map_or(f64::NEG_INFINITY, WholeRotorCheck::worst_damping)
    }

    /// The sampled verdict from the spectral radii of PID + LQG and PID + LQ, sample time `t`.
    pub fn sampled(speeds_hz: Vec<f64>, rho: &[f64], rho_full_state: &[f64], t: f64) -> Self {
        let d = |r: &[f64]| r.iter().map(|p| -p.ln() / t).collect();
        Self::new("sampled", speeds_hz, Some(t), d(rho), d(rho_full_state))
    }

    /// The slowest decay of PID + LQG over the speeds, 1/s.
    pub fn worst_decay_per_s(&self) -> f64 {
        slowest(&self.decay_per_s)
    }
}

/// The smallest value (NaN counts as the smallest: an eigenvalue failure is never stable).
pub fn slowest(d: &[f64]) -> f64 {
    d.iter().copied().fold(f64::INFINITY, |a, b| {
        if b.is_nan() {
            f64::NEG_INFINITY
        } else {
            a.min(b)
        }
    })
}

/// Slowest decay of PID + LQ at each case (its augmented system and LQ gain), 1/s.
pub fn full_state_decays(cases: &[LqgCase]) -> Result<Vec<f64>, LqgError> {
    cases
        .iter()
        .map(|c| {
            let a = c.augmented.closed(None) - &c.augmented.b_u * c.k;
            Ok(-closed_loop_modes(&a)?.1)
        })
        .collect()
}

/// The continuous check of the module doc on the cases themselves (each speed's augmented
/// system, its LQ gain, the filter of `est` designed there).
pub fn continuous_check(cases: &[LqgCase], est: &Estimator) -> Result<LoopCheck, LqgError> {
    continuous_check_against(cases, est, full_state_decays(cases)?)
}

/// [`continuous_check`] with the full-state decays of `cases` already known (they do not depend
/// on the filter: a search computes them once).
pub fn continuous_check_against(
    cases: &[LqgCase],
    est: &Estimator,
    full_state_decay_per_s: Vec<f64>,
) -> Result<LoopCheck, LqgError> {
    let mut decay = Vec::with_capacity(cases.len());
    for c in cases {
        let kal = kalman_filter(c.augmented, est)?;
        let cl = lqg_closed(c.augmented, c.augmented, c.k, &kal.l)?;
        decay.push(-closed_loop_modes(&cl.a().to_owned())?.1);
    }
    Ok(LoopCheck::new(
        "continuous",
        cases.iter().map(|c| c.speed_hz).collect(),
        None,
        decay,
        full_state_decay_per_s,
    ))
}
