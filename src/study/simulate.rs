//! The time simulation of a rotor file as a study result ([`crate::study::Study::simulate`]):
//! the nonlinear rotor on its nonlinear AMBs under each digital controller asked for (PID alone,
//! PID + LQ, PID + LQG), in one scenario (levitation, unbalance at a constant speed, run-up,
//! drop), on the loop as built (the study's chain, or another sample rate when asked).
//!
//! Per controller one typed result ([`ControllerRun`]): the run's summary (touchdowns, largest
//! displacement and current, current beyond the bias, peaks and critical speeds passed, the
//! verdict in words), its wall time, and its 1× read-out ([`crate::study::steady`]): at the end
//! of a constant-speed run the steady fit over whole revolutions (none when the loop as built
//! is unstable at that speed: it holds no steady state); along a ramp the fits over windows of
//! [`WINDOW_REVS`] revolutions. The critical speeds a run is judged on are the closed-loop
//! crossings with 1× of each controller's loop as built inside a rising ramp's speed range
//! ([`crate::sim::ControlDesign::machine_criticals`]); a constant-speed run or a coast-down
//! traverses none and none is searched. The document `ambrotor simulate --json` prints is the serde of
//! [`SimulationStudy`].

use super::rejection::WINDOW_REVS;
use super::steady::SteadyOneX;
use super::{Study, StudyError};
use crate::sim::verdict::AsBuilt;
use crate::sim::{
    ControllerKind, Controllers, DigitalController, RunOptions, RunResult, Scenario, SignalChain,
    Simulation, Summary,
};
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};
use std::time::Instant;

/// What is simulated.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationRequest {
    pub scenario: Scenario,
    /// The controllers run, in this order.
    pub controllers: Vec<ControllerKind>,
    /// Another sample rate than the loop as built's, Hz.
    pub sample_rate_hz: Option<f64>,
    /// Duration, s (None: the scenario's, [`Simulation::options`]).
    pub duration_s: Option<f64>,
    /// Inner RK4 steps per controller sample (None: from the fastest motion retained).
    pub substeps: Option<usize>,
    /// Run the DSP with the rotor file's `[controller.unbalance_rejection]`.
    pub rejection: bool,
}

impl SimulationRequest {
    /// `scenario` under `controllers`, everything else as the rotor file says.
    pub fn new(scenario: Scenario, controllers: Vec<ControllerKind>) -> Self {
        SimulationRequest {
            scenario,
            controllers,
            sample_rate_hz: None,
            duration_s: None,
            substeps: None,
            rejection: false,
        }
    }
}

/// One controller's run (module doc); its JSON is the summary's with the wall time and the 1×
/// read-out beside it.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerRun {
    #[serde(flatten)]
    pub summary: Summary,
    pub wall_time_s: f64,
    /// The steady 1× fit at the end of a constant-speed run above rest (`Some(None)`: the loop
    /// as built is unstable there, nothing is fitted); absent for other runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_1x: Option<Option<SteadyOneX>>,
    /// The 1× against speed along a ramp (windows of [`WINDOW_REVS`] revolutions).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub one_x: Option<Vec<SteadyOneX>>,
    /// The time histories (the figures and CSV files; not in the JSON).
    #[serde(skip)]
    pub result: RunResult,
}

impl ControllerRun {
    pub fn kind(&self) -> ControllerKind {
        self.summary.controller
    }
}

/// The runs, in the JSON under each controller's name.
#[derive(Clone, Debug)]
pub struct Runs(pub Vec<ControllerRun>);

impl Serialize for Runs {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for r in &self.0 {
            m.serialize_entry(r.kind().name(), r)?;
        }
        m.end()
    }
}

/// A simulation of one scenario under each controller asked for (module doc).
#[derive(Clone, Debug, Serialize)]
pub struct SimulationStudy {
    /// The note of the grade G 2.5 unbalance put in when the file has none.
    pub default_unbalance: Option<String>,
    #[serde(flatten)]
    pub runs: Runs,
    /// Samples, RK4 steps per sample (free and near the backup bearings) and the inner step
    /// (s) of the last run.
    pub steps: usize,
    pub inner_step_s: f64,
    pub substeps: usize,
    pub substeps_contact: usize,
    pub sample_rate_hz: f64,
    pub chain: SignalChain,
    pub duration_s: f64,
    /// The speeds the LQ is designed for ([`crate::study::DesignSummary::critical_speeds_hz`]),
    /// JSON key `lq_target_speeds_hz`; the machine's critical speeds are each run's crossings.
    #[serde(rename = "lq_target_speeds_hz")]
    pub critical_speeds_hz: Vec<f64>,
    pub sensors: Vec<String>,
    pub ambs: Vec<String>,
    pub fastest_free_motion_hz: f64,
    pub fastest_contact_motion_hz: f64,
    /// The simulation the runs were made on and its options (the figures' axes and limits).
    #[serde(skip)]
    pub simulation: Simulation,
    #[serde(skip)]
    pub options: RunOptions,
}

