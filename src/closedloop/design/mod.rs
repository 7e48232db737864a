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
//! 0-400 Hz; `lq` in [`Design`] is the gain at `[controller.lq] design_speed_hz`.

use super::analysis::{
    closed_loop_modes, distinct, log_grid, peak_in, sensitivity, ClosedLoopMode,
};
use super::augmented::{axes, Augmented, Axis, AxisPath};
use super::lq::{design_lq, elastic_weights, lq_problem, lqg_closed, LqDesign};
use super::lqg::{kalman_filter, Estimator, RecoveryChoice};
use super::radial::{all_lead_lag, axis_loops, paths, AxisLoop};
use super::tuning::{pids_for, tune, TuningError};
use crate::control::{ControllerError, LeadLag, SensorFilter};
use crate::erom::{Erom, EromError, LinearErom};
use crate::fe::FeModel;
pub use crate::input::DesignOptions;
use crate::input::RotorSpec;
use crate::linalg::CareError;
use crate::modal::{Campbell, ModalError, ModalOptions};
use crate::plant::{rotor_plant, PlantError, PlantKind};
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;
use std::f64::consts::PI;

mod acceptance;
mod api617;
mod digital;
mod exact;
mod notes;
mod on_amb;
mod recovery;
mod remedy;
mod round_off;
mod weight;
pub mod whole_campbell;
pub mod whole_rotor;
mod whole_verdict;
pub use acceptance::{
    crossings, lqg_sensitivity, Acceptance, AxisVerdict, ClosedLoopCritical, ControllerVerdict,
    GainTable, LoopController, LoopParts, ScheduledGains,
};
pub use api617::UnbalancePeak;
pub use digital::{DspLaw, SampledCase, SampledLoop};
pub use notes::gain_notes;
pub use on_amb::VibrationDesign;
pub use remedy::Remedy;
pub use weight::WeightChoice;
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
        "[operating] max_speed_hz = {max_speed_hz} Hz is beyond the analysed speeds (up to \
         {top_hz} Hz): the verdicts (stability, API 617 margins) would not cover the operating \
         range; analyse up to at least that speed (--speeds), or check the unit (Hz, not rpm: \
         {max_speed_hz} rpm is {rpm_as_hz:.1} Hz)"
    )]
    OperatingBeyondAnalysis {
        max_speed_hz: f64,
        top_hz: f64,
        rpm_as_hz: f64,
    },
    #[error("{0}")]
    Invalid(String),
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

/// Everything the design found.
#[derive(Clone, Debug)]
pub struct Design {
    pub options: DesignOptions,
    pub axes: Vec<Axis>,
    pub filter: SensorFilter,
    /// The lead-lags of eq. 27 per axis (empty unless every AMB has `kind = "leadlag"`).
    pub pids: Vec<LeadLag>,
    pub gains: Vec<f64>,
    pub gains_tuned: bool,
    /// The loop of each axis as built: controller of `[controller] kind` and signal chain.
    pub loops: Vec<AxisLoop>,
    /// Margins, ISO 14839-3, API 617 and the closed-loop critical speeds (`acceptance.rs`).
    pub acceptance: Acceptance,
    /// The rigid-mode targets of the tuning (`[controller.pid] rigid_targets_hz`), Hz.
    pub rigid_targets_hz: [f64; 2],
    pub lq: LqDesign,
    pub kalman: Mat<f64>,
    pub kalman_residual: f64,
    pub critical_speeds_hz: Vec<f64>,
    pub rigid_modes_hz: Vec<f64>,
    pub campbell_pid: Vec<SpeedPoint>,
    pub campbell_lq: Vec<SpeedPoint>,
    pub campbell_lqg: Vec<SpeedPoint>,
    pub responses: Vec<Response>,
    pub reductions: Vec<PeakReduction>,
    /// Change of the rigid-mode response with LQ, per critical speed: peak over the band of the
    /// rigid modes (`rigid_band_hz`), PID+LQ over PID, dB (negative: LQ lowers it).
    pub rigid_change_db: Vec<(f64, f64)>,
    /// The same with PID + LQG.
    pub lqg_rigid_change_db: Vec<LqgRigidChange>,
    /// The Kalman filter's noise model (loop-transfer recovery searched, `closedloop::lqg`).
    pub recovery: RecoveryChoice,
    /// [`DesignOptions::rigid_band`] times the lowest and highest closed-loop rigid modes at rest.
    pub rigid_band_hz: [f64; 2],
    /// Largest |S| per axis over rest and the critical speeds, PID and PID+LQ.
    pub sensitivity_pid: Vec<f64>,
    pub sensitivity_lq: Vec<f64>,
    /// |S| per axis at rest over `sensitivity_hz` (PID+LQ), for the plot.
    pub sensitivity_hz: Vec<f64>,
    pub sensitivity_curves: Vec<Vec<f64>>,
    pub weight: WeightChoice,
    /// What the user should know about the result (gains that saturate, inputs left unused).
    pub notes: Vec<String>,
    /// The LQ problem `(A, B, Q, R)` at the design speed (for cross-checks, e.g. with scipy).
    pub lq_problem: [Mat<f64>; 4],
    /// The verdicts of PID and PID + LQG on the whole flexible rotor (`whole_rotor.rs`); None
    /// when the design was analysed without the FE model ([`Designer::analyse`]).
    pub whole_rotor: Option<WholeRotor>,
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
    pub loops: Vec<AxisLoop>,
    paths: Vec<AxisPath>,
    /// The rotor mass (EROM target), kg.
    mass_kg: f64,
    /// `(μ_r, ω_r)` of the retained elastic modes, kg and rad/s.
    elastic: Vec<(f64, f64)>,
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
    design_with(spec, model, &erom, speeds_hz, &spec.controller.design)
}

