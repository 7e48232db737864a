//! The closed-loop Campbell diagram of the whole rotor on the loop as built, and its crossings
//! with 1×: the critical speeds of the machine.
//!
//! Per speed, the poles of the loop of one controller on the converged whole rotor
//! ([`Designer::poles_with`]), the oscillating ones of the rotor's plane modes (a controller or
//! chain pole is left out), each with the plane mode it lives in and its whirl
//! ([`super::whole_rotor::whirl_of`]). The poles of neighbouring grid speeds are paired
//! one-to-one, nearest in the complex plane first, of the same whirl (`follow.rs`), so each pole is followed once and crosses 1× once per interval at
//! most. A crossing: between grid speeds `s_0 < s_1`, a pole at `s_0` with `f_0 > s_0`
//! followed into a pole with `f_1 ≤ s_1`, at
//! `s = s_0 + (s_1 − s_0) (f_0 − s_0)/((f_0 − s_0) − (f_1 − s_1))`, its damping ratio
//! interpolated likewise, then refined on the loop itself (Illinois regula falsi, the pole
//! followed along the bracket's line in the complex plane). Every crossing is kept (a forward
//! and a backward one a fraction of a hertz apart are two, each with its whirl); the conjugate
//! of a pole is the same pole.
//! *Rigid* is the shape: the pole's plane mode is a rigid-body mode of the FE rotor (its
//! dominant modal participation), not the pole's rank.

use super::acceptance::ClosedLoopCritical;
use super::follow::{self, PairKey};
use super::whole_rotor::{grows, LoopPole, MODE_STEP};
pub use super::whole_verdict::speed_runs;
use super::{Acceptance, CriticalSpeeds, DesignError, Designer, GainTable, SpeedPoint};
use crate::closedloop::analysis::ClosedLoopMode;
use crate::closedloop::modal_plant::ModalRotor;
use crate::control::SignalChain;
use crate::fe::FeModel;
use crate::modal::Whirl;
use crate::statespace::StateSpace;
use faer::c64;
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

