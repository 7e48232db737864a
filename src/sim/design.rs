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
//! the design chose judging each
//! candidate on the sampled-data loop this simulation runs: its sample rate, its chain, the law
//! by ZOH). There is no other filter: the matrices here are the design's.

use super::chain::SignalChain;
use crate::closedloop::lqg::{discrete_kalman_filter, plant_part, RecoveryChoice};
use crate::closedloop::{Axis, CriticalSpeeds, DesignError, Designer, SampledLoop};
use crate::control::{LeadLag, SensorFilter};
use crate::erom::Erom;
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::modal::{Campbell, ModalOptions};
use faer::Mat;
use std::f64::consts::PI;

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
    /// The DSP's law `ẋ_c = A_c x_c + B_c e`, `i = C_c x_c + D_c e` (filter + law of each axis).
    pub a_c: Mat<f64>,
    pub b_c: Mat<f64>,
    pub c_c: Mat<f64>,
    pub d_c: Mat<f64>,
    pub schedule: Vec<ScheduledPoint>,
    pub lq_weight: f64,
    /// The design's recovery search for the Kalman filter, judged on [`ControlDesign::sampled_loop`].
    /// When the PID + LQG controller was not designed (see `failures`): not met, `unmet` says
    /// why, no search and no loop check (see [`not_designed`]).
    pub recovery: RecoveryChoice,
    /// The controllers that could not be designed (or were not asked for), each with why; the
    /// PID always stands. Their schedule gains are zero and [`ControlDesign::check`] refuses them.
    pub failures: Vec<ControllerFailure>,
    /// The sampled-data loop the filter was judged on.
    pub sampled_loop: SampledLoop,
    /// Elastic critical speeds of the FE rotor (Hz), from `closedloop::design`.
    pub critical_speeds_hz: Vec<f64>,
    /// Top of the gain schedule (Hz): the default run-up end.
    pub end_hz: f64,
    pub erom: Erom,
}

