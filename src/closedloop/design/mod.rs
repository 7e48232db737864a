//! The whole control design of paper §5-6 on a rotor file, in stages: EROM → AMB plant → PID
//! tuned to the rigid-mode targets ([`Designer::new`]) → filtered LQ, weight chosen for the target
//! reduction at the critical speeds unless given ([`Designer::choose_weight`]) → the Kalman
//! filter's loop-transfer recovery searched for the PID + LQG targets
//! ([`Designer::choose_recovery`], `closedloop::lqg`) → the LQ gain and Kalman filter scheduled
//! over the speeds ([`Designer::scheduled`]) → closed-loop Campbell,
//! frequency responses at the critical speeds (PID vs PID+LQ, Fig. 10-12; PID and PID + LQG on
//! the loop as built, `exact.rs`), sensitivity (ISO 14839-3) ([`Designer::analyse`]). The
//! numbers of the method are [`DesignOptions`].
//!
//! The LQ gain (and the Kalman filter of the LQG) is *speed-scheduled*: designed on the augmented
//! model at each analysed speed (the spin speed is measured on a real machine). With this rotor's
//! strong gyroscopic split a single gain designed at rest does not hold the elastic modes over
//! 0-400 Hz; `lq` in [`Synthesis`] is the gain at `[controller.lq] design_speed_hz`.

use super::analysis::{closed_loop_modes, log_grid, ClosedLoopMode};
use super::augmented::{axes, Augmented, Axis, AxisPath};
use super::lq::{design_lq, elastic_weights, LqDesign};
use super::lqg::{kalman_filter, Estimator};
use super::radial::{all_lead_lag, axis_loops, paths, AxisLoop};
use super::tuning::{pids_for, tune, TuningError};
use crate::control::{ControllerError, LeadLag, SensorFilter, SignalChain};
use crate::erom::{Erom, EromError, LinearErom};
use crate::fe::FeModel;
pub use crate::input::DesignOptions;
use crate::input::RotorSpec;
use crate::linalg::CareError;
use crate::modal::ModalError;
use crate::plant::{rotor_plant, PlantError, PlantKind};
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;
use std::f64::consts::PI;

mod acceptance;
mod analyses;
mod api617;
pub mod api617_crossings;
mod critical;
mod digital;
mod exact;
mod follow;
mod loop_poles;
mod loop_unstable;
mod low_pass_remedy;
mod lq_as_built;
mod lqg_remedy;
mod notch_remedy;
mod notes;
mod on_amb;
mod parts;
mod recovery;
mod recovery_whole;
mod remedy;
mod rigid;
mod round_off;
mod speed_point;
mod staged;
mod weight;
pub mod whole_campbell;
pub mod whole_rotor;
mod whole_verdict;
pub use acceptance::{
    crossings, lqg_sensitivity, Acceptance, AxisVerdict, ClosedLoopCritical, ControllerVerdict,
    GainTable, LoopController, LoopParts, ScheduledGains,
};
pub use api617::UnbalancePeak;
pub use api617_crossings::Api617Crossings;
pub use critical::CriticalSpeeds;
pub use digital::{DspLaw, SampledCase};
pub use lq_as_built::LqAsBuilt;
pub use lqg_remedy::LqgRecipe;
pub use notes::gain_notes;
pub use on_amb::AmbCampbell;
pub use on_amb::VibrationDesign;
pub use parts::{DesignAnalyses, Synthesis};
pub use remedy::Remedy;
pub use staged::{design_of_synthesis, synthesis_on, SynthesisStage};
pub use weight::WeightChoice;
pub use whole_campbell::MachineCriticals;
pub use whole_rotor::WholeRotor;