/// The oscillating rotor poles of one speed, each once (a conjugate pair is one pole; at rest
/// the x and y copies of a mode are one repeated pole, whatever whirl their eigenvectors show).
pub fn rotor_poles(poles: &[LoopPole]) -> Vec<LoopPole> {
    let mut out: Vec<LoopPole> = Vec::new();
    for p in poles
        .iter()
        .filter(|p| p.mode.is_some() && p.frequency_hz > 0.0)
    {
        let same = |q: &LoopPole| {
            q.mode == p.mode
                && (q.whirl == p.whirl || p.speed_hz == 0.0)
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
/// `(s_1, f_1 − s_1)`, and the two poles in the complex plane (rad/s).
type Bracketed = (MachineCritical, [(f64, f64); 2], [c64; 2]);

/// A rotor pole in the complex plane, rad/s.
fn plane(p: &LoopPole) -> c64 {
    c64::new(p.growth_per_s, 2.0 * std::f64::consts::PI * p.frequency_hz)
}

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
            if g0 <= 0.0 || g1 > 0.0 {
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
            out.push((c, [(s0, g0), (s1, g1)], [plane(&p0), plane(&p1)]));
        }
    }
    out.sort_by(|a, b| a.0.speed_hz.total_cmp(&b.0.speed_hz));
    out
}

/// The rank of `p1` as the continuation of `p0` ([`follow::one_to_one`]): the same whirl
/// (where both have one; at rest whirl is not defined) and within reach, nearest in the complex
/// plane first. The plane mode is no criterion: the dominant mode of a pole that lives partly in
/// the controller changes with speed.
fn continuation(p0: &LoopPole, p1: &LoopPole, at_rest: bool) -> Option<PairKey> {
    let whirls = !at_rest && p0.whirl.is_some() && p1.whirl.is_some();
    let step = p1.speed_hz - p0.speed_hz;
    if whirls && p0.whirl != p1.whirl || !follow::within_reach(plane(p0), plane(p1), step) {
        return None;
    }
    Some((0, (plane(p0) - plane(p1)).norm()))
}

/// The pole pairs `(p_0, p_1)` of two neighbouring grid speeds that are one pole followed from
/// `s_0` to `s_1`: the one-to-one pairing of [`follow`] (nearest in the complex plane first,
/// damping included, so a heavily damped controller pole that the energy measure names by a
/// plane mode is not taken for the rotor's pole of that mode; each pole followed once). At rest
/// (`s_0 = 0`) whirl is not defined: the x and y copies of a mode are one repeated pole whose
/// whirl label is the round-off's, and it continues into both of its branches.
fn brackets(w0: &[LoopPole], w1: &[LoopPole]) -> Vec<(LoopPole, LoopPole)> {
    let s0 = w0.first().map_or(0.0, |p| p.speed_hz);
    let rest = s0 == 0.0;
    let (kept, capacity) = if rest {
        follow::at_rest(&w0.iter().map(plane).collect::<Vec<_>>())
    } else {
        ((0..w0.len()).collect(), vec![1; w0.len()])
    };
    follow::one_to_one(kept.len(), w1.len(), &capacity, |i, j| {
        continuation(&w0[kept[i]], &w1[j], rest)
    })
    .into_iter()
    .map(|(i, j)| (w0[kept[i]], w1[j]))
    .collect()
}

/// The pole of `poles` that continues the pole expected at `near` (complex plane) of `whirl`:
/// the same whirl, nearest to `near`.
fn same_pole(poles: &[LoopPole], whirl: Option<Whirl>, near: c64) -> Option<LoopPole> {
    poles
        .iter()
        .filter(|q| whirl.is_none() || q.whirl == whirl)
        .min_by(|x, y| {
            (plane(x) - near)
                .norm()
                .total_cmp(&(plane(y) - near).norm())
        })
        .copied()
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

/// Regula falsi steps (Illinois) that refine a crossing between its grid speeds.
pub const REFINE_STEPS: usize = 24;
/// A refined crossing is within this of `f = Ω`, Hz.
pub const REFINE_TOLERANCE_HZ: f64 = 1e-4;

/// The crossing `b` refined by the Illinois regula falsi ([`follow::Falsi`]) on
/// `g(Ω) = f(Ω) − Ω` of its pole, the poles at a speed from `poles_at`: at each estimate the
/// pole of the crossing's whirl nearest (complex plane) to the straight line between the
/// bracket's poles there, until the pole's damped frequency equals the speed to
/// [`REFINE_TOLERANCE_HZ`], with its damping there and the slope of the last two estimates;
/// None when the pole is lost or no estimate within [`REFINE_STEPS`] meets the tolerance (the
/// bracket then followed no one pole across 1×).
fn refine(
    b: Bracketed,
    poles_at: &dyn Fn(f64) -> Result<Vec<LoopPole>, DesignError>,
) -> Result<Option<MachineCritical>, DesignError> {
    let (mut c, ends, mut at) = b;
    let mut falsi = follow::Falsi::new(ends);
    let mut last = ends[1];
    for _ in 0..REFINE_STEPS {
        let (s, t) = falsi.next();
        let near = at[0] + (at[1] - at[0]) * t;
        let poles = rotor_poles(&poles_at(s)?);
        let Some(q) = same_pole(&poles, c.whirl, near) else {
            return Ok(None);
        };
        let g = q.frequency_hz - s;
        c.speed_hz = s;
        c.damping_ratio = q.damping_ratio;
        if s != last.0 {
            c.frequency_slope = 1.0 + (g - last.1) / (s - last.0);
        }
        last = (s, g);
        if g.abs() <= REFINE_TOLERANCE_HZ {
            return Ok(Some(c));
        }
        at[usize::from(g <= 0.0)] = plane(&q);
        falsi.update(s, g);
    }
    Ok(None)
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
    /// The whole rotor the crossings of the loop on `chain` are found on: the FE rotor in every
    /// plane mode below twice the cut-off of the whole-rotor verdicts of that loop
    /// ([`Designer::whole_rotor_cutoff_hz`]: its Nyquist frequency among them; at least
    /// the design model's modes and [`MODE_STEP`] more), the cut-off at least
    /// three times `top_hz`, so every mode that crosses 1× below it is kept with the modes
    /// above that load it statically.
    pub fn crossing_rotor(
        &self,
        model: &FeModel,
        top_hz: f64,
        chain: &SignalChain,
    ) -> Result<ModalRotor, DesignError> {
        let cutoff = self.whole_rotor_cutoff_hz(top_hz, chain);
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
        let t = self.chain.sample_time_s();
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
        let t = self.chain.sample_time_s();
        let seen = |p: Vec<LoopPole>| unaliased(p, rotor, t);
        let at = |s: f64| Ok(seen(self.poles_with(Some(rotor), s, &controller(s)?)?));
        let mut out: Vec<MachineCritical> = bracketed(points, rotor.rigid)
            .into_iter()
            .map(|b| refine(b, &at))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .flatten()
            .collect();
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
        let rotor = self.crossing_rotor(model, top, &self.chain)?;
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
