//! The three runs of a rotor file and what is read from them:
//!
//! - *levitation*: from rest, the centre offset by the backup clearance (resting on the backup
//!   bearings), to the centre at zero speed, the position reference falling linearly to the
//!   centre in 50 ms (a step would saturate the amplifiers); rise time (10 % → 90 % of the
//!   travel of the first sensor's radial displacement), overshoot (largest excursion past the
//!   centre over the start offset, along the offset), peak current;
//! - *unbalance*: constant speed;
//! - *run-up*: the `[runup]` ramp to `end_hz` (default 1.15 × the highest critical speed).
//!
//! The peak of each sensor's radial amplitude through each critical speed `c` is read in
//! `[0.85 c, 1.15 c]`; a critical speed is *passed* when the run went above `1.15 c` (or ended
//! above `c`) with no touchdown while the speed was in that band.

use super::chain::SignalChain;
use super::controller::{ControllerKind, DigitalController, Discretisation};
use super::design::ControlDesign;
use super::engine::{run, RunOptions, RunResult, SpeedProfile, Touchdown};
use super::rotor::NonlinearRotor;
use super::SimError;
use crate::erom::LinearErom;
use crate::fe::FeModel;
use crate::input::RotorSpec;
use serde::Serialize;

/// Which run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scenario {
    Levitation,
    Unbalance { speed_hz: f64 },
    Runup,
}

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
}

/// What a run showed (the JSON of `ambrotor simulate`, per controller).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub controller: ControllerKind,
    pub touchdown: bool,
    pub touchdowns: Vec<Touchdown>,
    pub max_displacement_m: Vec<f64>,
    /// Per AMB, the larger of its two axes.
    pub max_current_a: Vec<f64>,
    pub current_saturated: bool,
    pub peaks: Vec<Peak>,
    pub passed_critical_speeds_hz: Vec<f64>,
    pub levitation: Option<Levitation>,
    /// When the motion ran away (non-finite state), s; the run stopped there.
    pub diverged_at_s: Option<f64>,
    /// The speed at which a sensor displacement first reached the AMB air gap (or became
    /// non-finite): the rotor left the bearing's gap; no critical speed above it is passed.
    pub ran_away_at_hz: Option<f64>,
}

/// A rotor file ready to simulate: the control design, the nonlinear rotor, the chain.
#[derive(Clone, Debug)]
pub struct Simulation {
    pub design: ControlDesign,
    pub rotor: NonlinearRotor,
    pub chain: SignalChain,
    pub sensors: Vec<String>,
    pub ambs: Vec<String>,
    pub runup: SpeedProfile,
    /// Fastest free motion and fastest contact motion retained (Hz), for the inner step.
    pub fastest_hz: (f64, f64),
}

impl Simulation {
    pub fn new(spec: &RotorSpec, model: &FeModel, chain: SignalChain) -> Result<Self, SimError> {
        Self::for_controllers(
            spec,
            model,
            chain,
            &[ControllerKind::Lq, ControllerKind::Lqg],
        )
    }

    /// As [`Simulation::new`], designing beyond the PID only the controllers in `wanted`
    /// ([`ControlDesign::with_controllers`]: a PID run designs no LQ gain or Kalman filter).
    pub fn for_controllers(
        spec: &RotorSpec,
        model: &FeModel,
        chain: SignalChain,
        wanted: &[ControllerKind],
    ) -> Result<Self, SimError> {
        let r = &spec.sim.runup;
        chain.check()?;
        let design =
            ControlDesign::with_controllers(spec, model, None, r.end_hz, 20.0, &chain, wanted)?;
        let axis_sensor = design.axes.iter().map(|a| a.sensor_output).collect();
        let rotor = NonlinearRotor::with_chain(spec, &design.erom, &chain, axis_sensor)?;
        let runup = SpeedProfile {
            start_hz: r.start_hz,
            end_hz: design.end_hz,
            rate_hz_per_s: r.rate_hz_per_s,
        };
        let lin = LinearErom::new(&design.erom);
        let top = lin
            .frequencies(2.0 * std::f64::consts::PI * design.end_hz)
            .map_err(|e| SimError::Invalid(format!("frequencies of the EROM: {e}")))?
            .iter()
            .map(|p| p.0)
            .fold(0.0, f64::max);
        let contact = spec
            .sim
            .backup_bearings
            .iter()
            .filter_map(|b| {
                NonlinearRotor::inverse_mass_at(&design, b.z)
                    .map(|w| (b.stiffness * w).sqrt() / (2.0 * std::f64::consts::PI))
            })
            .fold(0.0, f64::max);
        Ok(Self {
            fastest_hz: (top, contact),
            rotor,
            chain,
            sensors: spec.sensors.iter().map(|s| s.name.clone()).collect(),
            ambs: spec.ambs.iter().map(|a| a.name.clone()).collect(),
            runup,
            design,
        })
    }