/// Why a design failed.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error(transparent)]
    Erom(#[from] EromError),
    #[error(transparent)]
    Plant(#[from] PlantError),
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
    #[error(transparent)]
    Tuning(#[from] TuningError),
    #[error("LQ design: {0}")]
    Care(#[from] CareError),
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error(transparent)]
    Controller(#[from] ControllerError),
    #[error(
        "{at}`operating.max_speed_hz`: {max_speed_hz} Hz is beyond the analysed speeds (up to \
         {top_hz} Hz): the verdicts (stability, API 617 margins) would not cover the operating \
         range; analyse up to at least that speed (--speeds), or check the unit (Hz, not rpm: \
         {max_speed_hz} rpm is {rpm_as_hz:.1} Hz)"
    )]
    OperatingBeyondAnalysis {
        /// `FILE:LINE:COLUMN: ` of the key, empty for a rotor not read from a file.
        at: String,
        max_speed_hz: f64,
        top_hz: f64,
        rpm_as_hz: f64,
    },
    /// A run-up's gain schedule with more speeds than [`crate::sim::design`] allows.
    #[error(
        "a gain schedule to {end_hz} Hz in steps of {step_hz} Hz needs {points} points, more than \
         the limit of {limit}: lower the run-up's end speed (`runup.end_hz`)"
    )]
    ScheduleTooLong {
        end_hz: f64,
        step_hz: f64,
        points: f64,
        limit: usize,
    },
    /// A closed loop assembled with another number of states than its parts have.
    #[error("the {what} has {got} states, not the {expected} of its parts")]
    StateCount {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    /// The eigenvalues of a loop could not be computed.
    #[error("the eigenvalues of {of}: {source}")]
    Eigen {
        of: &'static str,
        source: crate::linalg::error::LinalgError,
    },
    /// A discrete Riccati equation (the DSP's LQ gain or Kalman filter) has no usable solution.
    #[error("{what}: {source}")]
    Dare {
        what: &'static str,
        source: crate::linalg::dare::DareError,
    },
    /// The DSP's gain table holds no speed.
    #[error("the DSP's gain table is empty")]
    EmptyGainTable,
    /// No DSP model was built at a speed the Kalman filter's search asks for.
    #[error("no DSP model at {speed_hz} Hz")]
    NoDspModel { speed_hz: f64 },
    /// The Kalman filter's search has no degree of stability to try.
    #[error("no degree of stability to try for the Kalman filter")]
    NoFilterToTry,
    /// The DSP's augmented model must keep the plant states last.
    #[error("the augmented system does not keep the plant states last")]
    PlantStatesNotLast,
    /// A PID + LQ or PID + LQG analysis without the design's LQ weight and Kalman filter.
    #[error("PID + LQ and PID + LQG need the design's LQ weight and Kalman filter")]
    NoVibrationDesign,
    /// An analysis that runs on the sampled loop only, of a file without a sample rate.
    #[error("{analysis} runs on the sampled loop: give [controller.chain] sample_rate_hz")]
    NeedsSampledLoop { analysis: &'static str },
    /// A loop with no forward mode in the rotor at a cross-coupling (API 617 Level I).
    #[error(
        "the loop has no forward rotor mode at Q = {q_n_per_m:.4e} N/m (share in the rotor ≥ \
         {share})"
    )]
    NoForwardRotorMode { q_n_per_m: f64, share: f64 },
    /// An input the analysis needs is not in the rotor file (its table and what it is).
    #[error("{analysis} needs {needs}")]
    Needs {
        analysis: &'static str,
        needs: &'static str,
    },
    #[error("the thrust axis's force step must be finite, got {step_n} N")]
    ThrustStepNotFinite { step_n: f64 },
    #[error(
        "the thrust loop is statically unstable: k_i k_p = {ki_kp:.4e} N/m does not exceed \
         k_s = {ks:.4e} N/m; raise kp"
    )]
    ThrustStaticallyUnstable { ki_kp: f64, ks: f64 },
}

/// Closed-loop behaviour at one speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SpeedPoint {
    pub speed_hz: f64,
    pub modes: Vec<ClosedLoopMode>,
    pub max_real: f64,
    pub stable: bool,
}

