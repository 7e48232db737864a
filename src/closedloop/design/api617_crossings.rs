//! The API 617 separation check at the critical speeds of the machine: per controller, one row
//! at each of its closed-loop crossings with 1× ([`MachineCriticals`]), forward and backward
//! (a forward and a backward crossing a fraction of a hertz apart are two rows, each with its
//! whirl), for any controller kind of the rotor file.
//!
//! The amplification factor of a row is the API 617 unbalance response's (`api617.rs`: the
//! test unbalance rotating forward, in phase and in anti-phase) when that response has a peak
//! at a forward crossing (the forward unbalance excites forward whirl): a peak of the same
//! controller within the crossing's half-power band, `|N_peak − N_c| ≤ b N_c` with
//! `b = ζ` clamped to [`MIN_BAND`, `MAX_BAND`] (a lightly damped mode's half-power points lie
//! at `N_c (1 ± ζ)`), the nearest one. A crossing the forward unbalance does not excite (a
//! backward one, or one whose peak another hides) gets the single mode's `AF = 1/(2ζ)`
//! (`N_c/(N_2 − N_1)` with `N_2 − N_1 = 2ζ N_c`), stated as such. A crossing with `ζ ≤ 0`
//! (the loop unstable there: its response is no steady state) has none, and the separation
//! check then requires the standard's largest margin ([`crate::standards::separation`]).

use super::api617::UnbalancePeak;
use super::whole_campbell::{MachineCritical, MachineCriticals};
use crate::input::OperatingRange;
use crate::modal::Whirl;
use crate::standards::{separation, ResponsePeak, SeparationCheck};
use serde::Serialize;

/// The narrowest band (relative to the crossing speed) a response peak is matched in.
pub const MIN_BAND: f64 = 0.02;
/// The widest: beyond it a heavily damped mode's peak is no longer near its crossing.
pub const MAX_BAND: f64 = 0.2;

/// Where a row's amplification factor comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AmplificationSource {
    /// The API 617 unbalance response's peak at the crossing.
    Response,
    /// `1/(2ζ)` of the crossing's pole (the unbalance response has no peak there).
    Damping,
    /// None: the pole is not damped at the crossing.
    None,
}

/// One API 617 row at a closed-loop crossing.
#[derive(Clone, Debug, Serialize)]
pub struct CrossingCheck {
    #[serde(flatten)]
    pub crossing: MachineCritical,
    pub amplification_source: AmplificationSource,
    /// The separation check at the crossing speed with that amplification factor.
    pub check: SeparationCheck,
    /// The response peak matched (speed, Hz), when there is one.
    pub response_peak_hz: Option<f64>,
}

/// The rows of every controller: PID alone, PID + LQ (ideal, design model), PID + LQG.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Api617Crossings {
    pub pid: Vec<CrossingCheck>,
    pub lq: Vec<CrossingCheck>,
    pub lqg: Vec<CrossingCheck>,
}

/// The row of crossing `c` given its controller's response peaks `peaks` (module doc).
pub fn crossing_check(
    c: &MachineCritical,
    peaks: &[UnbalancePeak],
    range: Option<&OperatingRange>,
) -> CrossingCheck {
    let band = c.damping_ratio.clamp(MIN_BAND, MAX_BAND) * c.speed_hz;
    let excited = c.whirl != Some(Whirl::Backward) && c.damping_ratio > 0.0;
    let matched = peaks
        .iter()
        .filter(|_| excited)
        .filter(|p| p.check.amplification_factor.is_some())
        .filter(|p| (p.check.speed_hz - c.speed_hz).abs() <= band)
        .min_by(|a, b| {
            (a.check.speed_hz - c.speed_hz)
                .abs()
                .total_cmp(&(b.check.speed_hz - c.speed_hz).abs())
        });
    let (af, source) = match matched {
        Some(p) => (p.check.amplification_factor, AmplificationSource::Response),
        None if c.damping_ratio > 0.0 => {
            (Some(0.5 / c.damping_ratio), AmplificationSource::Damping)
        }
        None => (None, AmplificationSource::None),
    };
    let peak = ResponsePeak {
        speed_hz: c.speed_hz,
        amplitude: matched.map_or(0.0, |p| p.amplitude_m),
        amplification_factor: af,
        half_power_hz: None,
    };
    CrossingCheck {
        crossing: *c,
        amplification_source: source,
        check: separation(&peak, range),
        response_peak_hz: matched.map(|p| p.check.speed_hz),
    }
}

impl Api617Crossings {
    /// The rows of every controller's crossings `critical` with its response peaks
    /// `[pid, lq, lqg]`.
    pub fn of(
        critical: &MachineCriticals,
        peaks: [&[UnbalancePeak]; 3],
        range: Option<&OperatingRange>,
    ) -> Self {
        let rows = |list: &[MachineCritical], p: &[UnbalancePeak]| {
            list.iter().map(|c| crossing_check(c, p, range)).collect()
        };
        Self {
            pid: rows(&critical.pid, peaks[0]),
            lq: rows(&critical.lq, peaks[1]),
            lqg: rows(&critical.lqg, peaks[2]),
        }
    }
}
