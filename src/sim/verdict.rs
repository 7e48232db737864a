//! What a run showed, read from its result: peaks through the critical speeds, the critical
//! speeds passed, touchdowns, the linear range, levitation, drop and steady-state figures, and
//! the verdict in words.
//!
//! - The peak of each sensor's radial amplitude through each critical speed `c` is read in
//!   `[0.85 c, 1.15 c]`; which critical speeds a run traversed and passed, and why it did not
//!   pass one, is [`super::passage`]'s (the controller's closed-loop crossings on the loop as
//!   built; a constant-speed run passes none). The verdict in words is `words.rs`'s.
//! - `current_beyond_bias`: an AMB whose control current (beyond the static one) exceeded its
//!   bias on either axis, with the speed range where it did: one coil is off there and the
//!   force law has left its linear range (its negative stiffness grows).
//! - Whirl of a touchdown ([`super::contact::Touchdown`]): the run's `whirl` and
//!   `whirl_frequency_hz` are those of its longest touchdown.
//! - Load on a backup bearing ([`BackupLoad`]): the peak normal contact force `F̂` of the run
//!   against the bearing's `load_rating` `C0`; within it when `F̂ ≤ C0`. Without a rating the
//!   verdict says the force was not judged.

use super::contact::{Touchdown, Whirl};
use super::controller::ControllerKind;
use super::engine::{RunOptions, RunResult};
use super::passage::{CriticalPassage, CriticalSource};
use super::scenario::Simulation;
use serde::Serialize;

mod as_built;
mod words;

pub use as_built::{AsBuilt, JudgedOn, SpeedVerdict};

pub use super::passage::PASS_FRACTION;

/// A backup bearing protects the AMB's pole faces: its clearance `c` is smaller than the air gap
/// `g`, and the rotor stays inside the protection while the bearing's elastic deflection under
/// the contact force (the penalty's penetration `δ = F / k`) uses at most this fraction of the
/// margin `g − c` (half of it: the station's tilt and the AMB's offset from the bearing take
/// the rest). Beyond it the verdict says the rotor went through the protection.
pub const PROTECTION_FRACTION: f64 = 0.5;

/// The amplitude peak of one sensor through one critical speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Peak {
    pub critical_speed_hz: f64,
    pub sensor: String,
    pub speed_hz: f64,
    pub amplitude_m: f64,
}

/// Levitation figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Levitation {
    pub rise_time_s: f64,
    pub overshoot_percent: f64,
    pub peak_current_a: f64,
    /// When the rotor left every backup bearing, s (`null`: it never lifted off).
    pub lift_off_s: Option<f64>,
}

/// The drop figures: after the power loss at `fault_s`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Drop {
    pub fault_s: f64,
    pub speed_hz: f64,
    /// From the power loss to the first contact, s (`null`: no contact).
    pub time_to_contact_s: Option<f64>,
    /// Per backup bearing, N.
    pub peak_contact_force_n: Vec<f64>,
    pub whirl: Option<Whirl>,
    pub whirl_frequency_hz: Option<f64>,
    /// The kinematic backward whirl of rolling without slip in that touchdown, Hz.
    pub rolling_whirl_hz: Option<f64>,
    pub friction_energy_j: f64,
    /// The speed at the end of the run, Hz.
    pub end_speed_hz: f64,
}

/// An AMB whose control current exceeded its bias, and where.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BeyondBias {
    pub amb: String,
    pub from_hz: f64,
    pub to_hz: f64,
    /// The largest control current beyond the static one on either axis over the recorded
    /// samples, A, and the AMB's bias current, A.
    pub peak_a: f64,
    pub bias_a: f64,
}

impl BeyondBias {
    /// The speed range in words: `320-345 Hz`, or `0 Hz` for one speed.
    pub fn speeds(&self) -> String {
        if (self.to_hz - self.from_hz).abs() < 0.5 {
            format!("{:.0} Hz", self.from_hz)
        } else {
            format!("{:.0}-{:.0} Hz", self.from_hz, self.to_hz)
        }
    }
}

impl std::fmt::Display for BeyondBias {
    /// `B2 320-345 Hz (peak 0.820 A, bias 0.400 A)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} (peak {:.3} A, bias {:.3} A)",
            self.amb,
            self.speeds(),
            self.peak_a,
            self.bias_a
        )
    }
}