/// The design on an identified EROM, with explicit options.
pub fn design_with(
    spec: &RotorSpec,
    model: &FeModel,
    erom: &Erom,
    speeds_hz: &[f64],
    options: &DesignOptions,
) -> Result<Design, DesignError> {
    check_operating_range(spec, speeds_hz)?;
    let d = Designer::new(spec, erom, options)?;
    let critical = d.critical_speeds_hz(model, speeds_hz)?;
    let weight = d.choose_weight(&critical)?;
    d.analyse_on(Some(model), &critical, weight, speeds_hz)
}

/// The design on an identified EROM whose critical speeds are the elastic 1× crossings of
/// `campbell`, an open-loop Campbell diagram of the supported FE model on
/// [`Designer::critical_speed_grid`] (computed once by the caller, e.g. a study, and shared
/// with its other users).
pub fn design_on(
    spec: &RotorSpec,
    model: &FeModel,
    erom: &Erom,
    campbell: &Campbell,
    speeds_hz: &[f64],
    options: &DesignOptions,
) -> Result<Design, DesignError> {
    check_operating_range(spec, speeds_hz)?;
    let d = Designer::new(spec, erom, options)?;
    let critical = d.critical_speeds_at(Designer::elastic_critical_speeds(campbell))?;
    let weight = d.choose_weight(&critical)?;
    d.analyse_on(Some(model), &critical, weight, speeds_hz)
}

/// Refuses an operating range beyond the analysed speeds (the verdicts would not cover it).
fn check_operating_range(spec: &RotorSpec, speeds_hz: &[f64]) -> Result<(), DesignError> {
    let top_hz = speeds_hz.iter().copied().fold(0.0, f64::max);
    match &spec.operating {
        Some(r) if r.max_speed_hz > top_hz => Err(DesignError::OperatingBeyondAnalysis {
            max_speed_hz: r.max_speed_hz,
            top_hz,
            rpm_as_hz: r.max_speed_hz / 60.0,
        }),
        _ => Ok(()),
    }
}

/// The critical speeds and what the weight search and the analysis need at each.
pub struct CriticalSpeeds {
    pub speeds_hz: Vec<f64>,
    augmented: Vec<Augmented>,
    /// Elastic mode frequencies of the free-free EROM at each critical speed, Hz.
    modes_hz: Vec<Vec<f64>>,
    /// PID responses at each critical speed.
    pid: Vec<Vec<f64>>,
    hz: Vec<f64>,
}

