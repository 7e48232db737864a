//! The one adapter between `closedloop` and the simulation: the continuous control design of
//! paper §5-6 (filter, "PID", speed-scheduled LQ gain and Kalman filter) in the form the digital
//! controller discretises. Everything taken from `closedloop` passes here.
//!
//! Continuous controller block per axis (filter then PID, augmented states `X_fh = (X_f, X_h)`):
//!
//! ```text
//! Ẋ_fh = A_c X_fh + B_c e,   i = C_c X_fh,   A_c = [A_f 0; B_h C_f A_h], B_c = [B_f; 0],
//! C_c = [D_h C_f, C_h]       (so that the augmented plant rows read B_i C_c)
//! e = −(y + K(Ω) [X_fh; x_p])                                   (the loop of eq. 30-33)
//! ```
//!
//! and at every speed Ω_g of a grid the LQ gain `K(Ω_g)` and the Kalman observer
//! `x̂̇ = (A_p − L C_p) x̂ + B_i i + L y` of the plant at Ω_g. All of it is the design's digital
//! controller (`closedloop::design`'s `digital` stage: the DSP's model without the chain blocks,
//! its discrete LQ gain on that model sampled at this simulation's rate (`Designer::discrete_lq`:
//! `K` acts on the discretised law's states), and the Kalman filter whose loop-transfer recovery
//! the design chose judging each candidate on the sampled-data loop this simulation runs: its
//! sample rate, its chain, the law by the chain's rule). There is no other filter: the matrices
//! here are the design's.
//!
//! The controllers come either from a design made before ([`ControlDesign::of_design`]: a
//! study's design, its PID gains, critical speeds, LQ weight and noise model taken as they are)
//! or from the stages of the design run here for the controllers asked for
//! ([`ControlDesign::with_controllers`], a simulation on its own).

use crate::closedloop::lqg::{discrete_kalman_filter, plant_part, RecoveryChoice};
use crate::closedloop::{Axis, CriticalSpeeds, Design, DesignError, Designer, MachineCriticals};
use crate::control::SignalChain;
use crate::control::{LeadLag, SensorFilter};
use crate::erom::Erom;
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::modal::Campbell;
use faer::Mat;
use std::f64::consts::PI;

mod crossings;
mod gains;
use gains::gains;

/// The plant and LQ/observer matrices at one speed of the schedule.
#[derive(Clone, Debug)]
pub struct ScheduledPoint {
    pub speed_hz: f64,
    /// LQ gain on `(X_fh, x_p)`, one row per axis.
    pub k: Mat<f64>,
    pub a_p: Mat<f64>,
    /// Plant columns of the axis currents.
    pub b_i: Mat<f64>,
    /// Plant rows of the axis sensors.
    pub c_p: Mat<f64>,
    /// Kalman gain of the sampled plant part (one-step predictor `L_d`,
    /// [`crate::closedloop::lqg::DiscreteKalman`]) at the chain's sample time.
    pub l: Mat<f64>,
}

/// The continuous control design the digital controller is made from.
#[derive(Clone, Debug)]
pub struct ControlDesign {
    pub axes: Vec<Axis>,
    pub filter: SensorFilter,
    pub pids: Vec<LeadLag>,
    /// The PID gains the laws were made with, and whether they were tuned
    /// ([`Designer::with_gains`] remakes the loop from them).
    pub gains: Vec<f64>,
    pub tuned: bool,
    /// The DSP's law `ẋ_c = A_c x_c + B_c e`, `i = C_c x_c + D_c e` (filter + law of each axis).
    pub a_c: Mat<f64>,
    pub b_c: Mat<f64>,
    pub c_c: Mat<f64>,
    pub d_c: Mat<f64>,
    pub schedule: Vec<ScheduledPoint>,
    pub lq_weight: f64,
    /// The design's recovery search for the Kalman filter, judged on [`ControlDesign::chain`].
    /// When the PID + LQG controller was not designed (see `failures`): not met, `unmet` says
    /// why, no search and no loop check (see [`not_designed`]).
    pub recovery: RecoveryChoice,
    /// The controllers that could not be designed (or were not asked for), each with why; the
    /// PID always stands. Their schedule gains are zero and [`ControlDesign::check`] refuses them.
    pub failures: Vec<ControllerFailure>,
    /// The DSP's chain of the sampled-data loop the filter was judged on (the simulation's:
    /// its rate, its rule, the analog elements of every axis).
    pub chain: SignalChain,
    /// Elastic critical speeds of the FE rotor (Hz), from `closedloop::design`.
    pub critical_speeds_hz: Vec<f64>,
    /// The design's critical speeds of the machine (per controller its closed-loop crossings
    /// with 1× on the loop as built) when the controllers are a design's
    /// ([`ControlDesign::of_design`]); when designed here, those a simulation's runs can
    /// traverse once searched ([`ControlDesign::search_crossings`]), None before.
    pub critical: Option<MachineCriticals>,
    /// PID + LQ's crossings in [`ControlDesign::critical`] are known: a design's (its design
    /// model's closed-loop Campbell diagram); a simulation on its own does not search them.
    pub lq_crossings_known: bool,
    /// Top of the gain schedule (Hz): the default run-up end.
    pub end_hz: f64,
    pub erom: Erom,
}