/// A backup bearing's peak contact force over a run against its load rating.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackupLoad {
    pub bearing: String,
    pub peak_contact_force_n: f64,
    /// The file's `load_rating` (N); `None`: not given.
    pub load_rating_n: Option<f64>,
    /// `F̂ ≤ C0`; `None` without a rating (not judged).
    pub within_rating: Option<bool>,
}

impl BackupLoad {
    fn new(b: &crate::input::BackupBearing, peak: f64) -> Self {
        Self {
            bearing: b.name.clone(),
            peak_contact_force_n: peak,
            load_rating_n: b.load_rating,
            within_rating: b.load_rating.map(|c0| peak <= c0),
        }
    }

    /// The load in words (for a bearing the rotor touched).
    fn words(&self) -> String {
        let (name, f) = (&self.bearing, self.peak_contact_force_n);
        match self.load_rating_n {
            Some(c0) if f <= c0 => format!(
                "{name} took {f:.0} N at most, within its load rating of {c0:.0} N ({:.0} %)",
                100.0 * f / c0
            ),
            Some(c0) => format!(
                "{name} took {f:.0} N, {:.1} × its load rating of {c0:.0} N: beyond what the \
                 bearing is rated for",
                f / c0
            ),
            None => format!(
                "{name} took {f:.0} N at most; whether the bearing survives that could not be \
                 judged (no load_rating for it in the rotor file)"
            ),
        }
    }
}

/// The steady 1× response of one sensor signal: `y ≈ a cos(Ωt + φ)` fitted over whole
/// revolutions at the end of a constant-speed run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SteadyState {
    pub signal: String,
    pub amplitude_m: f64,
    pub phase_deg: f64,
    /// RMS of the fit's residual over the fit's amplitude: small when the response is steady
    /// and 1× (a transient or a sub-harmonic shows here).
    pub residual: f64,
    pub revolutions: usize,
}

/// The linearised sampled loop at the speed of a constant-speed run, judged as [`AsBuilt`]
/// says (the whole flexible rotor, or the design model's loop): its spectral radius and the
/// least stable pole's frequency and equivalent damping. Unstable, the loop as built cannot
/// hold a steady state at that speed: none is fitted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopAtSpeed {
    pub speed_hz: f64,
    pub spectral_radius: f64,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub stable: bool,
    pub judged_on: JudgedOn,
}

impl LoopAtSpeed {
    /// The loop of `kind` as the simulation runs it (without an unbalance-rejection filter),
    /// judged by `judge`.
    fn of(sim: &Simulation, judge: &AsBuilt, kind: ControllerKind, speed_hz: f64) -> Option<Self> {
        let v = judge.with_pole(sim, kind, speed_hz).ok()?;
        let (f, zeta) = v.pole.unwrap_or((f64::NAN, f64::NAN));
        Some(Self {
            speed_hz,
            spectral_radius: v.spectral_radius,
            frequency_hz: f,
            damping_ratio: zeta,
            stable: v.stable,
            judged_on: v.judged_on,
        })
    }

    /// The verdict of an unstable loop in words.
    fn words(&self) -> String {
        let on = match self.judged_on {
            JudgedOn::WholeRotor => " on the whole flexible rotor",
            JudgedOn::DesignModel => "",
        };
        format!(
            "the loop as built is UNSTABLE at {:.1} Hz{on} (spectral radius {:.5}, its least \
             stable pole at {:.1} Hz, ζ {:.4}): no steady state to fit, the response grows",
            self.speed_hz, self.spectral_radius, self.frequency_hz, self.damping_ratio
        )
    }
}

