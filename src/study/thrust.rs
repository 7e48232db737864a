//! The thrust axis with its PD controller (paper §7, eq. 34) as a study result: its natural
//! frequency, damping and static compliance, its frequency response `|z / F_z|` (Fig. 14) on
//! [`FREQUENCY_POINTS`] log-spaced frequencies from 1 Hz to 1 kHz, and its response to a force
//! step (Fig. 15) over ten periods of the natural frequency at [`SAMPLES_PER_PERIOD`] samples a
//! period (the ZOH-exact step of [`ThrustAxis::step_response`]).

use crate::closedloop::analysis::{log_grid, magnitude};
use crate::closedloop::{DesignError, ThrustAxis};
use serde::Serialize;
use std::f64::consts::PI;

/// Points of the frequency response, 1 Hz to 1 kHz.
pub const FREQUENCY_POINTS: usize = 800;
/// Samples per period of the natural frequency in the step response (ten periods).
pub const SAMPLES_PER_PERIOD: usize = 200;

/// The step response's part of [`ThrustResponse`].
#[derive(Clone, Debug, Serialize)]
pub struct ThrustStep {
    pub force_n: f64,
    pub time_s: Vec<f64>,
    pub z_m: Vec<f64>,
    pub current_a: Vec<f64>,
}

/// The thrust axis's figures (module doc; the document of `ambrotor thrust --json`).
#[derive(Clone, Debug, Serialize)]
pub struct ThrustResponse {
    pub rotor: String,
    pub axis: ThrustAxis,
    pub natural_frequency_hz: f64,
    pub damping_ratio: f64,
    pub static_compliance_m_per_n: f64,
    pub frequency_hz: Vec<f64>,
    pub magnitude_m_per_n: Vec<f64>,
    pub step: ThrustStep,
}

impl ThrustResponse {
    /// The figures of `axis` (of the rotor `rotor`) under a force step of `step_n` N; refused
    /// for a statically unstable loop (`k_i k_p ≤ k_s`: no equilibrium to respond about) or a
    /// step that is not finite.
    pub fn new(rotor: &str, axis: &ThrustAxis, step_n: f64) -> Result<Self, DesignError> {
        if !step_n.is_finite() {
            return Err(DesignError::ThrustStepNotFinite { step_n });
        }
        if axis.stiffness() <= 0.0 {
            return Err(DesignError::ThrustStaticallyUnstable {
                ki_kp: axis.current_gain * axis.kp,
                ks: axis.negative_stiffness,
            });
        }
        let wn = axis.natural_frequency();
        let sys = axis.closed_loop()?;
        let hz = log_grid(1.0, 1000.0, FREQUENCY_POINTS);
        let mag = magnitude(&sys, 0, 0, &hz)?;
        let dt = 2.0 * PI / wn / SAMPLES_PER_PERIOD as f64;
        let r = axis.step_response(step_n, dt, 10 * SAMPLES_PER_PERIOD)?;
        Ok(Self {
            rotor: rotor.into(),
            axis: axis.clone(),
            natural_frequency_hz: wn / (2.0 * PI),
            damping_ratio: axis.damping_ratio(),
            static_compliance_m_per_n: 1.0 / axis.stiffness(),
            frequency_hz: hz,
            magnitude_m_per_n: mag,
            step: ThrustStep {
                force_n: step_n,
                time_s: r.time,
                z_m: r.z,
                current_a: r.current,
            },
        })
    }

    /// The step's final (static) displacement `F / k`, with `k = k_i k_p − k_s`, m.
    pub fn step_final_m(&self) -> f64 {
        self.step.force_n / self.axis.stiffness()
    }

    /// The step response's largest displacement `max_t |z(t)|`, m.
    pub fn step_peak_m(&self) -> f64 {
        self.step.z_m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }
}
