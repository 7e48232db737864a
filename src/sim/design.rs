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
//! `x̂̇ = (A_p − L C_p) x̂ + B_i i + L y` of the plant at Ω_g (`closedloop::kalman_gain`,
//! force noise 1 N, sensor noise 1 µm, as in `closedloop::design`).

use crate::closedloop::{
    axes, design_lq, elastic_weights, kalman_gain, Augmented, Axis, DesignError, Designer,
};
use crate::control::{LeadLag, SensorFilter};
use crate::erom::{Erom, LinearErom};
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::plant::{rotor_plant, PlantKind};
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
    /// Kalman gain.
    pub l: Mat<f64>,
}

/// The continuous control design the digital controller is made from.
#[derive(Clone, Debug)]
pub struct ControlDesign {
    pub axes: Vec<Axis>,
    pub filter: SensorFilter,
    pub pids: Vec<LeadLag>,
    pub a_c: Mat<f64>,
    pub b_c: Mat<f64>,
    pub c_c: Mat<f64>,
    pub schedule: Vec<ScheduledPoint>,
    pub lq_weight: f64,
    /// Elastic critical speeds of the FE rotor (Hz), from `closedloop::design`.
    pub critical_speeds_hz: Vec<f64>,
    /// Top of the gain schedule (Hz): the default run-up end.
    pub end_hz: f64,
    pub erom: Erom,
}

impl ControlDesign {
    /// Runs the design of `closedloop` over 0 to `top_hz` (None: 1.05 × the highest retained
    /// free-free elastic frequency, so the critical speeds of the retained modes below it are
    /// found) and the LQ gain and Kalman filter on a grid of at most `step_hz` from 0 to `end_hz`
    /// (None: 1.15 × the highest critical speed found, `top_hz` if there is none).
    pub fn new(
        spec: &RotorSpec,
        model: &FeModel,
        top_hz: Option<f64>,
        end_hz: Option<f64>,
        step_hz: f64,
    ) -> Result<Self, DesignError> {
        // The stages of `closedloop::design` the controller needs (filter and PIDs, critical
        // speeds, LQ weight), without its analyses (Campbell diagrams, responses, sensitivity):
        // the same functions on the same inputs, so the same numbers, at a fraction of the cost.
        let erom = Erom::identify_checked(spec, model)?;
        let f_max = erom.modes.iter().map(|m| m.omega_rad_s).fold(0.0, f64::max) / (2.0 * PI);
        let top = top_hz.unwrap_or(1.05 * f_max).max(1.0);
        let speeds_hz: Vec<f64> = (0..=20).map(|i| top * i as f64 / 20.0).collect();
        let designer = Designer::new(spec, &erom, &spec.controller.design)?;
        let crit = designer.critical_speeds_hz(model, &speeds_hz)?;
        let weight = designer.choose_weight(&crit)?.weight;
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
        let lin = LinearErom::new(&erom);
        let modal: Vec<(f64, f64)> = erom
            .modes
            .iter()
            .map(|m| (m.modal_mass_kg, m.omega_rad_s))
            .collect();
        let plant0 = rotor_plant(&lin, spec, 0.0, PlantKind::Amb)?;
        let axes = axes(&plant0, spec)?;
        let aug0 = Augmented::new(&plant0, &axes, &filter, &pids)?;
        // The controller states come first, the plant's last (checked: the discrete controller
        // and the gain table rely on that order).
        let off = aug0.a.nrows() - aug0.plant_states.len();
        if aug0.plant_states != (off..aug0.a.nrows()).collect::<Vec<_>>() {
            return Err(DesignError::Invalid(
                "the augmented system does not keep the plant states last".into(),
            ));
        }
        let a_c = aug0.a.submatrix(0, 0, off, off).to_owned();
        let b_c = aug0.b_u.submatrix(0, 0, off, axes.len()).to_owned();
        let c_c = aug0.c_i.submatrix(0, 0, axes.len(), off).to_owned();
        let mut schedule = Vec::with_capacity(grid_hz.len());
        for &s in &grid_hz {
            let plant = rotor_plant(&lin, spec, 2.0 * PI * s, PlantKind::Amb)?;
            let aug = Augmented::new(&plant, &axes, &filter, &pids)?;
            let w = elastic_weights(&aug, &modal)?;
            let k = design_lq(&aug, &w, weight, spec.controller.lq.input_weight)?.k;
            let (l, _) = kalman_gain(&aug, 1.0, 1e-6)?;
            let np = aug.plant_states.len();
            schedule.push(ScheduledPoint {
                speed_hz: s,
                k,
                a_p: aug.a.submatrix(off, off, np, np).to_owned(),
                b_i: Mat::from_fn(np, axes.len(), |i, k| plant.b()[(i, axes[k].current_input)]),
                c_p: aug.c.submatrix(0, off, axes.len(), np).to_owned(),
                l,
            });
        }
        Ok(Self {
            axes,
            filter,
            pids,
            a_c,
            b_c,
            c_c,
            schedule,
            lq_weight: weight,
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
