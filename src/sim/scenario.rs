//! The four runs of a rotor file and what is read from them ([`super::verdict`]):
//!
//! - *levitation*: from rest on the backup bearings to the centre at zero speed, the position
//!   reference falling linearly to the centre in 50 ms (a step would saturate the amplifiers).
//!   A horizontal rotor starts resting at the bottom of the smallest clearance (its weight on
//!   the bearings' stiffness, `δ = W / Σ k`); a vertical one stands on its axial backup leaning
//!   against the radial ones along x (offset c, the largest start a vertical rotor can have);
//!   without backup bearings the start is half the smallest AMB air gap. Rise time (10 % → 90 %
//!   of the travel of the first sensor's radial displacement), overshoot (largest excursion
//!   past the centre over the start offset, along the offset), peak current, lift-off time;
//! - *unbalance*: constant speed, the steady 1× response fitted at the end;
//! - *run-up*: the `[runup]` ramp to `end_hz` (default 1.15 × the highest critical speed);
//! - *drop*: levitated at a constant speed, the amplifiers lose power at
//!   [`DROP_FAULT_S`]; the rotor falls onto its backup bearings and coasts down at a
//!   deceleration (default the `[runup]` rate).
//!
//! A horizontal rotor's weight is carried from the start: the DSP adds to each AMB's y command
//! the static current of the design's static load (`closedloop::gravity`, `i = F / k_i`, which
//! at the centred rotor is exact for the differential law), so it hangs centred at the
//! design's equilibrium currents, with or without integral action.

use super::controller::{ControllerKind, DigitalController};
use super::design::ControlDesign;
use super::engine::{run, RunOptions, RunResult, SpeedProfile};
use super::rotor::NonlinearRotor;
use super::SimError;
use crate::closedloop::Design;
use crate::control::SignalChain;
use crate::erom::{Erom, LinearErom};
use crate::fe::FeModel;
use crate::input::{Orientation, RotorSpec};
use crate::modal::Campbell;

pub use super::verdict::{Drop, Levitation, Peak, Summary};

/// When the amplifiers lose power in a drop, s (the rotor has settled at speed).
pub const DROP_FAULT_S: f64 = 0.05;

/// Which run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scenario {
    Levitation,
    Unbalance {
        speed_hz: f64,
    },
    Runup,
    /// Power loss at `speed_hz`, then a coast-down at `deceleration_hz_per_s` (None: the
    /// `[runup]` rate).
    Drop {
        speed_hz: f64,
        deceleration_hz_per_s: Option<f64>,
    },
}

