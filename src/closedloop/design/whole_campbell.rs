//! The closed-loop Campbell diagram of the whole rotor on the loop as built, and its crossings
//! with 1×: the critical speeds of the machine.
//!
//! Per speed, the poles of the loop of one controller on the converged whole rotor
//! ([`Designer::poles_with`]), the oscillating ones of the rotor's plane modes (a controller or
//! chain pole is left out), each with the plane mode it lives in and its whirl
//! ([`super::whole_rotor::whirl_of`]). A crossing: between grid speeds `s_0 < s_1`, a pole at
//! `s_0` with `f_0 > s_0` and the pole at `s_1` of the same whirl (the same plane mode when
//! there is one) nearest in frequency with `f_1 ≤ s_1`, at
//! `s = s_0 + (s_1 − s_0) (f_0 − s_0)/((f_0 − s_0) − (f_1 − s_1))`, its damping ratio
//! interpolated likewise. Every crossing is kept (a forward and a backward one a fraction of a
//! hertz apart are two, each with its whirl); the conjugate of a pole is the same pole.
//! *Rigid* is the shape: the pole's plane mode is a rigid-body mode of the FE rotor (its
//! dominant modal participation), not the pole's rank.

use super::whole_rotor::{grows, LoopPole};
use super::{DesignError, Designer, SpeedPoint};
use crate::closedloop::analysis::ClosedLoopMode;
use crate::closedloop::modal_plant::ModalRotor;
use crate::modal::Whirl;
use crate::statespace::StateSpace;
use serde::Serialize;

/// A crossing of the whole rotor's closed-loop Campbell diagram with 1×.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MachineCritical {
    pub speed_hz: f64,
    pub damping_ratio: f64,
    /// `df/dΩ` of the mode there (Hz/Hz).
    pub frequency_slope: f64,
    /// Only forward modes are excited by unbalance.
    pub whirl: Option<Whirl>,
    /// The plane mode (1 = lowest, rigid modes first) the pole lives in.
    pub mode: Option<usize>,
    /// A rigid-body mode by its shape.
    pub rigid: bool,
}

/// The oscillating rotor poles of one speed, each once (a conjugate pair is one pole).
fn rotor_poles(poles: &[LoopPole]) -> Vec<LoopPole> {
    let mut out: Vec<LoopPole> = Vec::new();
    for p in poles
        .iter()
        .filter(|p| p.mode.is_some() && p.frequency_hz > 0.0)
    {
        let same = |q: &LoopPole| {
            q.mode == p.mode
                && q.whirl == p.whirl
                && (q.frequency_hz - p.frequency_hz).abs() <= 1e-9 * p.frequency_hz
                && (q.damping_ratio - p.damping_ratio).abs() <= 1e-9
        };
        if !out.iter().any(same) {
            out.push(*p);
        }
    }
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// The crossings of the per-speed poles `points` (module doc); `rigid_modes` is the number of
/// rigid plane modes of the rotor.
pub fn machine_crossings(points: &[Vec<LoopPole>], rigid_modes: usize) -> Vec<MachineCritical> {
    let pts: Vec<Vec<LoopPole>> = points.iter().map(|p| rotor_poles(p)).collect();
    let mut out = Vec::new();
    for w in pts.windows(2) {
        let (Some(a), Some(b)) = (w[0].first(), w[1].first()) else {
            continue;
        };
        let (s0, s1) = (a.speed_hz, b.speed_hz);
        for p0 in w[0].iter().filter(|p| p.frequency_hz > s0) {
            let near = |same_mode: bool| {
                w[1].iter()
                    .filter(|q| q.whirl == p0.whirl && (!same_mode || q.mode == p0.mode))
                    .min_by(|x, y| {
                        (x.frequency_hz - p0.frequency_hz)
                            .abs()
                            .total_cmp(&(y.frequency_hz - p0.frequency_hz).abs())
                    })
            };
            let Some(p1) = near(true).or_else(|| near(false)) else {
                continue;
            };
            let (g0, g1) = (p0.frequency_hz - s0, p1.frequency_hz - s1);
            if g1 > 0.0 {
                continue;
            }
            let t = g0 / (g0 - g1);
            out.push(MachineCritical {
                speed_hz: s0 + t * (s1 - s0),
                damping_ratio: p0.damping_ratio + t * (p1.damping_ratio - p0.damping_ratio),
                frequency_slope: (p1.frequency_hz - p0.frequency_hz) / (s1 - s0),
                whirl: p0.whirl,
                mode: p0.mode,
                rigid: p0.mode.is_some_and(|m| m <= rigid_modes),
            });
        }
    }
    out.sort_by(|a, b| a.speed_hz.total_cmp(&b.speed_hz));
    out
}

/// The oscillating rotor poles of one speed as a closed-loop Campbell point (stability from
/// every pole of the loop, the controller's and the chain's included).
pub fn campbell_point(speed_hz: f64, poles: &[LoopPole]) -> SpeedPoint {
    let max_real = poles
        .iter()
        .map(|p| p.growth_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    SpeedPoint {
        speed_hz,
        modes: rotor_poles(poles)
            .iter()
            .map(|p| ClosedLoopMode {
                frequency_hz: p.frequency_hz,
                damping_ratio: p.damping_ratio,
            })
            .collect(),
        max_real,
        stable: !poles.is_empty() && !poles.iter().any(grows),
    }
}

impl Designer<'_> {
    /// The poles of the loop of `controller(speed)` on `rotor` at each of `speeds_hz`.
    pub fn whole_rotor_poles(
        &self,
        rotor: &ModalRotor,
        speeds_hz: &[f64],
        controller: &(dyn Fn(f64) -> Result<StateSpace, DesignError> + Sync),
    ) -> Result<Vec<Vec<LoopPole>>, DesignError> {
        use rayon::prelude::*;
        speeds_hz
            .par_iter()
            .map(|&s| self.poles_with(Some(rotor), s, &controller(s)?))
            .collect()
    }
}