/// The sampled loop of the simulation: `chain` around the DSP, the law by the chain's rule (the
/// rule the simulation's controller uses), for `n_axes` axes.
pub fn simulation_loop(chain: &SignalChain, n_axes: usize) -> SampledLoop {
    let fs = chain.sample_rate_hz;
    SampledLoop {
        sample_time_s: 1.0 / fs,
        rule: chain.discretisation,
        chains: (0..n_axes)
            .map(|k| {
                let a = chain.axis(k);
                crate::input::SignalChain {
                    amplifier_bandwidth_hz: a.amplifier_bandwidth_hz,
                    sensor_bandwidth_hz: a.sensor_bandwidth_hz,
                    delay_s: (a.delay_s > 0.0).then_some(a.delay_s),
                    sample_rate_hz: Some(fs),
                    discretisation: chain.discretisation,
                    ..Default::default()
                }
            })
            .collect(),
    }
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

/// The LQ weight, the filter's recovery and the schedule's gains, each stage's failure kept.
struct Gains {
    weight: f64,
    recovery: Option<RecoveryChoice>,
    k: Vec<Mat<f64>>,
    l: Vec<Mat<f64>>,
    failures: Vec<ControllerFailure>,
}

fn failure(kind: super::ControllerKind, stage: String, e: &DesignError) -> ControllerFailure {
    ControllerFailure {
        controller: kind,
        stage,
        reason: e.to_string(),
    }
}

impl ControlDesign {
    /// Runs the design of `closedloop` over 0 to `top_hz` (None: 1.05 × the highest retained
    /// free-free elastic frequency, so the critical speeds of the retained modes below it are
    /// found) and the LQ gain and Kalman filter on a grid of at most `step_hz` from 0 to `end_hz`
    /// (None: 1.15 × the highest critical speed found, `top_hz` if there is none), the filter's
    /// recovery judged on the sampled loop of `chain`.
    ///
    /// Each controller stands or fails alone: a failed LQ or Kalman stage is kept in
    /// [`ControlDesign::failures`] (and [`ControlDesign::check`] refuses that controller), the
    /// PID and the plant schedule are still built.
    pub fn new(
        spec: &RotorSpec,
        model: &FeModel,
        top_hz: Option<f64>,
        end_hz: Option<f64>,
        step_hz: f64,
        chain: &SignalChain,
    ) -> Result<Self, DesignError> {
        use super::ControllerKind::{Lq, Lqg};
        Self::with_controllers(spec, model, top_hz, end_hz, step_hz, chain, &[Lq, Lqg])
    }

    /// As [`ControlDesign::new`], designing beyond the PID only the controllers in `wanted`
    /// (`Lq`: the LQ gain; `Lqg`: the LQ gain and the Kalman filter); the others are listed in
    /// [`ControlDesign::failures`] as not asked for.
    #[allow(clippy::too_many_arguments)]
    pub fn with_controllers(
        spec: &RotorSpec,
        model: &FeModel,
        top_hz: Option<f64>,
        end_hz: Option<f64>,
        step_hz: f64,
        chain: &SignalChain,
        wanted: &[super::ControllerKind],
    ) -> Result<Self, DesignError> {
        // The stages of `closedloop::design` the controller needs (filter and PIDs, critical
        // speeds, LQ weight, the filter's recovery), without its analyses (Campbell diagrams,
        // responses, sensitivity): the same functions on the same inputs, so the same numbers.
        let erom = Erom::identify_checked(spec, model)?;
        let f_max = erom.modes.iter().map(|m| m.omega_rad_s).fold(0.0, f64::max) / (2.0 * PI);
        let top = top_hz.unwrap_or(1.05 * f_max).max(1.0);
        let speeds_hz: Vec<f64> = (0..=20).map(|i| top * i as f64 / 20.0).collect();
        let designer = Designer::new(spec, &erom, &spec.controller.design)?;
        let grid = Designer::critical_speed_grid(&spec.controller.design, &speeds_hz);
        let campbell = Campbell::compute(model, &grid, &ModalOptions::default(), None)?;
        let critical_speeds_hz = Designer::elastic_critical_speeds(&campbell);
        let sampled_loop = simulation_loop(chain, designer.axes.len());
        let end = end_hz.unwrap_or_else(|| {
            critical_speeds_hz
                .iter()
                .copied()
                .fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.max(c))))
                .map_or(top, |c| 1.15 * c)
        });
        let n = grid_intervals(end, step_hz)?;
        let grid_hz: Vec<f64> = (0..=n).map(|i| end * i as f64 / n as f64).collect();
        let law = designer.dsp_law(&designer.dsp_augmented(0.0)?)?;
        let augmented = grid_hz
            .iter()
            .map(|&s| designer.dsp_augmented(s))
            .collect::<Result<Vec<_>, _>>()?;
        let nc = law.a_c.nrows();
        // The responses at the critical speeds serve only the LQ weight and the filter's search.
        let crit = || designer.critical_speeds_at(critical_speeds_hz.clone());
        let g = gains(
            &designer,
            &crit,
            &augmented,
            &grid_hz,
            &sampled_loop,
            wanted,
            nc,
        )?;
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
            a_c: law.a_c,
            b_c: law.b_c,
            c_c: law.c_c,
            d_c: law.d_c,
            schedule,
            lq_weight: g.weight,
            recovery: g.recovery.unwrap_or_else(|| {
                let why = g
                    .failures
                    .iter()
                    .find(|f| f.controller == super::ControllerKind::Lqg);
                not_designed(&designer, &sampled_loop, why)
            }),
            failures: g.failures,
            sampled_loop,
            critical_speeds_hz,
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
        return Err(DesignError::Invalid(format!(
            "a gain schedule to {end_hz} Hz in steps of {step_hz} Hz needs {n} points, more than \
             the limit of {MAX_SCHEDULE_POINTS}: lower the run-up's end speed (`runup.end_hz`)"
        )));
    }
    Ok((n as usize).max(1))
}