    /// The digital controller of a kind (ZOH).
    /// Without an `[[unbalance]]` a run-up or an unbalance run shows nothing: a rotor file
    /// without one runs with an ISO 21940-11 grade G 2.5 unbalance (precision rotors:
    /// turbines, compressors, machine-tool drives) at its heaviest disk (the CG without disks)
    /// for the run-up's end speed. Returns the note that says so, `None` when the file has its
    /// own.
    pub fn with_default_unbalance(
        &mut self,
        spec: &RotorSpec,
        model: &FeModel,
    ) -> Result<Option<String>, SimError> {
        use crate::input::{Unbalance, UnbalanceAmount};
        if !spec.sim.unbalances.is_empty() {
            return Ok(None);
        }
        let z = spec
            .disks
            .iter()
            .max_by(|a, b| a.mass.total_cmp(&b.mass))
            .map_or(model.mass_properties().cg_z_m, |d| d.z);
        let mut with = spec.clone();
        with.sim.unbalances.push(Unbalance {
            z,
            given: UnbalanceAmount::Grade {
                grade: 2.5,
                max_speed_hz: self.runup.end_hz,
            },
            amount: 0.0,
            angle_deg: 0.0,
        });
        let axis_sensor = self.design.axes.iter().map(|a| a.sensor_output).collect();
        self.rotor =
            NonlinearRotor::with_chain(&with, &self.design.erom, &self.chain, axis_sensor)?;
        Ok(Some(format!(
            "no [[unbalance]] in the rotor file: ISO 21940-11 grade G 2.5 for {:.0} Hz at z = {z} m",
            self.runup.end_hz
        )))
    }

    pub fn controller(&self, kind: ControllerKind) -> Result<DigitalController, SimError> {
        let limits = self
            .rotor
            .actuators
            .iter()
            .map(|a| a.current_limit.unwrap_or(f64::INFINITY))
            .collect();
        Ok(
            DigitalController::new(&self.design, kind, &self.chain, Discretisation::Zoh)?
                .with_current_limits(limits),
        )
    }

    /// Default options of a scenario: duration, speed, start offset.
    pub fn options(&self, scenario: Scenario) -> RunOptions {
        let clearance = self
            .rotor
            .backups
            .iter()
            .map(|b| b.clearance)
            .fold(f64::INFINITY, f64::min);
        let (duration_s, speed, offset) = match scenario {
            Scenario::Levitation => (
                0.5,
                SpeedProfile::constant(0.0),
                if clearance.is_finite() {
                    clearance
                } else {
                    0.0
                },
            ),
            Scenario::Unbalance { speed_hz } => (2.0, SpeedProfile::constant(speed_hz), 0.0),
            Scenario::Runup => (self.runup.ramp_time().max(0.1), self.runup, 0.0),
        };
        RunOptions {
            duration_s,
            speed,
            offset: (offset, 0.0),
            lift_ramp_s: if offset != 0.0 { 0.05 } else { 0.0 },
            record_every: 10,
            substeps: None,
        }
    }

