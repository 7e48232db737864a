//! The "PID" of eq. 27: a gain times a double lead-lag, with an optional integral (§5.2 gives it
//! 3 states per axis):
//!
//! ```text
//! C(s) = K [ (α1 T1 s + 1)/(T1 s + 1) · (α2 T2 s + 1)/(T2 s + 1) + 1/(T_i s) ]
//! ```
//!
//! Realised from the transfer function (not from the garbled printed matrices): each section is
//! `(α T s + 1)/(T s + 1) = α + (1 − α)/(T s + 1)`, state `ẋ = (v − x)/T`, output
//! `(1 − α) x + α v`; in series, plus the integrator `ẋ3 = e / T_i`:
//!
//! ```text
//! A = [ −1/T1         0      0 ]   B = [ 1/T1  ]   C = K [ α2 (1 − α1), 1 − α2, 1 ]   D = K α1 α2
//!     [ (1 − α1)/T2  −1/T2   0 ]       [ α1/T2 ]
//!     [ 0             0      0 ]       [ 1/T_i ]
//! ```

use crate::input::PidSpec;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::{c64, Mat};

/// One axis' lead-lag controller.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LeadLag {
    /// K, A/m
    pub gain: f64,
    pub alpha1: f64,
    pub alpha2: f64,
    /// T1, s
    pub t1_s: f64,
    /// T2, s
    pub t2_s: f64,
    /// T_i, s (None: no integral action)
    pub integral_time_s: Option<f64>,
}

impl LeadLag {
    pub fn new(spec: &PidSpec, gain: f64) -> Self {
        Self {
            gain,
            alpha1: spec.alpha1,
            alpha2: spec.alpha2,
            t1_s: spec.t1,
            t2_s: spec.t2,
            integral_time_s: spec.integral_time,
        }
    }

    /// Eq. 27 (with the integral) evaluated at `s`.
    pub fn transfer(&self, s: c64) -> c64 {
        let one = c64::new(1.0, 0.0);
        let sec = |a: f64, t: f64| (s * (a * t) + one) / (s * t + one);
        let integral = self
            .integral_time_s
            .map_or(c64::new(0.0, 0.0), |ti| one / (s * ti));
        (sec(self.alpha1, self.t1_s) * sec(self.alpha2, self.t2_s) + integral) * self.gain
    }

    /// The realisation above: `(A, B, C, D)` of 2 states, 3 with the integral.
    pub fn matrices(&self) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        let (a1, a2, t1, t2, k) = (self.alpha1, self.alpha2, self.t1_s, self.t2_s, self.gain);
        let n = if self.integral_time_s.is_some() { 3 } else { 2 };
        let mut a = Mat::zeros(n, n);
        a[(0, 0)] = -1.0 / t1;
        a[(1, 0)] = (1.0 - a1) / t2;
        a[(1, 1)] = -1.0 / t2;
        let mut b = Mat::zeros(n, 1);
        b[(0, 0)] = 1.0 / t1;
        b[(1, 0)] = a1 / t2;
        let mut c = Mat::zeros(1, n);
        c[(0, 0)] = k * a2 * (1.0 - a1);
        c[(0, 1)] = k * (1.0 - a2);
        if let Some(ti) = self.integral_time_s {
            b[(2, 0)] = 1.0 / ti;
            c[(0, 2)] = k;
        }
        let d = Mat::from_fn(1, 1, |_, _| k * a1 * a2);
        (a, b, c, d)
    }

    /// As a state-space system named `pid_<axis>`.
    pub fn state_space(&self, axis: &str) -> Result<StateSpace, StateSpaceError> {
        let (a, b, c, d) = self.matrices();
        let n = a.nrows();
        let states: Vec<String> = (0..n).map(|i| format!("pid_{axis}_{i}")).collect();
        StateSpace::new(a, b, c, d, None)?
            .with_state_names(&states)?
            .with_input_names(&[format!("e_{axis}")])?
            .with_output_names(&[format!("i_{axis}")])
    }
}

/// The second-order sensor filter `ω_f² / (s² + 2 ζ ω_f s + ω_f²)`, states `(x_f, ẋ_f)`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SensorFilter {
    /// ω_f, rad/s
    pub omega_rad_s: f64,
    /// ζ
    pub damping_ratio: f64,
}

impl SensorFilter {
    pub fn matrices(&self) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        let w = self.omega_rad_s;
        let mut a = Mat::zeros(2, 2);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -w * w;
        a[(1, 1)] = -2.0 * self.damping_ratio * w;
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { w * w } else { 0.0 });
        let c = Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
        (a, b, c, Mat::zeros(1, 1))
    }

    /// As a state-space system (m → m), states `filter_<axis>`, `dfilter_<axis>`.
    pub fn state_space(&self, axis: &str) -> Result<StateSpace, StateSpaceError> {
        let (a, b, c, d) = self.matrices();
        StateSpace::new(a, b, c, d, None)?
            .with_state_names(&[format!("filter_{axis}"), format!("dfilter_{axis}")])?
            .with_input_names(&[format!("u_{axis}")])?
            .with_output_names(&[format!("e_{axis}")])
    }

    pub fn transfer(&self, s: c64) -> c64 {
        let w = self.omega_rad_s;
        c64::new(w * w, 0.0) / (s * s + s * (2.0 * self.damping_ratio * w) + w * w)
    }
}
