//! The closed-loop Campbell diagram of the whole rotor on the loop as built, and its crossings
//! with 1×: the critical speeds of the machine.
//!
//! Per speed, the poles of the loop of one controller on the converged whole rotor
//! ([`Designer::poles_with`]), the oscillating ones of the rotor's plane modes (a controller or
//! chain pole is left out), each with the plane mode it lives in and its whirl
//! ([`super::whole_rotor::whirl_of`]). A crossing: between grid speeds `s_0 < s_1`, a pole at
//! `s_0` with `f_0 > s_0` and the pole at `s_1` of the same whirl (the same plane mode when
//! there is one) nearest in frequency with `f_1 ≤ s_1`, `p_0` being in turn the pole at `s_0`
//! nearest to it, at
//! `s = s_0 + (s_1 − s_0) (f_0 − s_0)/((f_0 − s_0) − (f_1 − s_1))`, its damping ratio
//! interpolated likewise. Every crossing is kept (a forward and a backward one a fraction of a
//! hertz apart are two, each with its whirl); the conjugate of a pole is the same pole.
//! *Rigid* is the shape: the pole's plane mode is a rigid-body mode of the FE rotor (its
//! dominant modal participation), not the pole's rank.

use super::acceptance::ClosedLoopCritical;
use super::whole_rotor::{grows, LoopPole, MODE_STEP};
pub use super::whole_verdict::speed_runs;
use super::{Acceptance, CriticalSpeeds, DesignError, Designer, GainTable, SpeedPoint};
use crate::closedloop::analysis::ClosedLoopMode;
use crate::closedloop::modal_plant::ModalRotor;
use crate::fe::FeModel;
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
    /// A rigid-body mode by its shape (None where the shape is not known: the ideal PID + LQ
    /// on the design model).
    pub rigid: Option<bool>,
}

/// The critical speeds of the machine: per controller the crossings of its closed-loop Campbell
/// diagram with 1× on the loop as built, forward and backward, each with its whirl and damping.
#[derive(Clone, Debug, Default, Serialize)]
pub struct MachineCriticals {
    /// The plane modes of the whole rotor the crossings of PID alone and PID + LQG are found on
    /// ([`Designer::crossing_rotor`]).
    pub plane_modes: usize,
    pub pid: Vec<MachineCritical>,
    /// PID + LQ feeds back the design model's full state: its crossings are the design
    /// model's (ideal), their plane mode and shape not known.
    pub lq: Vec<MachineCritical>,
    pub lqg: Vec<MachineCritical>,
    /// The 1× crossings of the rotor-only Campbell diagram (the FE model on its `[[bearing]]`
    /// supports), only for a rotor that has such supports; empty otherwise (a free-free
    /// rotor's crossings are no speeds of the machine).
    pub rotor_only_hz: Vec<f64>,
}

impl MachineCritical {
    /// An ideal crossing of the design model (no plane mode, no shape).
    pub fn of_design_model(c: &ClosedLoopCritical) -> Self {
        Self {
            speed_hz: c.speed_hz,
            damping_ratio: c.damping_ratio,
            frequency_slope: c.frequency_slope,
            whirl: c.whirl,
            mode: None,
            rigid: None,
        }
    }
}