    /// Runs a controller.
    pub fn run(
        &mut self,
        ctrl: &mut DigitalController,
        opt: &RunOptions,
        progress: impl FnMut(usize, usize),
    ) -> Result<RunResult, SimError> {
        run(&mut self.rotor, ctrl, opt, self.fastest_hz, progress)
    }

    /// Reads the summary of a run.
    /// The smallest AMB air gap, m (∞ when no AMB gives its magnetic circuit): a sensor
    /// displacement beyond it means the rotor has left the bearing's gap, contact with the
    /// stator or the motion running away, whether or not backup bearings are modelled.
    pub fn air_gap_m(&self) -> f64 {
        self.rotor
            .actuators
            .iter()
            .filter_map(|a| a.circuit.map(|c| c.2))
            .fold(f64::INFINITY, f64::min)
    }

    pub fn summary(&self, kind: ControllerKind, opt: &RunOptions, r: &RunResult) -> Summary {
        let crit = &self.design.critical_speeds_hz;
        let top = r.speed_hz.iter().copied().fold(0.0, f64::max);
        let gap = self.air_gap_m();
        let ran_away_at_hz = (0..r.speed_hz.len())
            .find(|&k| {
                r.amplitude_m
                    .iter()
                    .any(|a| !(a[k].is_finite() && a[k] < gap))
            })
            .map(|k| r.speed_hz[k]);
        let mut peaks = Vec::new();
        let mut passed = Vec::new();
        for &c in crit {
            let (lo, hi) = (0.85 * c, 1.15 * c);
            if top < lo {
                continue;
            }
            for (s, name) in self.sensors.iter().enumerate() {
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
            let speed_at =
                |t: f64| (opt.speed.start_hz + opt.speed.rate_hz_per_s * t).min(opt.speed.end_hz);
            let hit = r.touchdowns.iter().any(|t| {
                let (a, b) = (t.speed_hz, speed_at(t.time_s + t.duration_s));
                a <= hi && b >= lo
            });
            let away = ran_away_at_hz.is_some_and(|v| v <= hi);
            if (top >= hi || top >= c) && !hit && !away && r.diverged_at_s.is_none() {
                passed.push(c);
            }
        }
        let max_current_a = r
            .max_current_a
            .chunks(2)
            .map(|p| p.iter().copied().fold(0.0, f64::max))
            .collect();
        // A levitation starts resting on the backup bearings: the contacts while the reference
        // is still lifting (t < lift_ramp_s) are the lift-off, not touchdowns.
        let touchdowns: Vec<Touchdown> = r
            .touchdowns
            .iter()
            .filter(|t| opt.offset == (0.0, 0.0) || t.time_s >= opt.lift_ramp_s)
            .cloned()
            .collect();
        Summary {
            controller: kind,
            touchdown: !touchdowns.is_empty(),
            touchdowns,
            max_displacement_m: r.max_displacement_m.clone(),
            max_current_a,
            current_saturated: r.current_saturated,
            peaks,
            passed_critical_speeds_hz: passed,
            levitation: (opt.offset.0 != 0.0).then(|| levitation(opt, r)),
            diverged_at_s: r.diverged_at_s,
            ran_away_at_hz,
        }
    }
}

fn levitation(opt: &RunOptions, r: &RunResult) -> Levitation {
    let h = &r.history;
    let x0 = opt.offset.0;
    let (sx, sy) = (&h.sensor_m[0], &h.sensor_m[1]);
    let travel: Vec<f64> = (0..h.len())
        .map(|k| 1.0 - sx[k].hypot(sy[k]) / x0.abs())
        .collect();
    let first = |f: f64| {
        travel
            .iter()
            .position(|&v| v >= f)
            .map_or(f64::NAN, |i| h.time_s[i])
    };
    let overshoot = sx.iter().map(|x| -x * x0.signum()).fold(0.0, f64::max) / x0.abs();
    Levitation {
        rise_time_s: first(0.9) - first(0.1),
        overshoot_percent: 100.0 * overshoot,
        peak_current_a: r.max_current_a.iter().copied().fold(0.0, f64::max),
    }
}
