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
use crate::closedloop::{Axis, DesignError, Designer, SampledLoop};
use crate::control::{LeadLag, SensorFilter};
use crate::erom::Erom;
use crate::fe::FeModel;
use crate::input::{Discretisation, RotorSpec};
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
    pub recovery: RecoveryChoice,
    /// The sampled-data loop the filter was judged on.
    pub sampled_loop: SampledLoop,
    /// Elastic critical speeds of the FE rotor (Hz), from `closedloop::design`.
    pub critical_speeds_hz: Vec<f64>,
    /// Top of the gain schedule (Hz): the default run-up end.
    pub end_hz: f64,
    pub erom: Erom,
}

/// The sampled loop of the simulation: `chain` around the DSP, the law by ZOH (the rule the
/// simulation's controller uses), for `n_axes` axes.
pub fn simulation_loop(chain: &SignalChain, n_axes: usize) -> SampledLoop {
    let fs = chain.sample_rate_hz;
    SampledLoop {
        sample_time_s: 1.0 / fs,
        rule: Discretisation::Zoh,
        chains: (0..n_axes)
            .map(|k| {
                let a = chain.axis(k);
                crate::input::SignalChain {
                    amplifier_bandwidth_hz: a.amplifier_bandwidth_hz,
                    sensor_bandwidth_hz: a.sensor_bandwidth_hz,
                    delay_s: (a.delay_s > 0.0).then_some(a.delay_s),
                    sample_rate_hz: Some(fs),
                    discretisation: Discretisation::Zoh,
                    ..Default::default()
                }
            })
            .collect(),
    }
}

impl ControlDesign {
    /// Runs the design of `closedloop` over 0 to `top_hz` (None: 1.05 × the highest retained
    /// free-free elastic frequency, so the critical speeds of the retained modes below it are
    /// found) and the LQ gain and Kalman filter on a grid of at most `step_hz` from 0 to `end_hz`
    /// (None: 1.15 × the highest critical speed found, `top_hz` if there is none), the filter's
    /// recovery judged on the sampled loop of `chain`.
    pub fn new(
        spec: &RotorSpec,
        model: &FeModel,
        top_hz: Option<f64>,
        end_hz: Option<f64>,
        step_hz: f64,
        chain: &SignalChain,
    ) -> Result<Self, DesignError> {
        // The stages of `closedloop::design` the controller needs (filter and PIDs, critical
        // speeds, LQ weight, the filter's recovery), without its analyses (Campbell diagrams,
        // responses, sensitivity): the same functions on the same inputs, so the same numbers.
        let erom = Erom::identify_checked(spec, model)?;
        let f_max = erom.modes.iter().map(|m| m.omega_rad_s).fold(0.0, f64::max) / (2.0 * PI);
        let top = top_hz.unwrap_or(1.05 * f_max).max(1.0);
        let speeds_hz: Vec<f64> = (0..=20).map(|i| top * i as f64 / 20.0).collect();
        let designer = Designer::new(spec, &erom, &spec.controller.design)?;
        let crit = designer.critical_speeds_hz(model, &speeds_hz)?;
        let weight = designer.choose_weight(&crit)?.weight;
        let (_, band) = designer.rigid_band(&designer.augmented(0.0)?)?;
        let sampled_loop = simulation_loop(chain, designer.axes.len());
        let recovery = designer.choose_recovery(&crit, weight, band, Some(&sampled_loop))?;
        let est = recovery.estimator;
        let critical_speeds_hz = crit.speeds_hz.clone();
        let (filter, pids) = (designer.filter.clone(), designer.pids.clone());
        let end = end_hz.unwrap_or_else(|| {
            critical_speeds_hz
                .iter()
                .copied()
                .fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.max(c))))
                .map_or(top, |c| 1.15 * c)
        });
        let n = ((end / step_hz.max(1e-3)).ceil() as usize).max(1);
        let grid_hz: Vec<f64> = (0..=n).map(|i| end * i as f64 / n as f64).collect();
        let law = designer.dsp_law(&designer.dsp_augmented(0.0)?)?;
        let mut schedule = Vec::with_capacity(grid_hz.len());
        for &s in &grid_hz {
            let aug = designer.dsp_augmented(s)?;
            let k = designer.dsp_gain_on(&aug, weight, Some(&sampled_loop))?;
            let l = discrete_kalman_filter(&aug, &est, sampled_loop.sample_time_s)?.l;
            let (a_p, c_p, _) = plant_part(&aug);
            schedule.push(ScheduledPoint {
                speed_hz: s,
                k,
                a_p,
                b_i: aug.b_i.clone(),
                c_p,
                l,
            });
        }
        Ok(Self {
            axes: designer.axes.clone(),
            filter,
            pids,
            a_c: law.a_c,
            b_c: law.b_c,
            c_c: law.c_c,
            d_c: law.d_c,
            schedule,
            lq_weight: weight,
            recovery,
            sampled_loop,
            critical_speeds_hz,
            end_hz: end,
            erom,
        })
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
