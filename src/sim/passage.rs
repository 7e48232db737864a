//! The critical speeds a run traversed and whether it passed each ([`super::verdict`]).
//!
//! The critical speeds of a controller are the crossings of its closed-loop Campbell diagram
//! with 1× on the loop as built, forward and backward, when the simulation's controllers are
//! those of a design ([`super::ControlDesign::critical`], `closedloop`'s `MachineCriticals`);
//! a simulation that designed its controllers itself finds them for the runs it makes
//! (`study::simulate`, [`super::ControlDesign::machine_criticals`]), PID + LQ's aside
//! ([`CriticalSource::NotSearched`]); without them it has only the rotor-only 1× crossings
//! ([`super::ControlDesign::critical_speeds_hz`]), and says so ([`CriticalSource::RotorOnly`]).
//!
//! A crossing `c` is *traversed* by a run whose speed rose from at most `c` to at least `c`
//! (a constant-speed run traverses none); it is *passed* when, in `[0.85 c, 1.15 c]`, the
//! rotor did not touch down, its displacement at each AMB's station stayed below
//! [`PASS_FRACTION`] of that AMB's air gap and at each backup bearing's station below that
//! fraction of the bearing's clearance (the rotor's own stations, from the model's shapes: a
//! sensor outboard of an AMB reads more than the AMB sees on a tilted rotor), the motion had
//! not left the air gap nor diverged, and the linearised sampled loop as built is stable at `c`
//! (judged as [`AsBuilt`] says: on the whole flexible rotor, or the design model's sampled loop
//! [`super::stability::transition`] with spectral radius below 1; a run that outran an
//! instability has not passed that speed). Each crossing not passed says why in words.

use super::controller::ControllerKind;
use super::engine::{RunOptions, RunResult};
use super::scenario::Simulation;
use super::verdict::{AsBuilt, JudgedOn, Peak, SpeedVerdict};
use crate::modal::Whirl;
use serde::Serialize;

/// A critical speed is passed only with the rotor inside this fraction of the backup clearance
/// (or of the air gap): half of it keeps a margin against the touchdown an unbalance change
/// or a bearing wear of the same order would bring.
pub const PASS_FRACTION: f64 = 0.5;

/// Where a simulation's critical speeds come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CriticalSource {
    /// The controller's closed-loop crossings with 1× on the loop as built.
    ClosedLoop,
    /// The rotor-only 1× crossings (the simulation designed its own controllers, without the
    /// closed-loop analyses).
    RotorOnly,
    /// None searched: PID + LQ feeds back the design model's full state (ideal), its crossings
    /// are the design's closed-loop Campbell diagram's, which a simulation on its own does not
    /// compute; its passage is not judged.
    NotSearched,
}

/// A critical speed of the controller that the run reached.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalPassage {
    pub speed_hz: f64,
    /// Of the closed-loop crossing (None for a rotor-only crossing).
    pub whirl: Option<Whirl>,
    pub damping_ratio: Option<f64>,
    pub traversed: bool,
    pub passed: bool,
    /// Why a traversed crossing was not passed, in words (None when passed or not traversed).
    pub not_passed: Option<String>,
}

/// A critical speed: `(speed (Hz), whirl, damping ratio)` (the last two None for a rotor-only
/// crossing).
pub type Crossing = (f64, Option<Whirl>, Option<f64>);

/// One controller's critical speeds and where they come from.
pub fn critical_speeds(sim: &Simulation, kind: ControllerKind) -> (Vec<Crossing>, CriticalSource) {
    match &sim.design.critical {
        Some(_) if kind == ControllerKind::Lq && !sim.design.lq_crossings_known => {
            (Vec::new(), CriticalSource::NotSearched)
        }
        Some(m) => {
            let list = match kind {
                ControllerKind::Pid => &m.pid,
                ControllerKind::Lq => &m.lq,
                ControllerKind::Lqg => &m.lqg,
            };
            let out = list
                .iter()
                .map(|c| (c.speed_hz, c.whirl, Some(c.damping_ratio)))
                .collect();
            (out, CriticalSource::ClosedLoop)
        }
        None => {
            let out = sim.design.critical_speeds_hz.iter();
            (
                out.map(|&c| (c, None, None)).collect(),
                CriticalSource::RotorOnly,
            )
        }
    }
}

/// Peaks through each critical speed the run reached and the passage of each (module doc);
/// `away`: the speed at which the rotor left the air gap.
pub fn passages(
    sim: &Simulation,
    judge: &AsBuilt,
    kind: ControllerKind,
    opt: &RunOptions,
    r: &RunResult,
    away: Option<f64>,
) -> (Vec<Peak>, Vec<CriticalPassage>, CriticalSource) {
    let top = r.speed_hz.iter().copied().fold(0.0, f64::max);
    let (start, end) = (opt.speed.start_hz, opt.speed.end_hz);
    let rising = opt.speed.rate_hz_per_s > 0.0 && end > start;
    let radius = |c: f64| judge.at(sim, kind, c).ok();
    let (list, source) = critical_speeds(sim, kind);
    let (mut peaks, mut out) = (Vec::new(), Vec::new());
    for (c, whirl, damping_ratio) in list {
        if top < 0.85 * c {
            continue;
        }
        window_peaks(sim, r, c, &mut peaks);
        let traversed = rising && start <= c && top >= c;
        let why = if traversed {
            let at = Window {
                c,
                away,
                radius: radius(c),
            };
            reasons(&at, opt, r, worst_station(sim, r, c))
        } else {
            Vec::new()
        };
        out.push(CriticalPassage {
            speed_hz: c,
            whirl,
            damping_ratio,
            traversed,
            passed: traversed && why.is_empty(),
            not_passed: (!why.is_empty()).then(|| why.join(", ")),
        });
    }
    (peaks, out, source)
}

