//! The thrust axis (paper §7, eq. 34): one degree of freedom, `m z̈ = k_s z + k_i i + f`, levitated
//! by the PD controller `i = −(k_p z + k_d ż)`:
//!
//! ```text
//! ż = [ 0                    1          ] z + [ 0   ] f,    y = z
//!     [ (k_s − k_i k_p)/m    −k_i k_d/m ]     [ 1/m ]
//! ```
//!
//! natural frequency `ω_n = √((k_i k_p − k_s)/m)`, damping ratio `ζ = k_i k_d / (2 m ω_n)`, static
//! compliance `1/(k_i k_p − k_s)`. Frequency response (Fig. 14) and the step response (Fig. 15) by
//! exact zero-order-hold discretisation.

use crate::input::ThrustSpec;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;

/// A sampled time response.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StepResponse {
    /// s
    pub time: Vec<f64>,
    /// Axial displacement, m.
    pub z: Vec<f64>,
    /// Control current, A.
    pub current: Vec<f64>,
}

/// The levitated thrust axis.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ThrustAxis {
    pub mass: f64,
    pub current_gain: f64,
    pub negative_stiffness: f64,
    pub kp: f64,
    pub kd: f64,
}

impl ThrustAxis {
    pub fn new(spec: &ThrustSpec, rotor_mass: f64) -> Self {
        Self {
            mass: spec.mass.unwrap_or(rotor_mass),
            current_gain: spec.current_gain,
            negative_stiffness: spec.negative_stiffness,
            kp: spec.kp,
            kd: spec.kd,
        }
    }

    /// Net stiffness `k_i k_p − k_s`, N/m (must be positive for levitation).
    pub fn stiffness(&self) -> f64 {
        self.current_gain * self.kp - self.negative_stiffness
    }

    /// `ω_n`, rad/s (NaN when the loop is statically unstable).
    pub fn natural_frequency(&self) -> f64 {
        (self.stiffness() / self.mass).sqrt()
    }

    pub fn damping_ratio(&self) -> f64 {
        self.current_gain * self.kd / (2.0 * self.mass * self.natural_frequency())
    }

    /// The closed loop from a disturbance force (N) to the axial displacement (m).
    pub fn closed_loop(&self) -> Result<StateSpace, StateSpaceError> {
        let m = self.mass;
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -self.stiffness() / m,
            (1, 1) => -self.current_gain * self.kd / m,
            _ => 0.0,
        });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 / m } else { 0.0 });
        let c = Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
        StateSpace::new(a, b, c, Mat::zeros(1, 1), None)?
            .with_state_names(&["z", "dz"])?
            .with_input_names(&["f_z"])?
            .with_output_names(&["z"])
    }

    /// Response to a force step of `force` N, sampled every `dt` s for `steps` steps
    /// (exact: the zero-order hold of a constant input is exact).
    pub fn step_response(
        &self,
        force: f64,
        dt: f64,
        steps: usize,
    ) -> Result<StepResponse, StateSpaceError> {
        let d = self.closed_loop()?.c2d_zoh(dt)?;
        let (phi, gam) = (d.a(), d.b());
        let mut x = [0.0f64; 2];
        let (mut t, mut z, mut i) = (
            Vec::with_capacity(steps + 1),
            Vec::with_capacity(steps + 1),
            Vec::with_capacity(steps + 1),
        );
        for k in 0..=steps {
            t.push(k as f64 * dt);
            z.push(x[0]);
            i.push(-(self.kp * x[0] + self.kd * x[1]));
            let nx = [
                phi[(0, 0)] * x[0] + phi[(0, 1)] * x[1] + gam[(0, 0)] * force,
                phi[(1, 0)] * x[0] + phi[(1, 1)] * x[1] + gam[(1, 0)] * force,
            ];
            x = nx;
        }
        Ok(StepResponse {
            time: t,
            z,
            current: i,
        })
    }
}