/// Why one controller of the design could not be made: the others stand (the PID needs only the
/// filter and lead-lag law; PID + LQ also the LQ weight and the discrete LQ gain at every
/// schedule speed; PID + LQG also the Kalman filter).
#[derive(Clone, Debug, serde::Serialize)]
pub struct ControllerFailure {
    pub controller: super::ControllerKind,
    /// The design stage that failed (`LQ weight`, `discrete LQ gain at 120 Hz`, ...).
    pub stage: String,
    pub reason: String,
}

impl std::fmt::Display for ControllerFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the {} controller could not be designed ({}): {}",
            self.controller.name(),
            self.stage,
            self.reason
        )
    }
}

impl ControlDesign {
    /// The open-loop Campbell diagram the controllers designed for a simulation take their
    /// critical speeds from: the design's over [`DESIGN_TOP_HZ`]
    /// ([`Designer::critical_speed_campbell`]). A study keeps it in its memo
    /// (`Study::critical_speed_campbell`); a simulation on its own computes it here.
    pub fn rotor_campbell(spec: &RotorSpec, model: &FeModel) -> Result<Campbell, DesignError> {
        Designer::critical_speed_campbell(model, &spec.controller.design, &[0.0, DESIGN_TOP_HZ])
    }

    /// Runs the synthesis of `closedloop::design` over 0 to the top speed of `campbell` (the
    /// rotor's open-loop Campbell diagram on [`Designer::critical_speed_grid`],
    /// [`ControlDesign::rotor_campbell`]: a study's, computed once in its memo) and the LQ gain
    /// and Kalman filter on a grid of at most `step_hz` from 0 to `end_hz` (None: 1.15 × the
    /// highest critical speed found, that top speed if there is none), the filter's recovery
    /// judged on the sampled loop of `chain`. With PID + LQ or PID + LQG the critical speeds
    /// are the design's (the elastic 1× crossings of `campbell`, with the whole rotor as built
    /// PID alone's crossings are found on, [`Designer::synthesis_speeds`]), and so are the LQ
    /// weight and the recovery, judged on that whole rotor: the controllers of `ambrotor design`
    /// over the same top speed. A PID run takes the same critical speeds for its default end,
    /// without the whole-rotor crossings.
    ///
    /// Each controller stands or fails alone: a failed LQ or Kalman stage is kept in
    /// [`ControlDesign::failures`] (and [`ControlDesign::check`] refuses that controller), the
    /// PID and the plant schedule are still built.
    ///
    /// Beyond the PID only the controllers in `wanted` are designed (`Lq`: the LQ gain; `Lqg`:
    /// the LQ gain and the Kalman filter); the others are listed in
    /// [`ControlDesign::failures`] as not asked for.
    #[allow(clippy::too_many_arguments)]
    pub fn with_controllers(
        spec: &RotorSpec,
        model: &FeModel,
        campbell: &Campbell,
        end_hz: Option<f64>,
        step_hz: f64,
        chain: &SignalChain,
        wanted: &[super::ControllerKind],
    ) -> Result<Self, DesignError> {
        use super::ControllerKind::{Lq, Lqg};
        // The stages of `closedloop::design` the controller needs (filter and PIDs, critical
        // speeds, LQ weight, the filter's recovery), without its analyses (Campbell diagrams,
        // responses, sensitivity): the same functions on the same inputs, so the same numbers.
        let erom = Erom::identify_checked(spec, model)?;
        let designer = Designer::new(spec, &erom, &spec.controller.design)?;
        // The design's own critical speeds (over the diagram's top speed, by default the top
        // `design` analyses, [`DESIGN_TOP_HZ`]): the LQ weight and the Kalman filter's
        // recovery are then searched at the design's targets, judged on the same whole rotor,
        // so the controller is the design's.
        let top = campbell.speeds_hz.last().copied().unwrap_or(0.0).max(1.0);
        let targets = Designer::elastic_critical_speeds(campbell);
        let crit = if wanted.iter().any(|k| matches!(k, Lq | Lqg)) {
            let crit = designer.synthesis_speeds(model, targets, top, chain)?;
            Known::Machine(Box::new(crit))
        } else {
            Known::Speeds(targets)
        };
        let plan = Plan {
            top_hz: top,
            end_hz,
            step_hz,
            wanted,
            source: Source::Search,
        };
        Self::scheduled(&designer, erom.clone(), crit, chain, &plan)
    }