/// Why a response was computed: a reference speed of [`DesignOptions::response_speeds_hz`]
/// (PID alone is the point) or a critical speed (PID vs PID+LQ).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ResponseKind {
    Reference,
    CriticalSpeed,
}

/// Frequency responses (disturbance force at the first AMB, x → its axis sensor, x) at a speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Response {
    pub speed_hz: f64,
    pub kind: ResponseKind,
    /// The input and output signals: `f_<AMB>_x` (N), `<sensor>_x` (m).
    pub input: String,
    pub output: String,
    pub frequency_hz: Vec<f64>,
    /// m/N, PID alone and PID + LQG on the loop as built (module `exact`: the delay and the
    /// sampling exact), PID + LQ on the design model (ideal: full state measured).
    pub pid: Vec<f64>,
    pub lq: Vec<f64>,
    pub lqg: Vec<f64>,
    /// PID alone on the design model (chain by Padé, hold by `T/2`), the reference of the LQ
    /// reductions; absent with an ideal chain (then equal to `pid`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pid_design_model: Option<Vec<f64>>,
}

/// Reduction of one elastic resonance at one critical speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PeakReduction {
    pub critical_speed_hz: f64,
    /// Open-loop (free-free EROM) frequency of the mode at that speed, Hz.
    pub mode_hz: f64,
    /// Peaks (m/N) in the band of the mode: PID alone and PID + LQG on the loop as built, PID
    /// alone and PID + LQ on the design model (equal to the loop's with an ideal chain).
    pub pid_peak: f64,
    pub pid_design_model_peak: f64,
    pub lq_peak: f64,
    pub lqg_peak: f64,
    /// PID + LQ against PID alone, both on the design model, dB.
    pub reduction_db: f64,
    /// PID + LQG against PID alone, both on the loop as built, dB.
    pub lqg_reduction_db: f64,
}

/// A rigid-band change with PID + LQG at one critical speed (peak over `rigid_band_hz`, PID +
/// LQG over PID, dB).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LqgRigidChange {
    pub critical_speed_hz: f64,
    pub change_db: f64,
}

/// Everything the design found: the controller synthesis and its analyses.
#[derive(Clone, Debug)]
pub struct Design {
    pub synthesis: Synthesis,
    pub analyses: DesignAnalyses,
}

/// The tuned loop: the first stage of the design, and what the later stages work on.
pub struct Designer<'a> {
    spec: &'a RotorSpec,
    options: DesignOptions,
    lin: LinearErom,
    pub axes: Vec<Axis>,
    pub filter: SensorFilter,
    pub pids: Vec<LeadLag>,
    pub gains: Vec<f64>,
    pub gains_tuned: bool,
    /// The loop's chain as the rotor file writes it (one axis per entry of `axes`): the DSP's
    /// loop, or the analog loop when the file gives no sample rate.
    pub chain: SignalChain,
    pub loops: Vec<AxisLoop>,
    paths: Vec<AxisPath>,
    /// The rotor mass (EROM target), kg.
    mass_kg: f64,
    /// `(μ_r, ω_r)` of the retained elastic modes, kg and rad/s.
    elastic: Vec<(f64, f64)>,
    /// The DSP's tables at the grid speeds PID + LQG has been read between (`exact.rs`).
    grid_ends: crate::linalg::memo::BitsMemo<exact::GridEnd>,
}

/// The AMB plant at rest, its axes and the sensor filter: what the tuning and the loops start
/// from.
struct AtRest {
    lin: LinearErom,
    plant0: StateSpace,
    axes: Vec<Axis>,
    filter: SensorFilter,
    chain: SignalChain,
}