/// What a run showed (the JSON of `ambrotor simulate`, per controller).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub controller: ControllerKind,
    pub touchdown: bool,
    pub touchdowns: Vec<Touchdown>,
    pub max_displacement_m: Vec<f64>,
    /// Per AMB, the larger of its two axes' largest |current command|; for a run that left the
    /// air gap, over the recorded samples before it left ([`super::currents`]).
    pub max_current_a: Vec<f64>,
    pub current_saturated: bool,
    pub current_beyond_bias: Vec<BeyondBias>,
    pub peaks: Vec<Peak>,
    /// The critical speeds passed (those of `critical_speeds` with `passed`).
    pub passed_critical_speeds_hz: Vec<f64>,
    /// Every critical speed of the controller the run reached (within 15 % below its top
    /// speed), traversed or not, passed or why not ([`super::passage`]).
    pub critical_speeds: Vec<CriticalPassage>,
    pub critical_speeds_from: CriticalSource,
    pub levitation: Option<Levitation>,
    /// When the motion ran away (non-finite state), s; the run stopped there.
    pub diverged_at_s: Option<f64>,
    /// The speed at which an AMB station's displacement first reached its air gap (or became
    /// non-finite): the rotor left the bearing's gap; no critical speed above it is passed.
    pub ran_away_at_hz: Option<f64>,
    /// Where and when it did ([`LeftGap`]).
    pub left_gap: Option<LeftGap>,
    /// Per AMB, the largest radial displacement of its station, m.
    pub max_amb_displacement_m: Vec<f64>,
    /// Per backup bearing (file order): largest normal force (N), friction heat (J), largest
    /// penetration beyond the clearance (m).
    pub backup_bearings: Vec<String>,
    pub peak_contact_force_n: Vec<f64>,
    pub friction_energy_j: f64,
    pub max_penetration_m: Vec<f64>,
    /// Per backup bearing, its peak contact force against its load rating.
    pub backup_load: Vec<BackupLoad>,
    pub whirl: Option<Whirl>,
    pub whirl_frequency_hz: Option<f64>,
    pub drop: Option<Drop>,
    /// The loop at the speed of a constant-speed run (none for a ramp, a levitation or a drop).
    pub loop_at_speed: Option<LoopAtSpeed>,
    /// The steady 1× fit of a constant-speed run; empty when the loop is unstable there.
    pub steady_state: Vec<SteadyState>,
    /// Where the loop holds the rotor at rest at the run's start speed, per AMB and sensor
    /// ([`super::static_point`]; `null` when it could not be solved).
    pub static_point: Option<super::static_point::StaticPoint>,
    /// Whether the machine held the rotor as intended ([`words::held`]): no divergence, no exit
    /// from the gap, no touchdown after lift-off, a stable loop at rest and at speed, every
    /// critical speed traversed passed, inside the linear range and the current limit; None for
    /// a drop (power loss), which the backup bearings' protection judges.
    pub held: Option<bool>,
    /// What happened, in words.
    pub verdict: String,
}

impl Summary {
    /// The largest displacement at any sensor over the run, m.
    pub fn largest_displacement_m(&self) -> f64 {
        self.max_displacement_m.iter().copied().fold(0.0, f64::max)
    }

    /// The largest current command of any AMB over the run, A.
    pub fn largest_current_a(&self) -> f64 {
        self.max_current_a.iter().copied().fold(0.0, f64::max)
    }
}

/// Where the rotor left an AMB's air gap: its station reached the gap (or the motion became
/// non-finite), judged at the AMB's own station from the model's shapes, not at a sensor.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LeftGap {
    pub amb: String,
    pub speed_hz: f64,
    pub time_s: f64,
    /// The station's radial displacement then and the AMB's air gap, m.
    pub displacement_m: f64,
    pub air_gap_m: f64,
}

impl LeftGap {
    fn of(sim: &Simulation, e: &super::engine::GapExit) -> Self {
        Self {
            amb: sim.ambs.get(e.amb).cloned().unwrap_or_default(),
            speed_hz: e.speed_hz,
            time_s: e.time_s,
            displacement_m: e.displacement_m,
            air_gap_m: sim.rotor.actuators[2 * e.amb]
                .circuit
                .map_or(f64::INFINITY, |c| c.2),
        }
    }
}

/// Reads the summary of a run of `sim`, every stability verdict on the design model's sampled
/// loop ([`AsBuilt::design_model`]; [`summary_as_built`] judges on the whole rotor).
pub fn summary(sim: &Simulation, kind: ControllerKind, opt: &RunOptions, r: &RunResult) -> Summary {
    summary_as_built(sim, &AsBuilt::design_model(), kind, opt, r)
}