impl MachineCriticals {
    /// One controller's crossings in words: `162.7 Hz (backward, elastic mode 3, ζ 0.009)`.
    pub fn words(list: &[MachineCritical]) -> String {
        if list.is_empty() {
            return "none".into();
        }
        list.iter()
            .map(|c| {
                let mut what = Vec::new();
                if let Some(w) = c.whirl {
                    what.push(w.to_string());
                }
                match (c.rigid, c.mode) {
                    (Some(true), Some(m)) => what.push(format!("rigid mode {m}")),
                    (Some(false), Some(m)) => what.push(format!("elastic mode {m}")),
                    _ => {}
                }
                what.push(format!("ζ {:.3}", c.damping_ratio));
                format!("{:.1} Hz ({})", c.speed_hz, what.join(", "))
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Crossings closer than this are one speed for the LQ targets (a forward and a backward
/// crossing a fraction of a hertz apart are one resonance speed to cut), Hz.
pub const TARGET_MERGE_HZ: f64 = 1.0;

/// The speeds the LQ and the Kalman filter are designed for: the crossings of PID alone's loop
/// whose mode is elastic by its shape (every crossing when no shape is known), those within
/// [`TARGET_MERGE_HZ`] of each other once.
pub fn lq_targets_hz(pid: &[MachineCritical]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for c in pid.iter().filter(|c| c.rigid != Some(true)) {
        if out.last().is_none_or(|l| c.speed_hz - l > TARGET_MERGE_HZ) {
            out.push(c.speed_hz);
        }
    }
    out
}

/// The oscillating rotor poles of one speed, each once (a conjugate pair is one pole).
pub fn rotor_poles(poles: &[LoopPole]) -> Vec<LoopPole> {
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

/// A crossing between two grid speeds with its bracket: `(s_0, f_0 − s_0)` and
/// `(s_1, f_1 − s_1)`.
type Bracketed = (MachineCritical, [(f64, f64); 2]);

/// The crossings of the per-speed poles `points` with their brackets (module doc).
fn bracketed(points: &[Vec<LoopPole>], rigid_modes: usize) -> Vec<Bracketed> {
    let pts: Vec<Vec<LoopPole>> = points.iter().map(|p| rotor_poles(p)).collect();
    let mut out = Vec::new();
    for w in pts.windows(2) {
        let (Some(a), Some(b)) = (w[0].first(), w[1].first()) else {
            continue;
        };
        let (s0, s1) = (a.speed_hz, b.speed_hz);
        for (p0, p1) in brackets(&w[0], &w[1]) {
            let (g0, g1) = (p0.frequency_hz - s0, p1.frequency_hz - s1);
            if g1 > 0.0 {
                continue;
            }
            let t = g0 / (g0 - g1);
            let c = MachineCritical {
                speed_hz: s0 + t * (s1 - s0),
                damping_ratio: p0.damping_ratio + t * (p1.damping_ratio - p0.damping_ratio),
                frequency_slope: (p1.frequency_hz - p0.frequency_hz) / (s1 - s0),
                whirl: p1.whirl,
                mode: p0.mode,
                rigid: p0.mode.map(|m| m <= rigid_modes),
            };
            out.push((c, [(s0, g0), (s1, g1)]));
        }
    }
    out.sort_by(|a, b| a.0.speed_hz.total_cmp(&b.0.speed_hz));
    out
}

/// The pole pairs `(p_0, p_1)` of two neighbouring grid speeds that are one pole followed from
/// `s_0` to `s_1`. Away from rest a pole at `s_1` continues the pole at `s_0` of its whirl and
/// mode nearest in frequency, and only when each is the other's nearest (a label that changes
/// between the grid speeds is not a crossing). At rest (`s_0 = 0`) whirl is not defined: the x
/// and y copies of a mode are one repeated pole whose whirl label is the round-off's, and the
/// pole splits into a forward and a backward branch as the rotor spins. Each pole at `s_1` then
/// continues the pole of its mode at rest nearest in frequency, whatever its label, so both
/// branches are followed.
fn brackets(w0: &[LoopPole], w1: &[LoopPole]) -> Vec<(LoopPole, LoopPole)> {
    let s0 = w0.first().map_or(0.0, |p| p.speed_hz);
    if s0 == 0.0 {
        return w1
            .iter()
            .filter_map(|p1| {
                let p0 = w0
                    .iter()
                    .filter(|q| p1.mode.is_none() || q.mode == p1.mode)
                    .min_by(|x, y| {
                        (x.frequency_hz - p1.frequency_hz)
                            .abs()
                            .total_cmp(&(y.frequency_hz - p1.frequency_hz).abs())
                    })?;
                Some((*p0, *p1))
            })
            .collect();
    }
    w0.iter()
        .filter(|p| p.frequency_hz > s0)
        .filter_map(|p0| {
            let p1 = same_pole(w1, p0, p0.frequency_hz)?;
            // The continuation both ways: a pole at `s_1` that another pole at `s_0` is nearer
            // to is that pole's, not `p0`'s.
            let back = same_pole(w0, &p1, p1.frequency_hz);
            (!back.is_some_and(|q| q != *p0)).then_some((*p0, p1))
        })
        .collect()
}

/// The pole of `poles` that continues `p` (the same whirl, the same plane mode when there is
/// one, else any mode) nearest to `near_hz` in frequency.
fn same_pole(poles: &[LoopPole], p: &LoopPole, near_hz: f64) -> Option<LoopPole> {
    let near = |same_mode: bool| {
        poles
            .iter()
            .filter(|q| q.whirl == p.whirl && (!same_mode || q.mode == p.mode))
            .min_by(|x, y| {
                (x.frequency_hz - near_hz)
                    .abs()
                    .total_cmp(&(y.frequency_hz - near_hz).abs())
            })
            .copied()
    };
    near(true).or_else(|| near(false))
}

/// The poles of `poles` seen at their own frequency: in a loop sampled every `t` a pole's
/// frequency `f` is known only as one of `k/t ± f`; a pole of a plane mode whose frequency at
/// rest (`rotor`) is nearer to another of them than to `f` is that mode seen aliased, above the
/// Nyquist frequency, and is left out (it crosses no 1× below the Nyquist frequency; the
/// unbalance force at 1× does not excite it there). Every pole is kept in a continuous loop.
fn unaliased(poles: Vec<LoopPole>, rotor: &ModalRotor, t: Option<f64>) -> Vec<LoopPole> {
    let Some(t) = t else { return poles };
    let fs = 1.0 / t;
    poles
        .into_iter()
        .filter(|p| {
            let Some(rest) = p.mode.and_then(|m| rotor.omega.get(m - 1)) else {
                return true;
            };
            let rest = rest / (2.0 * std::f64::consts::PI);
            let k = (rest / fs).round();
            let f = p.frequency_hz;
            let alias = (rest - (k * fs - f)).abs().min((rest - (k * fs + f)).abs());
            k == 0.0 || (rest - f).abs() <= alias
        })
        .collect()
}

/// The crossings of the per-speed poles `points` (module doc); `rigid_modes` is the number of
/// rigid plane modes of the rotor.
pub fn machine_crossings(points: &[Vec<LoopPole>], rigid_modes: usize) -> Vec<MachineCritical> {
    bracketed(points, rigid_modes)
        .into_iter()
        .map(|b| b.0)
        .collect()
}

/// A pole this damped or more at its crossing has no resonance peak (`|1/(1 − r² + 2jζr)|`
/// peaks only for `ζ < 1/√2`): its crossing is no critical speed (a lag pole of the chain or
/// the controller that the rotor's energy measure names by a plane mode is such a pole).
pub const NO_PEAK_DAMPING: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Regula falsi steps that refine a crossing between its grid speeds.
pub const REFINE_STEPS: usize = 6;
/// A refined crossing is within this of `f = Ω`, Hz.
pub const REFINE_TOLERANCE_HZ: f64 = 1e-4;

/// The crossing `b` refined by regula falsi on `g(Ω) = f(Ω) − Ω` of its pole, the poles at a
/// speed from `poles_at`: the speed where the pole's damped frequency equals the speed to
/// [`REFINE_TOLERANCE_HZ`] (or the last estimate after [`REFINE_STEPS`]), with its damping
/// there and the slope of the last bracket.
fn refine(
    b: Bracketed,
    poles_at: &dyn Fn(f64) -> Result<Vec<LoopPole>, DesignError>,
) -> Result<MachineCritical, DesignError> {
    let (mut c, [(mut s0, mut g0), (mut s1, mut g1)]) = b;
    let pattern = LoopPole {
        speed_hz: c.speed_hz,
        frequency_hz: c.speed_hz,
        damping_ratio: c.damping_ratio,
        growth_per_s: 0.0,
        radius: None,
        round_off: 0.0,
        mode: c.mode,
        whirl: c.whirl,
    };
    for _ in 0..REFINE_STEPS {
        let s = s0 + (s1 - s0) * g0 / (g0 - g1);
        let poles = rotor_poles(&poles_at(s)?);
        let Some(q) = same_pole(&poles, &pattern, s) else {
            break;
        };
        let g = q.frequency_hz - s;
        c.speed_hz = s;
        c.damping_ratio = q.damping_ratio;
        if g.abs() <= REFINE_TOLERANCE_HZ {
            break;
        }
        if g > 0.0 {
            (s0, g0) = (s, g);
        } else {
            (s1, g1) = (s, g);
        }
        c.frequency_slope = 1.0 + (g1 - g0) / (s1 - s0);
    }
    Ok(c)
}

/// Two brackets whose refinements reach one pole (the same mode and whirl, within the
/// refinement's tolerance in speed and [`SAME_POLE_DAMPING`] in damping) are one crossing:
/// from rest, each branch of a repeated pole is bracketed once per pole at rest, and the
/// refinement follows each bracket to the pole nearest the crossing.
fn one_per_pole(list: Vec<MachineCritical>) -> Vec<MachineCritical> {
    let mut out: Vec<MachineCritical> = Vec::with_capacity(list.len());
    for c in list {
        let same = out.iter().any(|k| {
            k.whirl == c.whirl
                && k.mode == c.mode
                && (k.speed_hz - c.speed_hz).abs() <= 10.0 * REFINE_TOLERANCE_HZ
                && (k.damping_ratio - c.damping_ratio).abs() <= SAME_POLE_DAMPING
        });
        if !same {
            out.push(c);
        }
    }
    out
}

/// Damping ratios of two refined crossings of one pole agree to this.
pub const SAME_POLE_DAMPING: f64 = 1e-5;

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

impl Designer<'_> {
    /// The whole rotor the crossings are found on: the FE rotor in every plane mode below twice
    /// the cut-off of the whole-rotor verdicts ([`Designer::whole_rotor_cutoff_hz`]; at least
    /// the design model's modes and [`MODE_STEP`] more), the cut-off at least
    /// three times `top_hz`, so every mode that crosses 1× below it is kept with the modes
    /// above that load it statically.
    pub fn crossing_rotor(&self, model: &FeModel, top_hz: f64) -> Result<ModalRotor, DesignError> {
        let cutoff = self.whole_rotor_cutoff_hz(top_hz);
        let limit = super::whole_rotor::MAX_PLANE_MODES.min(2 * model.n_nodes());
        let zeta = self.spec.erom.damping_ratio;
        let mut count = (2 + self.elastic.len() + MODE_STEP).min(limit);
        let mut rotor = ModalRotor::new(model, count, zeta)?;
        while rotor.top_hz() < 2.0 * cutoff && count < limit {
            count = (count + MODE_STEP).min(limit);
            rotor = ModalRotor::new(model, count, zeta)?;
        }
        Ok(rotor)
    }

    /// The crossings with 1× of the loop of `controller(speed)` on `rotor` over `speeds_hz`,
    /// each refined between its grid speeds (module doc); a crossing with no resonance peak
    /// ([`NO_PEAK_DAMPING`]) is left out.
    pub fn criticals_on(
        &self,
        rotor: &ModalRotor,
        speeds_hz: &[f64],
        controller: &(dyn Fn(f64) -> Result<StateSpace, DesignError> + Sync),
    ) -> Result<Vec<MachineCritical>, DesignError> {
        let points = self.seen_poles(rotor, speeds_hz, controller)?;
        self.criticals_of(rotor, &points, controller)
    }

    /// The poles of the loop of `controller(speed)` on `rotor` at each of `speeds_hz` as the
    /// loop sees them (a plane mode seen aliased above the Nyquist frequency left out).
    pub fn seen_poles(
        &self,
        rotor: &ModalRotor,
        speeds_hz: &[f64],
        controller: &(dyn Fn(f64) -> Result<StateSpace, DesignError> + Sync),
    ) -> Result<Vec<Vec<LoopPole>>, DesignError> {
        let t = self.sampled_loop_of_file()?.map(|l| l.sample_time_s);
        Ok(self
            .whole_rotor_poles(rotor, speeds_hz, controller)?
            .into_iter()
            .map(|p| unaliased(p, rotor, t))
            .collect())
    }

    /// [`Designer::criticals_on`] from the poles `points` of [`Designer::seen_poles`] on the
    /// speeds of their points.
    pub fn criticals_of(
        &self,
        rotor: &ModalRotor,
        points: &[Vec<LoopPole>],
        controller: &(dyn Fn(f64) -> Result<StateSpace, DesignError> + Sync),
    ) -> Result<Vec<MachineCritical>, DesignError> {
        let t = self.sampled_loop_of_file()?.map(|l| l.sample_time_s);
        let seen = |p: Vec<LoopPole>| unaliased(p, rotor, t);
        let at = |s: f64| Ok(seen(self.poles_with(Some(rotor), s, &controller(s)?)?));
        let mut out = bracketed(points, rotor.rigid)
            .into_iter()
            .map(|b| refine(b, &at))
            .collect::<Result<Vec<_>, _>>()?;
        out.retain(|c| c.damping_ratio < NO_PEAK_DAMPING);
        out.sort_by(|a, b| a.speed_hz.total_cmp(&b.speed_hz));
        Ok(one_per_pole(out))
    }

    /// The crossings of PID alone (as the DSP runs it) on the whole rotor `model` over
    /// `speeds_hz`, and the rotor they were found on.
    pub fn pid_criticals(
        &self,
        model: &FeModel,
        speeds_hz: &[f64],
    ) -> Result<(Vec<MachineCritical>, ModalRotor), DesignError> {
        let top = speeds_hz.iter().copied().fold(0.0, f64::max);
        let rotor = self.crossing_rotor(model, top)?;
        let pid = self.pid_as_run()?;
        let list = self.criticals_on(&rotor, speeds_hz, &|_| Ok(pid.clone()))?;
        Ok((list, rotor))
    }

    /// The critical speeds of the machine per controller: PID alone's from `crit` (the LQ
    /// targets were chosen from them), PID + LQG's on the same whole rotor and grid with the
    /// DSP's gains `dsp`, PID + LQ's the design model's (`acceptance`, ideal). Without a whole
    /// rotor in `crit` (speeds given) every list is the design model's.
    pub(super) fn machine_criticals(
        &self,
        crit: &CriticalSpeeds,
        acceptance: &Acceptance,
        dsp: &GainTable,
    ) -> Result<MachineCriticals, DesignError> {
        let ideal = |i: usize| -> Vec<MachineCritical> {
            acceptance.closed_loop_critical_speeds[i]
                .iter()
                .map(MachineCritical::of_design_model)
                .collect()
        };
        let Some(rotor) = crit.rotor.as_ref() else {
            return Ok(MachineCriticals {
                plane_modes: 0,
                pid: ideal(0),
                lq: ideal(1),
                lqg: ideal(2),
                rotor_only_hz: Vec::new(),
            });
        };
        let lqg = self.criticals_on(rotor, &crit.grid_hz, &|s| self.lqg_from_table(s, dsp))?;
        Ok(MachineCriticals {
            plane_modes: rotor.len(),
            pid: crit.machine.clone(),
            lq: ideal(1),
            lqg,
            rotor_only_hz: Vec::new(),
        })
    }
}