/// Each sensor's peak in `[0.85 c, 1.15 c]`, pushed onto `peaks`.
fn window_peaks(sim: &Simulation, r: &RunResult, c: f64, peaks: &mut Vec<Peak>) {
    let (lo, hi) = (0.85 * c, 1.15 * c);
    for (s, name) in sim.sensors.iter().enumerate() {
        let amp = &r.amplitude_m[s];
        let best = (0..r.speed_hz.len())
            .filter(|&k| r.speed_hz[k] >= lo && r.speed_hz[k] <= hi)
            .max_by(|&a, &b| amp[a].total_cmp(&amp[b]));
        if let Some(k) = best {
            peaks.push(Peak {
                critical_speed_hz: c,
                sensor: name.clone(),
                speed_hz: r.speed_hz[k],
                amplitude_m: amp[k],
            });
        }
    }
}

/// The rotor's station nearest its limit in `[0.85 c, 1.15 c]`: of each AMB (its radial
/// displacement at every sample against its air gap) and of each backup bearing (at every
/// recorded sample against its clearance). Returns the largest displacement over its limit, the
/// station's name, the displacement (m) and the limit (m), and what the limit is (a non-finite
/// displacement is the worst: the motion ran away there).
fn worst_station<'a>(sim: &'a Simulation, r: &RunResult, c: f64) -> Option<Station<'a>> {
    let (lo, hi) = (0.85 * c, 1.15 * c);
    let peak = |speed: &[f64], amp: &dyn Fn(usize) -> f64| {
        (0..speed.len())
            .filter(|&k| speed[k] >= lo && speed[k] <= hi)
            .map(amp)
            .reduce(|a, b| {
                if a.is_nan() || b.is_nan() {
                    f64::NAN
                } else {
                    a.max(b)
                }
            })
    };
    let mut all = Vec::new();
    for (a, name) in sim.ambs.iter().enumerate() {
        let gap = sim.rotor.actuators[2 * a]
            .circuit
            .map_or(f64::INFINITY, |c| c.2);
        let col = &r.amb_amplitude_m[a];
        if let Some(p) = peak(&r.speed_hz, &|k| col[k]) {
            all.push((p, name.as_str(), gap, "air gap"));
        }
    }
    let h = &r.history;
    for (b, bb) in sim.rotor.backups.iter().enumerate() {
        let (x, y) = (&h.backup_m[2 * b], &h.backup_m[2 * b + 1]);
        if let Some(p) = peak(&h.speed_hz, &|k| x[k].hypot(y[k])) {
            all.push((p, bb.name.as_str(), bb.clearance, "clearance"));
        }
    }
    all.into_iter()
        .map(|(p, name, limit, what)| (p / limit, name, p, limit, what))
        .reduce(|w, s| {
            if w.0.is_nan() || (!s.0.is_nan() && w.0 >= s.0) {
                w
            } else {
                s
            }
        })
}

/// A station against its limit: `(displacement / limit, name, displacement (m), limit (m),
/// "air gap" or "clearance")`.
type Station<'a> = (f64, &'a str, f64, f64, &'static str);

/// What a traversed crossing is judged against: its speed `c` (Hz), the speed the rotor left
/// the air gap at and the loop's verdict at `c`.
struct Window {
    c: f64,
    away: Option<f64>,
    radius: Option<SpeedVerdict>,
}

/// Why the traversed crossing `w.c` was not passed, in words (empty when it was passed);
/// `worst` the station nearest its limit in its window ([`worst_station`]).
fn reasons(w: &Window, opt: &RunOptions, r: &RunResult, worst: Option<Station>) -> Vec<String> {
    let (lo, hi) = (0.85 * w.c, 1.15 * w.c);
    let mut why = Vec::new();
    let hit = r.touchdowns.iter().find(|t| {
        let (a, b) = (t.speed_hz, opt.speed.speed_at(t.time_s + t.duration_s));
        a <= hi && b >= lo
    });
    if let Some(t) = hit {
        why.push(format!(
            "touched down on {} at {:.1} Hz",
            t.station, t.speed_hz
        ));
    }
    if let Some((_, name, a, limit, what)) = worst.filter(|p| p.0.is_nan() || p.0 >= PASS_FRACTION)
    {
        why.push(format!(
            "the rotor reached {:.1} µm at {name}, beyond {PASS_FRACTION} of its {:.0} µm {what}",
            1e6 * a,
            1e6 * limit
        ));
    }
    if let Some(v) = w.away.filter(|&v| v <= hi) {
        why.push(format!("the rotor left the air gap at {v:.1} Hz"));
    }
    if r.diverged_at_s.is_some() {
        why.push("the motion diverged".into());
    }
    match w.radius {
        Some(v) if v.stable => {}
        Some(v) => why.push(format!(
            "the loop as built is unstable there (|z| {:.5}{})",
            v.spectral_radius,
            match v.judged_on {
                JudgedOn::WholeRotor => ", whole rotor",
                JudgedOn::DesignModel => "",
            }
        )),
        None => why.push("the loop as built could not be checked there".into()),
    }
    why
}