    /// The controllers of `design`, a design of the same rotor file made before on `erom` (a
    /// study's), as the DSP runs them at the rate of `chain`: its PID gains, its critical speeds
    /// (the default run-up end), its LQ weight and its Kalman filter's noise model, each
    /// controller designed beyond the PID only when in `wanted` ([`ControlDesign::
    /// with_controllers`] otherwise). No tuning, no Campbell diagram, no weight search; the
    /// filter's recovery is searched again (at the design's critical speeds) only when the
    /// design judged it on another sampled loop than the simulation's (another rate, or an
    /// analog design).
    #[allow(clippy::too_many_arguments)]
    pub fn of_design(
        spec: &RotorSpec,
        erom: &Erom,
        design: &Design,
        end_hz: Option<f64>,
        step_hz: f64,
        chain: &SignalChain,
        wanted: &[super::ControllerKind],
    ) -> Result<Self, DesignError> {
        let designer = Designer::of_synthesis(spec, erom, &design.synthesis)?;
        let plan = Plan {
            top_hz: (1.05 * highest_mode_hz(erom)).max(1.0),
            end_hz,
            step_hz,
            wanted,
            source: Source::Design(design),
        };
        let crit = Known::Speeds(design.synthesis.critical_speeds_hz.clone());
        let mut d = Self::scheduled(&designer, erom.clone(), crit, chain, &plan)?;
        d.critical = Some(design.analyses.critical.clone());
        d.lq_crossings_known = true;
        Ok(d)
    }

    /// The DSP's law, the gain schedule from 0 to the run-up's end and the controllers of
    /// `plan` on `designer`'s loop.
    fn scheduled(
        designer: &Designer,
        erom: Erom,
        known: Known,
        chain: &SignalChain,
        plan: &Plan,
    ) -> Result<Self, DesignError> {
        let (critical_speeds_hz, machine) = match known {
            Known::Speeds(s) => (s, None),
            Known::Machine(c) => (c.speeds_hz.clone(), Some(*c)),
        };
        chain.dsp_rate_hz()?;
        let end = plan.end_hz.unwrap_or_else(|| {
            critical_speeds_hz
                .iter()
                .copied()
                .fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.max(c))))
                .map_or(plan.top_hz, |c| 1.15 * c)
        });
        let n = grid_intervals(end, plan.step_hz)?;
        let grid_hz: Vec<f64> = (0..=n).map(|i| end * i as f64 / n as f64).collect();
        let law = designer.dsp_law(&designer.dsp_augmented(0.0)?)?;
        let augmented = grid_hz
            .iter()
            .map(|&s| designer.dsp_augmented(s))
            .collect::<Result<Vec<_>, _>>()?;
        let nc = law.a_c.nrows();
        // The responses at the critical speeds serve only the LQ weight and the filter's search.
        let crit = std::cell::OnceCell::new();
        if let Some(c) = machine {
            let _ = crit.set(c);
        }
        let speeds = || designer.critical_speeds_at(critical_speeds_hz.clone());
        let on = Schedule {
            augmented: &augmented,
            grid_hz: &grid_hz,
            chain,
        };
        let g = gains(designer, (&crit, &speeds), &on, plan, nc)?;
        let schedule = grid_hz
            .iter()
            .zip(&augmented)
            .zip(g.k.into_iter().zip(g.l))
            .map(|((&s, aug), (k, l))| {
                let (a_p, c_p, _) = plant_part(aug);
                ScheduledPoint {
                    speed_hz: s,
                    k,
                    a_p,
                    b_i: aug.b_i.clone(),
                    c_p,
                    l,
                }
            })
            .collect();
        Ok(Self {
            axes: designer.axes.clone(),
            filter: designer.filter.clone(),
            pids: designer.pids.clone(),
            gains: designer.gains.clone(),
            tuned: designer.gains_tuned,
            a_c: law.a_c,
            b_c: law.b_c,
            c_c: law.c_c,
            d_c: law.d_c,
            schedule,
            lq_weight: g.weight,
            recovery: g
                .recovery
                .unwrap_or_else(|| why_not(designer, chain, &g.failures)),
            failures: g.failures,
            chain: chain.clone(),
            critical_speeds_hz,
            critical: None,
            lq_crossings_known: false,
            end_hz: end,
            erom,
        })
    }

    /// The controller `kind` can be built: `Err` with the stage that failed otherwise.
    pub fn check(&self, kind: super::ControllerKind) -> Result<(), ControllerFailure> {
        match self.failures.iter().find(|f| f.controller == kind) {
            Some(f) => Err(f.clone()),
            None => Ok(()),
        }
    }

    /// Filter + PID states.
    pub fn n_controller(&self) -> usize {
        self.a_c.nrows()
    }

    /// Plant states.
    pub fn n_plant(&self) -> usize {
        self.schedule.first().map_or(0, |p| p.a_p.nrows())
    }
}