/// Reads the summary of a run of `sim`, its stability verdicts (the loop at the critical
/// speeds, at a constant speed, at the static point) from `judge`.
pub fn summary_as_built(
    sim: &Simulation,
    judge: &AsBuilt,
    kind: ControllerKind,
    opt: &RunOptions,
    r: &RunResult,
) -> Summary {
    let left_gap = r.left_gap.as_ref().map(|e| LeftGap::of(sim, e));
    let ran_away_at_hz = left_gap.as_ref().map(|l| l.speed_hz);
    let (peaks, critical_speeds, critical_speeds_from) =
        super::passage::passages(sim, judge, kind, opt, r, ran_away_at_hz);
    let passed = critical_speeds
        .iter()
        .filter(|c| c.passed)
        .map(|c| c.speed_hz)
        .collect();
    let in_gap = r.left_gap.map(|e| e.recorded);
    let per_axis: Vec<f64> = match in_gap {
        Some(n) => (0..r.max_current_a.len())
            .map(|k| super::currents::peak_current(&r.history, k, n, 0.0))
            .collect(),
        None => r.max_current_a.clone(),
    };
    let max_current_a = per_axis
        .chunks(2)
        .map(|p| p.iter().copied().fold(0.0, f64::max))
        .collect();
    let current_beyond_bias =
        super::currents::beyond_bias(sim, r, in_gap.map(|n| (n, ran_away_at_hz)));
    let lifting = opt.offset != (0.0, 0.0);
    let constant = opt.speed.rate_hz_per_s == 0.0 && opt.speed.start_hz > 0.0 && !lifting;
    let loop_at_speed = (constant && opt.power_loss_s.is_none())
        .then(|| LoopAtSpeed::of(sim, judge, kind, opt.speed.start_hz))
        .flatten();
    let (touchdowns, lift_off_s) = lift_off(opt, r);
    let longest = touchdowns
        .iter()
        .max_by(|a, b| a.duration_s.total_cmp(&b.duration_s));
    let mut s = Summary {
        controller: kind,
        touchdown: !touchdowns.is_empty(),
        max_displacement_m: r.max_displacement_m.clone(),
        max_current_a,
        current_saturated: r.current_saturated,
        current_beyond_bias,
        peaks,
        passed_critical_speeds_hz: passed,
        critical_speeds,
        critical_speeds_from,
        levitation: lifting.then(|| levitation(opt, r, lift_off_s)),
        diverged_at_s: r.diverged_at_s,
        ran_away_at_hz,
        left_gap,
        max_amb_displacement_m: r.max_amb_displacement_m.clone(),
        backup_bearings: sim.rotor.backups.iter().map(|b| b.name.clone()).collect(),
        peak_contact_force_n: r.peak_contact_force_n.clone(),
        friction_energy_j: r.friction_energy_j.iter().sum(),
        max_penetration_m: r.max_penetration_m.clone(),
        backup_load: (sim.rotor.backups.iter())
            .zip(&r.peak_contact_force_n)
            .map(|(b, &f)| BackupLoad::new(b, f))
            .collect(),
        whirl: longest.map(|t| t.whirl),
        whirl_frequency_hz: longest.and_then(|t| t.whirl_frequency_hz),
        drop: opt.power_loss_s.map(|f| drop(f, opt, r, &touchdowns)),
        loop_at_speed: loop_at_speed.clone(),
        steady_state: if constant && loop_at_speed.as_ref().is_none_or(|l| l.stable) {
            steady_state(sim, opt.speed.start_hz, r)
        } else {
            Vec::new()
        },
        static_point: static_point(sim, judge, kind, opt.speed.start_hz),
        touchdowns,
        held: None,
        verdict: String::new(),
    };
    s.held = words::held(&s);
    s.verdict = words::verdict(sim, &s);
    s
}

/// The static point of `kind`'s loop at `speed_hz`, its spectral radius `judge`'s when that is
/// the whole rotor's.
fn static_point(
    sim: &Simulation,
    judge: &AsBuilt,
    kind: ControllerKind,
    speed_hz: f64,
) -> Option<super::static_point::StaticPoint> {
    let mut p = super::static_point::static_point(sim, kind, speed_hz).ok()?;
    if let Ok(v) = judge.at(sim, kind, speed_hz) {
        if v.judged_on == JudgedOn::WholeRotor {
            p.spectral_radius = v.spectral_radius;
        }
    }
    Some(p)
}

fn drop(fault_s: f64, opt: &RunOptions, r: &RunResult, tds: &[Touchdown]) -> Drop {
    let first = tds
        .iter()
        .filter(|t| t.time_s >= fault_s)
        .map(|t| t.time_s)
        .reduce(f64::min);
    let longest = tds
        .iter()
        .filter(|t| t.time_s >= fault_s)
        .max_by(|a, b| a.duration_s.total_cmp(&b.duration_s));
    Drop {
        fault_s,
        speed_hz: opt.speed.start_hz,
        time_to_contact_s: first.map(|t| t - fault_s),
        peak_contact_force_n: r.peak_contact_force_n.clone(),
        whirl: longest.map(|t| t.whirl),
        whirl_frequency_hz: longest.and_then(|t| t.whirl_frequency_hz),
        rolling_whirl_hz: longest.map(|t| t.rolling_whirl_hz),
        friction_energy_j: r.friction_energy_j.iter().sum(),
        end_speed_hz: r.speed_hz.last().copied().unwrap_or(0.0),
    }
}