impl<'a> Designer<'a> {
    /// Stage 1: the AMB plant at rest, its axes, the filter and the PIDs (gains tuned to the
    /// rigid-mode targets unless given).
    pub fn new(
        spec: &'a RotorSpec,
        erom: &Erom,
        options: &DesignOptions,
    ) -> Result<Designer<'a>, DesignError> {
        super::tuning::check_axes(spec)?;
        let lin = LinearErom::new(erom);
        let plant0 = rotor_plant(&lin, spec, 0.0, PlantKind::Amb)?;
        let axes = axes(&plant0, spec)?;
        let filter = SensorFilter {
            omega_rad_s: 2.0 * PI * spec.controller.filter.frequency_hz,
            damping_ratio: spec.controller.filter.damping,
        };
        let lead_lag = all_lead_lag(spec);
        let (gains, tuned) = match &spec.controller.pid.gains {
            Some(g) => (g.clone(), false),
            None if lead_lag => {
                let paths_for = |g: &[f64]| {
                    axis_loops(spec, &axes, &filter, g)
                        .and_then(|l| paths(&l))
                        .ok()
                };
                let g = tune(&plant0, &axes, &paths_for, spec, erom.target.mass_kg)?;
                (g, true)
            }
            None => (Vec::new(), false),
        };
        let loops = axis_loops(spec, &axes, &filter, &gains)?;
        let paths = paths(&loops)?;
        let pids = if lead_lag {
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
            loops,
            paths,
            mass_kg: erom.target.mass_kg,
            elastic,
        })
    }

    fn response_grid(&self) -> Vec<f64> {
        let [a, b] = self.options.response_grid_hz;
        log_grid(a, b, self.options.response_points)
    }

    /// The speeds of the open-loop Campbell diagram whose 1× crossings are the design's critical
    /// speeds: 0 to the top of `speeds_hz` in steps of about `critical_speed_step_hz`.
    pub fn critical_speed_grid(options: &DesignOptions, speeds_hz: &[f64]) -> Vec<f64> {
        let speed_max = speeds_hz.iter().copied().fold(0.0, f64::max);
        campbell_grid(speed_max, options.critical_speed_step_hz)
    }

    /// The elastic critical speeds of the supported FE model up to the top of `speeds_hz`, with the
    /// PID responses there.
    pub fn critical_speeds_hz(
        &self,
        model: &FeModel,
        speeds_hz: &[f64],
    ) -> Result<CriticalSpeeds, DesignError> {
        let grid = Self::critical_speed_grid(&self.options, speeds_hz);
        let campbell = Campbell::compute(model, &grid, &ModalOptions::default(), None)?;
        self.critical_speeds_at(Self::elastic_critical_speeds(&campbell))
    }

    /// The 1× crossings of the elastic branches of an open-loop Campbell diagram, Hz.
    pub fn elastic_critical_speeds(campbell: &Campbell) -> Vec<f64> {
        campbell
            .critical_speeds
            .iter()
            .filter(|c| !c.rigid)
            .map(|c| c.speed_hz)
            .collect()
    }

    /// What the weight search and the analysis need at the critical speeds `speeds` (Hz): the
    /// design model, the free-free EROM's elastic modes and PID alone's response at each.
    pub fn critical_speeds_at(&self, speeds: Vec<f64>) -> Result<CriticalSpeeds, DesignError> {
        let hz = self.response_grid();
        let augmented: Vec<Augmented> = speeds
            .iter()
            .map(|&s| self.augmented(s))
            .collect::<Result<_, _>>()?;
        let modes_hz = speeds
            .iter()
            .map(|&s| self.elastic_modes(s))
            .collect::<Result<_, _>>()?;
        let pid = self.pid_responses(&speeds, &augmented, &hz)?;
        Ok(CriticalSpeeds {
            speeds_hz: speeds,
            augmented,
            modes_hz,
            pid,
            hz,
        })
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

    /// The two lowest closed-loop (rigid) modes of the PID loop at rest (`aug0`, the augmented
    /// system at rest), Hz, and the band of the rigid modes
    /// `[rigid_band[0] × lowest, rigid_band[1] × highest]` the LQ and LQG must leave alone.
    pub fn rigid_band(&self, aug0: &Augmented) -> Result<(Vec<f64>, [f64; 2]), DesignError> {
        let rest = closed_loop_modes(&aug0.closed(None))?.0;
        let floor = 0.25 * self.spec.controller.pid.rigid_targets_hz[0];
        let rigid_modes_hz: Vec<f64> = distinct(&rest)
            .iter()
            .filter(|m| m.frequency_hz > floor)
            .take(2)
            .map(|m| m.frequency_hz)
            .collect();
        let band = [
            self.options.rigid_band[0] * rigid_modes_hz.first().copied().unwrap_or(0.0),
            self.options.rigid_band[1] * rigid_modes_hz.last().copied().unwrap_or(0.0),
        ];
        Ok((rigid_modes_hz, band))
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

    /// Stage 4 with the whole-rotor verdicts on `model` when given (`whole_rotor.rs`).
    pub fn analyse_on(
        self,
        model: Option<&FeModel>,
        crit: &CriticalSpeeds,
        weight: WeightChoice,
        speeds_hz: &[f64],
    ) -> Result<Design, DesignError> {
        let w = weight.weight;
        let opts = &self.options;
        let aug0 = self.augmented(0.0)?;
        let (rigid_modes_hz, rigid_band_hz) = self.rigid_band(&aug0)?;
        let r_in = self.spec.controller.lq.input_weight;
        let aug_d = self.augmented(self.spec.controller.lq.design_speed_hz)?;
        let lq = self.lq_at(&aug_d, w)?;
        let lq_problem = lq_problem(&aug_d, &elastic_weights(&aug_d, &self.elastic)?, w, r_in);
        let sampled = self.sampled_loop_of_file()?;
        let recovery = self.choose_recovery(crit, w, rigid_band_hz, sampled.as_ref())?;
        let est = recovery.estimator;
        let kal = kalman_filter(&aug_d, &est)?;
        let (kalman, kalman_residual) = (kal.l, kal.residual);

        let mut campbell_pid = Vec::new();
        let mut campbell_lq = Vec::new();
        let mut campbell_lqg = Vec::new();
        let mut scheduled = Vec::new();
        for &s in speeds_hz {
            let a = self.augmented(s)?;
            let (k, l) = self.scheduled(&a, w, &est)?;
            scheduled.push((s, k.clone(), l.clone()));
            campbell_pid.push(self.point(s, &a.closed(None))?);
            campbell_lq.push(self.point(s, &a.closed(Some(&k)))?);
            campbell_lqg.push(self.point(s, &lqg_closed(&a, &a, &k, &l)?.a().to_owned())?);
        }
        scheduled.sort_by(|a, b| a.0.total_cmp(&b.0));
        scheduled.dedup_by(|a, b| a.0 == b.0);
        let mut gains = GainTable::default();
        for (s, k, l) in scheduled {
            gains.speeds_hz.push(s);
            gains.k.push(k);
            gains.l.push(l);
        }

        let hz = &crit.hz;
        let mut responses = Vec::new();
        for &s in &opts.response_speeds_hz {
            let a = self.augmented(s)?;
            responses.push(
                self.response(&a, s, ResponseKind::Reference, w, &est, hz)?
                    .0,
            );
        }
        let mut reductions = Vec::new();
        let mut rigid_change_db = Vec::new();
        let mut lqg_rigid_change_db = Vec::new();
        let mut crit_k = Vec::new();
        for (i, a) in crit.augmented.iter().enumerate() {
            let speed = crit.speeds_hz[i];
            let (r, k) = self.response(a, speed, ResponseKind::CriticalSpeed, w, &est, hz)?;
            crit_k.push(k);
            let [lo, hi] = rigid_band_hz;
            let pid_model = r.pid_design_model.as_ref().unwrap_or(&r.pid);
            rigid_change_db.push((
                r.speed_hz,
                db(peak_in(hz, &r.lq, lo, hi), peak_in(hz, pid_model, lo, hi)),
            ));
            lqg_rigid_change_db.push(LqgRigidChange {
                critical_speed_hz: speed,
                change_db: db(peak_in(hz, &r.lqg, lo, hi), peak_in(hz, &r.pid, lo, hi)),
            });
            for &f in &crit.modes_hz[i] {
                let (lo, hi) = self.band(f);
                let (p, pm, l, g) = (
                    peak_in(hz, &r.pid, lo, hi),
                    peak_in(hz, pid_model, lo, hi),
                    peak_in(hz, &r.lq, lo, hi),
                    peak_in(hz, &r.lqg, lo, hi),
                );
                reductions.push(PeakReduction {
                    critical_speed_hz: r.speed_hz,
                    mode_hz: f,
                    pid_peak: p,
                    pid_design_model_peak: pm,
                    lq_peak: l,
                    lqg_peak: g,
                    reduction_db: db(pm, l),
                    lqg_reduction_db: db(p, g),
                });
            }
            responses.push(r);
        }

        let [s0, s1] = opts.sensitivity_grid_hz;
        let s_hz = log_grid(s0, s1, opts.sensitivity_points);
        let na = self.axes.len();
        let (mut sens_pid, mut sens_lq) = (vec![0.0f64; na], vec![0.0f64; na]);
        let mut curves = Vec::new();
        let k0 = self.lq_at(&aug0, w)?.k;
        for (i, (a, k)) in std::iter::once((&aug0, &k0))
            .chain(crit.augmented.iter().zip(&crit_k))
            .enumerate()
        {
            let ck = &a.c + k;
            let sp = sensitivity(&a.closed(None), &a.b_u, &a.c, &s_hz)?;
            let sl = sensitivity(&a.closed(Some(k)), &a.b_u, &ck, &s_hz)?;
            for k in 0..na {
                sens_pid[k] = sens_pid[k].max(sp[k].iter().copied().fold(0.0, f64::max));
                sens_lq[k] = sens_lq[k].max(sl[k].iter().copied().fold(0.0, f64::max));
            }
            if i == 0 {
                curves = sl;
            }
        }
        let notes = gain_notes(self.spec, &self.gains, opts);
        let gains = ScheduledGains {
            dsp: self.dsp_gain_table(&gains, w, &est)?,
            design: gains,
        };
        let acceptance = self.acceptance(
            crit,
            w,
            &est,
            speeds_hz,
            [&campbell_pid, &campbell_lq, &campbell_lqg],
            &gains,
        )?;
        let whole_rotor = match model {
            Some(m) => Some(self.whole_rotor(m, speeds_hz, &gains.dsp)?),
            None => None,
        };
        Ok(Design {
            options: self.options.clone(),
            axes: self.axes,
            filter: self.filter,
            pids: self.pids,
            gains: self.gains,
            gains_tuned: self.gains_tuned,
            loops: self.loops,
            acceptance,
            rigid_targets_hz: self.spec.controller.pid.rigid_targets_hz,
            lq,
            kalman,
            kalman_residual,
            critical_speeds_hz: crit.speeds_hz.clone(),
            rigid_modes_hz,
            campbell_pid,
            campbell_lq,
            campbell_lqg,
            responses,
            reductions,
            rigid_change_db,
            lqg_rigid_change_db,
            recovery,
            rigid_band_hz,
            sensitivity_pid: sens_pid,
            sensitivity_lq: sens_lq,
            sensitivity_hz: s_hz,
            sensitivity_curves: curves,
            weight,
            lq_problem,
            notes,
            whole_rotor,
        })
    }
}

/// Speeds for the open-loop Campbell that gives the critical speeds: 0 to max in steps of about
/// `step_hz` (a linear grid).
fn campbell_grid(max_hz: f64, step_hz: f64) -> Vec<f64> {
    let n = ((max_hz / step_hz).ceil() as usize).max(2);
    (0..=n).map(|i| max_hz * i as f64 / n as f64).collect()
}
impl Design {
    /// ISO 14839-3 zones of the PID+LQ sensitivity peaks.
    pub fn zones(&self) -> Vec<char> {
        self.sensitivity_lq
            .iter()
            .map(|&p| crate::standards::Zone::of_peak(p).letter())
            .collect()
    }
}