impl AtRest {
    fn new(spec: &RotorSpec, erom: &Erom) -> Result<Self, DesignError> {
        super::tuning::check_axes(spec)?;
        let lin = LinearErom::new(erom);
        let plant0 = rotor_plant(&lin, spec, 0.0, PlantKind::Amb)?;
        let axes = axes(&plant0, spec)?;
        let filter = SensorFilter {
            omega_rad_s: 2.0 * PI * spec.controller.filter.frequency_hz,
            damping_ratio: spec.controller.filter.damping,
        };
        Ok(Self {
            lin,
            plant0,
            axes,
            filter,
            chain: SignalChain::as_written(spec)?,
        })
    }
}

impl Designer<'_> {
    /// The augmented system of the design model (the loops as built, chain blocks included) at
    /// `speed_hz`.
    pub fn augmented(&self, speed_hz: f64) -> Result<Augmented, DesignError> {
        let plant = rotor_plant(&self.lin, self.spec, 2.0 * PI * speed_hz, PlantKind::Amb)?;
        Ok(Augmented::from_paths(&plant, &self.axes, &self.paths)?)
    }

    fn point(&self, speed_hz: f64, a: &Mat<f64>) -> Result<SpeedPoint, DesignError> {
        let (modes, max_re) = closed_loop_modes(a)?;
        Ok(SpeedPoint {
            speed_hz,
            modes,
            max_real: max_re,
            stable: max_re < 0.0,
        })
    }

    /// Elastic mode frequencies of the free-free EROM at a speed (Hz).
    fn elastic_modes(&self, speed_hz: f64) -> Result<Vec<f64>, DesignError> {
        let f1 = self.elastic.first().map_or(0.0, |e| e.1) / (2.0 * PI);
        Ok(self
            .lin
            .frequencies(2.0 * PI * speed_hz)?
            .iter()
            .map(|p| p.0)
            .filter(|&f| f > 0.5 * f1)
            .collect())
    }
}

/// |y / f| of a closed loop from its first disturbance input (the first AMB's x force) to its
/// first axis sensor signal.
pub(super) fn respond(closed: StateSpace, hz: &[f64]) -> Result<Vec<f64>, DesignError> {
    Ok(super::lqg::siso_magnitude(&closed, 0, 0, hz)?)
}

fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
}

/// The design with the options of the rotor file (`[controller.design]`). `speeds_hz`: the speed
/// grid of the closed-loop Campbell diagram.
pub fn design(spec: &RotorSpec, model: &FeModel, speeds_hz: &[f64]) -> Result<Design, DesignError> {
    let erom = Erom::identify_checked(spec, model)?;
    critical::design_alone(spec, model, &erom, speeds_hz, &spec.controller.design)
}