/// The most schedule points a controller's gain table holds: each is an LQ design and a Kalman
/// filter (milliseconds each) and a table row on the DSP.
pub const MAX_SCHEDULE_POINTS: usize = 10_000;

/// Intervals of the gain schedule from 0 to `end_hz` at most `step_hz` apart, refused when the
/// grid would exceed [`MAX_SCHEDULE_POINTS`] (or the speeds are not finite).
fn grid_intervals(end_hz: f64, step_hz: f64) -> Result<usize, DesignError> {
    let n = (end_hz / step_hz.max(1e-3)).ceil();
    if !(n.is_finite() && n >= 0.0 && n < MAX_SCHEDULE_POINTS as f64) {
        return Err(DesignError::ScheduleTooLong {
            end_hz,
            step_hz,
            points: n,
            limit: MAX_SCHEDULE_POINTS,
        });
    }
    Ok((n as usize).max(1))
}

/// The highest retained free-free elastic frequency of an EROM, Hz.
fn highest_mode_hz(erom: &Erom) -> f64 {
    erom.modes.iter().map(|m| m.omega_rad_s).fold(0.0, f64::max) / (2.0 * PI)
}

/// The top of the speeds `ambrotor design` analyses by default (`--speeds 0:400:41`), Hz: the
/// top of the critical speeds (LQ and Kalman filter targets, the crossing search on the whole
/// rotor) of a controller designed here, so that it is the one `design` judges.
pub const DESIGN_TOP_HZ: f64 = 400.0;

/// The critical speeds a schedule starts from.
enum Known {
    /// Speeds only: what the weight search and the filter's recovery need at them is computed
    /// when a stage asks for it.
    Speeds(Vec<f64>),
    /// The design's critical speeds with the whole rotor the recovery is judged on
    /// ([`Designer::synthesis_speeds`]).
    Machine(Box<CriticalSpeeds>),
}

/// The critical speeds of a schedule once computed, and how to compute them.
type Critical<'a> = (
    &'a std::cell::OnceCell<CriticalSpeeds>,
    &'a dyn Fn() -> Result<CriticalSpeeds, DesignError>,
);

/// Where the LQ weight and the Kalman filter's noise model come from.
#[derive(Clone, Copy)]
enum Source<'d> {
    /// Searched here, at the critical speeds (the simulation designs its own controllers).
    Search,
    /// The design's own; its recovery reused when judged on the simulation's sampled loop.
    Design(&'d Design),
}

/// How the schedule is made: the speeds it spans, the controllers wanted and their source.
struct Plan<'a> {
    /// The run-up's end without a critical speed, Hz.
    top_hz: f64,
    end_hz: Option<f64>,
    step_hz: f64,
    wanted: &'a [super::ControllerKind],
    source: Source<'a>,
}

/// The schedule's speeds and the DSP's model at each, and the loop they are sampled in.
struct Schedule<'a> {
    augmented: &'a [crate::closedloop::Augmented],
    grid_hz: &'a [f64],
    chain: &'a SignalChain,
}

/// [`not_designed`] with the reason `failures` give for PID + LQG.
fn why_not(
    designer: &Designer,
    chain: &SignalChain,
    failures: &[ControllerFailure],
) -> RecoveryChoice {
    let why = failures
        .iter()
        .find(|f| f.controller == super::ControllerKind::Lqg);
    not_designed(designer, chain, why)
}

/// The recovery "choice" of a PID + LQG controller that was not designed: the plain filter's
/// noise model, nothing searched or checked, not met, with the reason.
pub fn not_designed(
    designer: &Designer,
    chain: &SignalChain,
    why: Option<&ControllerFailure>,
) -> RecoveryChoice {
    RecoveryChoice {
        estimator: designer.plain_estimator(),
        search: Vec::new(),
        figures: Vec::new(),
        loop_check: crate::closedloop::loop_check::LoopCheck {
            loop_model: "sampled",
            speeds_hz: Vec::new(),
            sample_time_s: chain.sample_time_s(),
            decay_per_s: Vec::new(),
            full_state_decay_per_s: Vec::new(),
            required_decay_per_s: 0.0,
            stable: false,
            whole_rotor: None,
        },
        met: false,
        unmet: Some(
            why.map_or("the PID + LQG controller was not designed".into(), |f| {
                f.to_string()
            }),
        ),
    }
}