/// The touchdowns of a run and, for a levitation, when the rotor lifted off. A levitation
/// starts resting on the backup bearings (a vertical rotor against one side, pulled there by
/// the AMBs' negative stiffness until their current rises): the contacts that begin during the
/// lift ramp and end within [`LIFT_SETTLE_S`] after it are the lift-off, not touchdowns, and the
/// rotor lifted off when the last of them ended (at `free_at_s` if there was none). A contact
/// that begins during the ramp and lasts beyond it is a touchdown: the rotor did not lift off.
fn lift_off(opt: &RunOptions, r: &RunResult) -> (Vec<Touchdown>, Option<f64>) {
    if opt.offset == (0.0, 0.0) {
        return (r.touchdowns.clone(), r.free_at_s);
    }
    let ramp = opt.lift_ramp_s;
    let phase =
        |t: &&Touchdown| t.time_s <= ramp && t.time_s + t.duration_s <= ramp + LIFT_SETTLE_S;
    let touchdowns: Vec<Touchdown> = r.touchdowns.iter().filter(|t| !phase(t)).cloned().collect();
    let held = touchdowns.iter().any(|t| t.time_s <= ramp);
    let last = r
        .touchdowns
        .iter()
        .filter(phase)
        .map(|t| t.time_s + t.duration_s)
        .reduce(f64::max);
    let lift = match (held, last, r.free_at_s) {
        (true, ..) => None,
        (false, Some(end), _) => Some(end),
        (false, None, free) => free,
    };
    (touchdowns, lift)
}

/// How long after the lift ramp a contact of the lift-off may last, s (module doc of
/// [`lift_off`]).
const LIFT_SETTLE_S: f64 = 0.05;

fn levitation(opt: &RunOptions, r: &RunResult, lift_off_s: Option<f64>) -> Levitation {
    let h = &r.history;
    let (x0, y0) = opt.offset;
    let r0 = x0.hypot(y0);
    let (sx, sy) = (&h.sensor_m[0], &h.sensor_m[1]);
    let travel: Vec<f64> = (0..h.len())
        .map(|k| 1.0 - sx[k].hypot(sy[k]) / r0)
        .collect();
    let first = |f: f64| {
        travel
            .iter()
            .position(|&v| v >= f)
            .map_or(f64::NAN, |i| h.time_s[i])
    };
    // Past the centre along the offset: −(x, y)·(x0, y0)/r0.
    let overshoot = (0..h.len())
        .map(|k| -(sx[k] * x0 + sy[k] * y0) / r0)
        .fold(0.0, f64::max)
        / r0;
    Levitation {
        rise_time_s: first(0.9) - first(0.1),
        overshoot_percent: 100.0 * overshoot,
        peak_current_a: r.max_current_a.iter().copied().fold(0.0, f64::max),
        lift_off_s,
    }
}

/// The 1× fit (see [`SteadyState`], [`super::one_x::fit`]) over the whole revolutions in the
/// last half of the history.
fn steady_state(sim: &Simulation, speed_hz: f64, r: &RunResult) -> Vec<SteadyState> {
    let h = &r.history;
    let (Some(&t_end), Some(&t_0)) = (h.time_s.last(), h.time_s.first()) else {
        return Vec::new();
    };
    let revs = ((0.5 * (t_end - t_0) * speed_hz).floor() as usize).max(1);
    let t_start = t_end - revs as f64 / speed_hz;
    let window = (h.time_s.partition_point(|&t| t <= t_start), h.len());
    let theta = super::one_x::rotor_angle(h);
    let mut out = Vec::new();
    for (s, name) in sim.sensors.iter().enumerate() {
        for (d, dn) in ["x", "y"].iter().enumerate() {
            let Some((p, rms)) = super::one_x::fit(&h.sensor_m[2 * s + d], &theta, window) else {
                continue;
            };
            let amp = p.norm();
            out.push(SteadyState {
                signal: format!("{name}_{dn}"),
                amplitude_m: amp,
                // P = a − j b for a cos θ + b sin θ = |P| cos(θ + arg P).
                phase_deg: p.im.atan2(p.re).to_degrees(),
                residual: rms / (amp / 2f64.sqrt()).max(1e-300),
                revolutions: revs,
            });
        }
    }
    out
}