/// Where the controllers of a simulation come from.
#[derive(Clone, Copy, Debug)]
pub enum Controllers<'a> {
    /// Those of a design of the same rotor file made before on its EROM (a study's,
    /// [`ControlDesign::of_design`]).
    OfDesign(&'a Erom, &'a Design),
    /// Designed for the run ([`ControlDesign::with_controllers`]) on the rotor's open-loop
    /// Campbell diagram ([`ControlDesign::rotor_campbell`]'s; a study's memo entry).
    Designed(&'a Campbell),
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
    /// Per axis, the static current that holds a horizontal rotor's weight (A; empty for a
    /// vertical rotor or one whose static load is not determinate).
    pub static_current_a: Vec<f64>,
    pub orientation: Orientation,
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
    /// ([`ControlDesign::with_controllers`]: a PID run designs no LQ gain or Kalman filter), on
    /// the rotor's open-loop Campbell diagram computed here ([`ControlDesign::rotor_campbell`]:
    /// a simulation on its own; a study hands its own to [`Simulation::with`]).
    pub fn for_controllers(
        spec: &RotorSpec,
        model: &FeModel,
        chain: SignalChain,
        wanted: &[ControllerKind],
    ) -> Result<Self, SimError> {
        chain.check()?;
        let campbell = ControlDesign::rotor_campbell(spec, model)?;
        Self::with(spec, model, chain, wanted, Controllers::Designed(&campbell))
    }

    /// The simulation of the rotor file under `controllers`, designing beyond the PID only the
    /// controllers in `wanted`.
    pub fn with(
        spec: &RotorSpec,
        model: &FeModel,
        chain: SignalChain,
        wanted: &[ControllerKind],
        controllers: Controllers<'_>,
    ) -> Result<Self, SimError> {
        let campbell = match controllers {
            Controllers::OfDesign(erom, d) => {
                return Self::of_design(spec, model, (erom, d), chain, wanted)
            }
            Controllers::Designed(c) => c,
        };
        let r = &spec.sim.runup;
        chain.check()?;
        let design =
            ControlDesign::with_controllers(spec, model, campbell, r.end_hz, 20.0, &chain, wanted)?;
        Self::around(spec, model, chain, design)
    }

    /// As [`Simulation::for_controllers`], the controllers those of `design`, a design of the
    /// same rotor file made before on `erom` (a study's: [`ControlDesign::of_design`]).
    pub fn of_design(
        spec: &RotorSpec,
        model: &FeModel,
        (erom, design): (&Erom, &Design),
        chain: SignalChain,
        wanted: &[ControllerKind],
    ) -> Result<Self, SimError> {
        let end_hz = spec.sim.runup.end_hz;
        chain.check()?;
        let design = ControlDesign::of_design(spec, erom, design, end_hz, 20.0, &chain, wanted)?;
        Self::around(spec, model, chain, design)
    }

    /// The nonlinear rotor of the rotor file around the controllers of `design`.
    fn around(
        spec: &RotorSpec,
        model: &FeModel,
        chain: SignalChain,
        design: ControlDesign,
    ) -> Result<Self, SimError> {
        let r = &spec.sim.runup;
        let axis_sensor = design.axes.iter().map(|a| a.sensor_output).collect();
        let mut rotor = NonlinearRotor::with_chain(spec, &design.erom, &chain, axis_sensor)?;
        rotor.backup_inverse_mass = spec
            .sim
            .backup_bearings
            .iter()
            .map(|b| NonlinearRotor::inverse_mass_at(&design, b.z).unwrap_or(0.0))
            .collect();
        let static_current_a =
            match crate::closedloop::gravity::static_loads(spec, &model.mass_properties()) {
                Ok(loads) if !loads.is_empty() => loads
                    .iter()
                    .flat_map(|l| [0.0, l.control_current_a])
                    .collect(),
                _ => Vec::new(),
            };
        let runup = SpeedProfile {
            start_hz: r.start_hz,
            end_hz: design.end_hz,
            rate_hz_per_s: r.rate_hz_per_s,
        };
        let lin = LinearErom::new(&design.erom);
        let top = lin
            .frequencies(2.0 * std::f64::consts::PI * design.end_hz)
            .map_err(SimError::EromFrequencies)?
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
            static_current_a,
            orientation: spec.orientation,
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
        let inverse_mass = std::mem::take(&mut self.rotor.backup_inverse_mass);
        self.rotor =
            NonlinearRotor::with_chain(&with, &self.design.erom, &self.chain, axis_sensor)?;
        self.rotor.backup_inverse_mass = inverse_mass;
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
            DigitalController::new(&self.design, kind, &self.chain, self.chain.discretisation)?
                .with_current_limits(limits),
        )
    }

    /// The start of a levitation (module doc), m.
    pub fn rest_offset(&self) -> (f64, f64) {
        let b = &self.rotor.backups;
        let clearance = b.iter().map(|b| b.clearance).fold(f64::INFINITY, f64::min);
        if !clearance.is_finite() {
            let g = self.air_gap_m();
            return (if g.is_finite() { 0.5 * g } else { 0.0 }, 0.0);
        }
        if self.orientation == Orientation::Horizontal {
            let w: f64 = self.rotor.weights.iter().sum();
            let k: f64 = b.iter().map(|b| b.stiffness).sum();
            (0.0, -(clearance + w / k))
        } else {
            (clearance, 0.0)
        }
    }

    /// Default options of a scenario: duration, speed, start offset.
    pub fn options(&self, scenario: Scenario) -> RunOptions {
        let mut opt = RunOptions {
            duration_s: 2.0,
            speed: SpeedProfile::constant(0.0),
            offset: (0.0, 0.0),
            lift_ramp_s: 0.0,
            record_every: 10,
            substeps: None,
            power_loss_s: None,
            static_current_a: self.static_current_a.clone(),
        };
        match scenario {
            Scenario::Levitation => {
                opt.duration_s = 0.5;
                opt.offset = self.rest_offset();
                opt.lift_ramp_s = 0.05;
            }
            Scenario::Unbalance { speed_hz } => opt.speed = SpeedProfile::constant(speed_hz),
            Scenario::Runup => {
                opt.duration_s = self.runup.ramp_time().max(0.1);
                opt.speed = self.runup;
                // Every sample: a touchdown's whirl (about a kilohertz) and the orbits through
                // the critical speeds need the controller's rate to be drawn without chords.
                opt.record_every = 1;
            }
            Scenario::Drop {
                speed_hz,
                deceleration_hz_per_s,
            } => {
                let rate = deceleration_hz_per_s.unwrap_or(self.runup.rate_hz_per_s);
                opt.speed = SpeedProfile::coast_down(speed_hz, 0.0, rate);
                opt.power_loss_s = Some(DROP_FAULT_S);
                opt.record_every = 1;
            }
        }
        opt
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

    /// Reads the summary of a run.
    pub fn summary(&self, kind: ControllerKind, opt: &RunOptions, r: &RunResult) -> Summary {
        super::verdict::summary(self, kind, opt, r)
    }
}