impl<'a> Designer<'a> {
    /// Stage 1: the AMB plant at rest, its axes, the filter and the PIDs (gains tuned to the
    /// rigid-mode targets unless given).
    pub fn new(
        spec: &'a RotorSpec,
        erom: &Erom,
        options: &DesignOptions,
    ) -> Result<Designer<'a>, DesignError> {
        crate::computations::count_design();
        let rest = AtRest::new(spec, erom)?;
        let (gains, tuned) = match &spec.controller.pid.gains {
            Some(g) => (g.clone(), false),
            None if all_lead_lag(spec) => {
                let (axes, filter, chain) = (&rest.axes, &rest.filter, &rest.chain);
                let paths_for = |g: &[f64]| {
                    axis_loops(spec, axes, chain, filter, g)
                        .and_then(|l| paths(&l))
                        .ok()
                };
                let g = tune(&rest.plant0, axes, &paths_for, spec, erom.target.mass_kg)?;
                (g, true)
            }
            None => (Vec::new(), false),
        };
        Self::assemble(spec, erom, options, rest, gains, tuned)
    }

    /// Stage 1 with the PID gains `gains` of a design made before (`tuned`: they were tuned):
    /// no tuning and no design of its own, the same loop as that design's
    /// ([`Designer::new`] on the same rotor file found these gains).
    pub fn with_gains(
        spec: &'a RotorSpec,
        erom: &Erom,
        options: &DesignOptions,
        gains: Vec<f64>,
        tuned: bool,
    ) -> Result<Designer<'a>, DesignError> {
        let rest = AtRest::new(spec, erom)?;
        Self::assemble(spec, erom, options, rest, gains, tuned)
    }

    /// [`Designer::with_gains`] with the options and PID gains of a design's synthesis: the
    /// loop that design was made on.
    pub fn of_synthesis(
        spec: &'a RotorSpec,
        erom: &Erom,
        synthesis: &Synthesis,
    ) -> Result<Designer<'a>, DesignError> {
        let (options, gains) = (&synthesis.options, synthesis.gains.clone());
        Self::with_gains(spec, erom, options, gains, synthesis.gains_tuned)
    }

    fn assemble(
        spec: &'a RotorSpec,
        erom: &Erom,
        options: &DesignOptions,
        rest: AtRest,
        gains: Vec<f64>,
        tuned: bool,
    ) -> Result<Designer<'a>, DesignError> {
        let AtRest {
            lin,
            axes,
            filter,
            chain,
            ..
        } = rest;
        let loops = axis_loops(spec, &axes, &chain, &filter, &gains)?;
        let paths = paths(&loops)?;
        let pids = if all_lead_lag(spec) {
            pids_for(&spec.controller.pid, &axes, &gains)
        } else {
            Vec::new()
        };
        let elastic: Vec<(f64, f64)> = erom
            .modes
            .iter()
            .map(|m| (m.modal_mass_kg, m.omega_rad_s))
            .collect();
        Ok(Designer {
            spec,
            options: options.clone(),
            lin,
            axes,
            filter,
            pids,
            gains,
            gains_tuned: tuned,
            chain,
            loops,
            paths,
            mass_kg: erom.target.mass_kg,
            elastic,
            grid_ends: exact::grid_ends_memo(),
        })
    }

    fn response_grid(&self) -> Vec<f64> {
        let [a, b] = self.options.response_grid_hz;
        log_grid(a, b, self.options.response_points)
    }

    pub(super) fn lq_at(&self, a: &Augmented, w: f64) -> Result<LqDesign, DesignError> {
        let weights = elastic_weights(a, &self.elastic)?;
        Ok(design_lq(
            a,
            &weights,
            w,
            self.spec.controller.lq.input_weight,
        )?)
    }

    /// Stage 3: the LQ gain and the Kalman gain (noise model `est`) scheduled at the speed of `a`.
    pub fn scheduled(
        &self,
        a: &Augmented,
        weight: f64,
        est: &Estimator,
    ) -> Result<(Mat<f64>, Mat<f64>), DesignError> {
        let k = self.lq_at(a, weight)?.k;
        Ok((k, kalman_filter(a, est)?.l))
    }

    /// Stage 4: the closed-loop analyses with the chosen weight, on the design model only.
    pub fn analyse(
        self,
        crit: &CriticalSpeeds,
        weight: WeightChoice,
        speeds_hz: &[f64],
    ) -> Result<Design, DesignError> {
        self.analyse_on(None, crit, weight, speeds_hz)
    }

    /// Stage 4 with the whole-rotor verdicts on `model` when given (`whole_rotor.rs`): the
    /// synthesis ([`Designer::synthesize`]) and its analyses ([`Designer::analyse_synthesis`]).
    pub fn analyse_on(
        self,
        model: Option<&FeModel>,
        crit: &CriticalSpeeds,
        weight: WeightChoice,
        speeds_hz: &[f64],
    ) -> Result<Design, DesignError> {
        let synthesis = self.synthesize(crit, weight)?;
        self.analyse_synthesis(model, crit, synthesis, speeds_hz)
    }

    /// The controller synthesis with the chosen weight: the LQ gain at the design speed, the
    /// Kalman filter's recovery searched at the critical speeds `crit`, the loops as built.
    pub fn synthesize(
        &self,
        crit: &CriticalSpeeds,
        weight: WeightChoice,
    ) -> Result<Synthesis, DesignError> {
        let aug0 = self.augmented(0.0)?;
        let (_, rigid_band_hz) = self.rigid_band(&aug0)?;
        let syn = self.synthesis(crit, weight.weight, rigid_band_hz)?;
        Ok(Synthesis {
            options: self.options.clone(),
            law: crate::control::radial_law_name(self.spec),
            axes: self.axes.clone(),
            filter: self.filter.clone(),
            pids: self.pids.clone(),
            gains: self.gains.clone(),
            gains_tuned: self.gains_tuned,
            loops: self.loops.clone(),
            rigid_targets_hz: self.spec.controller.pid.rigid_targets_hz,
            lq: syn.lq,
            weight,
            lq_problem: syn.lq_problem,
            kalman: syn.kalman,
            kalman_residual: syn.kalman_residual,
            recovery: syn.recovery,
            critical_speeds_hz: crit.speeds_hz.clone(),
            rigid_band_hz,
        })
    }

    /// The closed-loop analyses of `synthesis` (made on this loop at the critical speeds
    /// `crit`) over `speeds_hz`, with the whole-rotor verdicts on `model` when given.
    pub fn analyse_synthesis(
        self,
        model: Option<&FeModel>,
        crit: &CriticalSpeeds,
        synthesis: Synthesis,
        speeds_hz: &[f64],
    ) -> Result<Design, DesignError> {
        let w = synthesis.weight.weight;
        let est = synthesis.recovery.estimator;
        let aug0 = self.augmented(0.0)?;
        let (rigid_modes_hz, rigid_band_hz) = self.rigid_band(&aug0)?;
        let (campbell, gains) = self.campbells(speeds_hz, w, &est)?;
        let resp = self.responses_at(crit, rigid_band_hz, w, &est)?;
        let sens = self.sensitivities(&aug0, crit, &resp.crit_k, w)?;
        let notes = gain_notes(self.spec, &self.gains, &self.options);
        let gains = ScheduledGains {
            dsp: self.dsp_gain_table(&gains, w, &est)?,
            design: gains,
        };
        let [pid, lq, lqg] = &campbell;
        let mut acceptance = self.acceptance(crit, w, &est, speeds_hz, [pid, lq, lqg], &gains)?;
        let whole_rotor = model
            .map(|m| self.whole_rotor(m, speeds_hz, &gains.dsp, &LqgRecipe::new(w, est)))
            .transpose()?;
        let lq_as_built = self.lq_as_built(speeds_hz, w, lq)?;
        let critical = self.machine_criticals(crit, &acceptance, &gains.dsp)?;
        let api617_crossings = Api617Crossings::of(
            &critical,
            [
                &acceptance.api617,
                &acceptance.api617_lq,
                &acceptance.api617_lqg,
            ],
            self.spec.operating.as_ref(),
        );
        let top = speeds_hz.iter().copied().fold(0.0, f64::max);
        let api617_crossings =
            self.with_control_currents(api617_crossings, top, &gains.dsp, crit.rotor.as_ref())?;
        let flags = (whole_rotor.as_ref(), lq_as_built.as_ref());
        let api617_crossings = loop_unstable::mark(&mut acceptance, api617_crossings, flags);
        let [campbell_pid, campbell_lq, campbell_lqg] = campbell;
        Ok(Design {
            synthesis,
            analyses: DesignAnalyses {
                acceptance,
                critical,
                api617_crossings,
                rigid_modes_hz,
                campbell_pid,
                campbell_lq,
                campbell_lqg,
                responses: resp.responses,
                reductions: resp.reductions,
                rigid_change_db: resp.rigid_change_db,
                lqg_rigid_change_db: resp.lqg_rigid_change_db,
                sensitivity_pid: sens.pid,
                sensitivity_lq: sens.lq,
                sensitivity_hz: sens.hz,
                sensitivity_curves: sens.curves,
                notes,
                whole_rotor,
                lq_as_built,
            },
        })
    }
}
