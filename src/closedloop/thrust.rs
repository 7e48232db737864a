//! The thrust axis (paper §7, eq. 34): one degree of freedom, `m z̈ = k_s z + k_i i + f`, levitated
//! by the PD controller `i = −(k_p z + k_d ż)`:
//!
//! ```text
//! ż = [ 0                    1          ] z + [ 0   ] f,    y = [ z ] = [  1     0  ] z
//!     [ (k_s − k_i k_p)/m    −k_i k_d/m ]     [ 1/m ]           [ i ]   [ −k_p  −k_d ]
//! ```
//!
//! natural frequency `ω_n = √((k_i k_p − k_s)/m)`, damping ratio `ζ = k_i k_d / (2 m ω_n)`, static
//! compliance `1/(k_i k_p − k_s)`: the analog loop of the paper. The DSP runs the same PD with a
//! filtered derivative `k_d s/(1 + s/ω_d)` (a sampled law cannot differentiate), sampled with the
//! signal chain ([`sampled`]); a vertical rotor's weight sets its static point ([`weight`]).
//! Time responses step the discrete loop (the analog one by its exact zero-order hold).

use crate::input::ThrustSpec;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;
use std::f64::consts::PI;

pub mod sampled;
pub mod weight;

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
    /// `ω_d/2π` of the DSP's derivative filter, Hz (the file's, else `10 k_p/(2π k_d)`, the
    /// radial PID's default).
    pub derivative_filter_hz: f64,
}

impl ThrustAxis {
    pub fn new(spec: &ThrustSpec, rotor_mass: f64) -> Self {
        Self {
            mass: spec.mass.unwrap_or(rotor_mass),
            current_gain: spec.current_gain,
            negative_stiffness: spec.negative_stiffness,
            kp: spec.kp,
            kd: spec.kd,
            derivative_filter_hz: spec
                .derivative_filter_hz
                .unwrap_or(10.0 * spec.kp / (2.0 * PI * spec.kd)),
        }
    }

    /// The same axis with the negative stiffness `ks` N/m (linearised at another point).
    pub fn with_negative_stiffness(&self, ks: f64) -> Self {
        Self {
            negative_stiffness: ks,
            ..self.clone()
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

    /// The analog closed loop from a disturbance force (N) to the axial displacement (m) and
    /// the control current (A) (module doc).
    pub fn closed_loop(&self) -> Result<StateSpace, StateSpaceError> {
        let m = self.mass;
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -self.stiffness() / m,
            (1, 1) => -self.current_gain * self.kd / m,
            _ => 0.0,
        });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 / m } else { 0.0 });
        let c = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => 1.0,
            (1, 0) => -self.kp,
            (1, 1) => -self.kd,
            _ => 0.0,
        });
        StateSpace::new(a, b, c, Mat::zeros(2, 1), None)?
            .with_state_names(&["z", "dz"])?
            .with_input_names(&["f_z"])?
            .with_output_names(&["z", "i"])
    }

    /// The analog loop's response to a force step of `force` N, sampled every `dt` s for
    /// `steps` steps (exact: the zero-order hold of a constant input is exact).
    pub fn step_response(
        &self,
        force: f64,
        dt: f64,
        steps: usize,
    ) -> Result<StepResponse, StateSpaceError> {
        Ok(step_of(&self.closed_loop()?.c2d_zoh(dt)?, force, steps, 1))
    }
}

/// Displacement beyond which a diverging step response is cut, m: no thrust bearing has a
/// gap of a metre, and the linear loop means nothing long before.
pub const DIVERGED_M: f64 = 1.0;

/// The response of the discrete loop `sys` (input: the force; outputs: `z`, `i`) to a force
/// step of `force` N over `steps` samples, `x[k+1] = A x[k] + B f`, `y[k] = C x[k] + D f`,
/// recorded every `every` samples; cut where `|z|` passes [`DIVERGED_M`].
pub fn step_of(sys: &StateSpace, force: f64, steps: usize, every: usize) -> StepResponse {
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let dt = sys.dt().unwrap_or(0.0);
    let n = a.nrows();
    let mut x = vec![0.0f64; n];
    let cap = steps / every.max(1) + 1;
    let mut r = StepResponse {
        time: Vec::with_capacity(cap),
        z: Vec::with_capacity(cap),
        current: Vec::with_capacity(cap),
    };
    for k in 0..=steps {
        let out =
            |row: usize| (0..n).map(|j| c[(row, j)] * x[j]).sum::<f64>() + d[(row, 0)] * force;
        let z = out(0);
        if k % every.max(1) == 0 {
            r.time.push(k as f64 * dt);
            r.z.push(z);
            r.current.push(out(1));
        }
        if z.is_nan() || z.abs() > DIVERGED_M {
            break;
        }
        x = (0..n)
            .map(|i| (0..n).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[(i, 0)] * force)
            .collect();
    }
    r
}