/// The LQ gains and Kalman filters at every schedule speed: each controller's stages run only
/// when it is wanted, and a failed stage is recorded, not returned.
#[allow(clippy::too_many_arguments)]
fn gains(
    designer: &Designer,
    crit: &dyn Fn() -> Result<CriticalSpeeds, DesignError>,
    augmented: &[crate::closedloop::Augmented],
    grid_hz: &[f64],
    sampled_loop: &SampledLoop,
    wanted: &[super::ControllerKind],
    nc: usize,
) -> Result<Gains, DesignError> {
    use super::ControllerKind::{Lq, Lqg};
    let np = augmented.first().map_or(0, |a| plant_part(a).0.nrows());
    let zeros = |r: usize, c: usize| vec![Mat::<f64>::zeros(r, c); grid_hz.len()];
    let mut g = Gains {
        weight: f64::NAN,
        recovery: None,
        k: zeros(designer.axes.len(), nc + np),
        l: zeros(np, designer.axes.len()),
        failures: Vec::new(),
    };
    let want_lq = wanted.contains(&Lq) || wanted.contains(&Lqg);
    let lq = if want_lq {
        crit()
            .map_err(|e| failure(Lq, "responses at the critical speeds".into(), &e))
            .and_then(|c| Ok((lq_gains(designer, &c, augmented, grid_hz, sampled_loop)?, c)))
    } else {
        Err(not_asked(Lq))
    };
    let ((weight, k), crit) = match lq {
        Ok(v) => v,
        Err(f) => {
            for kind in [Lq, Lqg] {
                g.failures.push(ControllerFailure {
                    controller: kind,
                    ..f.clone()
                });
            }
            return Ok(g);
        }
    };
    (g.weight, g.k) = (weight, k);
    if !wanted.contains(&Lq) {
        g.failures.push(not_asked(Lq));
    }
    if !wanted.contains(&Lqg) {
        g.failures.push(not_asked(Lqg));
        return Ok(g);
    }
    match kalman(designer, &crit, weight, augmented, grid_hz, sampled_loop) {
        Ok((rec, l)) => (g.recovery, g.l) = (Some(rec), l),
        Err(f) => g.failures.push(f),
    }
    Ok(g)
}

/// The recovery "choice" of a PID + LQG controller that was not designed: the plain filter's
/// noise model, nothing searched or checked, not met, with the reason.
pub fn not_designed(
    designer: &Designer,
    sampled_loop: &SampledLoop,
    why: Option<&ControllerFailure>,
) -> RecoveryChoice {
    RecoveryChoice {
        estimator: designer.plain_estimator(),
        search: Vec::new(),
        figures: Vec::new(),
        loop_check: crate::closedloop::loop_check::LoopCheck {
            loop_model: "sampled",
            speeds_hz: Vec::new(),
            sample_time_s: Some(sampled_loop.sample_time_s),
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

fn not_asked(kind: super::ControllerKind) -> ControllerFailure {
    ControllerFailure {
        controller: kind,
        stage: "not asked for".into(),
        reason: "only other controllers were designed".into(),
    }
}

/// The LQ weight and the discrete LQ gain at every schedule speed.
fn lq_gains(
    designer: &Designer,
    crit: &CriticalSpeeds,
    augmented: &[crate::closedloop::Augmented],
    grid_hz: &[f64],
    sampled_loop: &SampledLoop,
) -> Result<(f64, Vec<Mat<f64>>), ControllerFailure> {
    use super::ControllerKind::Lq;
    let weight = designer
        .choose_weight(crit)
        .map_err(|e| failure(Lq, "LQ weight".into(), &e))?
        .weight;
    let k = augmented
        .iter()
        .zip(grid_hz)
        .map(|(aug, s)| {
            designer
                .dsp_gain_on(aug, weight, Some(sampled_loop))
                .map_err(|e| failure(Lq, format!("discrete LQ gain at {s:.1} Hz"), &e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((weight, k))
}

/// The Kalman filter's recovery search and the filter at every schedule speed.
fn kalman(
    designer: &Designer,
    crit: &CriticalSpeeds,
    weight: f64,
    augmented: &[crate::closedloop::Augmented],
    grid_hz: &[f64],
    sampled_loop: &SampledLoop,
) -> Result<(RecoveryChoice, Vec<Mat<f64>>), ControllerFailure> {
    use super::ControllerKind::Lqg;
    let fail = |stage: String| move |e: DesignError| failure(Lqg, stage, &e);
    let (_, band) = designer
        .augmented(0.0)
        .and_then(|rest| designer.rigid_band(&rest))
        .map_err(fail("rigid-body band".into()))?;
    let recovery = designer
        .choose_recovery(crit, weight, band, Some(sampled_loop))
        .map_err(fail("Kalman filter recovery".into()))?;
    let l = augmented
        .iter()
        .zip(grid_hz)
        .map(|(aug, s)| {
            discrete_kalman_filter(aug, &recovery.estimator, sampled_loop.sample_time_s)
                .map(|f| f.l)
                .map_err(|e| fail(format!("Kalman filter at {s:.1} Hz"))(e.into()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((recovery, l))
}