impl Study {
    /// The study's signal chain as built, at `sample_rate_hz` when given.
    pub fn signal_chain(&self, sample_rate_hz: Option<f64>) -> Result<SignalChain, StudyError> {
        let chain = SignalChain::from_spec(&self.spec).map_err(crate::sim::SimError::from)?;
        Ok(match sample_rate_hz {
            Some(f) => chain.with_sample_rate(f),
            None => chain,
        })
    }

    /// The simulation of `req` ([`SimulationStudy`]); `progress(kind, done, total)` per
    /// controller sample.
    pub fn simulate(
        &self,
        req: &SimulationRequest,
        mut progress: impl FnMut(ControllerKind, usize, usize),
    ) -> Result<SimulationStudy, StudyError> {
        if req.rejection && self.spec.controller.radial.unbalance_rejection.is_none() {
            return Err(StudyError::NoUnbalanceRejection {
                rotor: self.spec.name.clone(),
            });
        }
        let (spec, model) = (&self.spec, self.model());
        let chain = self.signal_chain(req.sample_rate_hz)?;
        // A rate the chain refuses is refused before anything is designed.
        let sample_rate_hz = chain.dsp_rate_hz().map_err(crate::sim::SimError::from)?;
        let campbell = self.rotor_campbell()?;
        let on = Controllers::Designed(&campbell);
        let mut sim = Simulation::with(spec, model, chain.clone(), &req.controllers, on)?;
        let default_unbalance = match req.scenario {
            Scenario::Levitation => None,
            _ => sim.with_default_unbalance(spec, model)?,
        };
        let mut opt = sim.options(req.scenario);
        if let Some(d) = req.duration_s {
            opt.duration_s = d;
        }
        opt.record_every = 1;
        opt.substeps = req.substeps.or(opt.substeps);
        (sim.design).search_crossings(spec, model, &req.controllers, &opt.speed)?;
        let judge = self.run_verdicts(&sim, &opt)?;
        let mut runs = Vec::new();
        for &kind in &req.controllers {
            let mut ctrl = sim.controller(kind)?;
            if req.rejection {
                ctrl = crate::sim::notch::with_file_rejection(&sim, spec, ctrl)?;
            }
            let on = (&mut sim, &judge);
            runs.push(self.run_one(on, ctrl, &opt, |k, n| progress(kind, k, n))?);
        }
        let last = &runs.last().expect("at least one controller").result;
        Ok(SimulationStudy {
            default_unbalance,
            steps: last.steps,
            inner_step_s: last.inner_step_s,
            substeps: last.substeps,
            substeps_contact: last.substeps_contact,
            sample_rate_hz,
            chain,
            duration_s: opt.duration_s,
            critical_speeds_hz: sim.design.critical_speeds_hz.clone(),
            sensors: sim.sensors.clone(),
            ambs: sim.ambs.clone(),
            fastest_free_motion_hz: sim.fastest_hz.0,
            fastest_contact_motion_hz: sim.fastest_hz.1,
            runs: Runs(runs),
            simulation: sim,
            options: opt,
        })
    }

    /// One controller's run, its summary, wall time and 1× read-out.
    fn run_one(
        &self,
        (sim, judge): (&mut Simulation, &AsBuilt),
        mut ctrl: DigitalController,
        opt: &RunOptions,
        progress: impl FnMut(usize, usize),
    ) -> Result<ControllerRun, StudyError> {
        let kind = ctrl.kind;
        let start = Instant::now();
        let r = sim.run(&mut ctrl, opt, progress)?;
        let wall_time_s = start.elapsed().as_secs_f64();
        let summary = crate::sim::verdict::summary_as_built(sim, judge, kind, opt, &r);
        let (steady_1x, one_x) = one_x(sim, &self.spec, opt, &r, &summary);
        Ok(ControllerRun {
            summary,
            wall_time_s,
            steady_1x,
            one_x,
            result: r,
        })
    }
}

type OneX = (Option<Option<SteadyOneX>>, Option<Vec<SteadyOneX>>);

/// The 1× read-out of a run (module doc): the steady fit at the end of a constant-speed run
/// above rest, the windows along a ramp, nothing else.
fn one_x(
    sim: &Simulation,
    spec: &crate::input::RotorSpec,
    opt: &RunOptions,
    r: &RunResult,
    s: &Summary,
) -> OneX {
    let h = &r.history;
    if opt.speed.rate_hz_per_s != 0.0 {
        return (None, Some(SteadyOneX::windows(sim, spec, h, WINDOW_REVS)));
    }
    if opt.speed.start_hz <= 0.0 {
        return (None, None);
    }
    let unstable = s.loop_at_speed.as_ref().is_some_and(|l| !l.stable);
    let fit = (!unstable)
        .then(|| SteadyOneX::at_end(sim, spec, h, f64::INFINITY))
        .flatten();
    (Some(fit), None)
}
