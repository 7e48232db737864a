//! The PID controller with a filtered derivative, from measured displacement `x` (m) to control
//! current (A):
//!
//! ```text
//! i = −C(s) x,   C(s) = k_p + k_i / s + k_d s / (1 + s/ω_d)
//! ```
//!
//! Realisation (states: the integral `∫x dt`, then the derivative filter state `x_d`):
//! `k_d s/(1 + s/ω_d) = k_d ω_d − k_d ω_d² /(s + ω_d)`, so with `ẋ_d = −ω_d x_d + x`
//!
//! ```text
//! A = [ 0    0   ]   B = [ 1 ]   C = [ k_i, −k_d ω_d² ]   D = k_p + k_d ω_d
//!     [ 0  −ω_d  ]       [ 1 ]
//! ```
//!
//! A zero `k_i` drops the integrator state, a zero `k_d` the filter state. The default
//! `ω_d = 10 k_p / k_d` is the textbook filter `T_d / N` with `N = 10` (`T_d = k_d / k_p`).

use super::ControllerError;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::{c64, Mat};

/// PID gains of one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Pid {
    /// k_p, A/m
    pub kp: f64,
    /// k_i, A/(m s)
    pub ki: f64,
    /// k_d, A s/m
    pub kd: f64,
    /// ω_d / 2π, Hz: the derivative's first-order filter (None when `k_d = 0`).
    pub derivative_filter_hz: Option<f64>,
}

impl Pid {
    /// Checks that the gains are finite and non-negative, not all zero, and that a derivative
    /// has a positive finite filter.
    pub fn new(
        kp: f64,
        ki: f64,
        kd: f64,
        derivative_filter_hz: Option<f64>,
    ) -> Result<Self, ControllerError> {
        for (what, v) in [("kp", kp), ("ki", ki), ("kd", kd)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControllerError::BadValue {
                    what,
                    must: "finite and not negative",
                    value: v,
                });
            }
        }
        if kp == 0.0 && ki == 0.0 && kd == 0.0 {
            return Err(ControllerError::BadValue {
                what: "kp + ki + kd",
                must: "above zero",
                value: 0.0,
            });
        }
        let filter = if kd > 0.0 { derivative_filter_hz } else { None };
        match filter {
            Some(f) if !(f.is_finite() && f > 0.0) => Err(ControllerError::BadValue {
                what: "derivative_filter_hz",
                must: "finite and positive",
                value: f,
            }),
            None if kd > 0.0 => Err(ControllerError::BadValue {
                what: "derivative_filter_hz",
                must: "given with kd > 0",
                value: f64::NAN,
            }),
            _ => Ok(Self {
                kp,
                ki,
                kd,
                derivative_filter_hz: filter,
            }),
        }
    }

    /// `ω_d`, rad/s (infinite without a derivative).
    pub fn derivative_filter(&self) -> f64 {
        self.derivative_filter_hz
            .map_or(f64::INFINITY, |f| 2.0 * std::f64::consts::PI * f)
    }

    /// `C(s)` of the module doc at one complex point.
    pub fn transfer(&self, s: c64) -> c64 {
        let wd = self.derivative_filter();
        let one = c64::new(1.0, 0.0);
        let integral = if self.ki != 0.0 {
            c64::new(self.ki, 0.0) / s
        } else {
            c64::new(0.0, 0.0)
        };
        let derivative = if self.kd > 0.0 {
            s * self.kd / (one + s / wd)
        } else {
            c64::new(0.0, 0.0)
        };
        c64::new(self.kp, 0.0) + integral + derivative
    }

    /// The realisation of the module doc (default signal names).
    pub fn state_space(&self) -> Result<StateSpace, StateSpaceError> {
        let wd = self.derivative_filter();
        let mut diag = Vec::new();
        let mut out = Vec::new();
        if self.ki != 0.0 {
            diag.push(0.0);
            out.push(self.ki);
        }
        let mut d = self.kp;
        if self.kd > 0.0 {
            diag.push(-wd);
            out.push(-self.kd * wd * wd);
            d += self.kd * wd;
        }
        let n = diag.len();
        let a = Mat::from_fn(n, n, |i, j| if i == j { diag[i] } else { 0.0 });
        let b = Mat::from_fn(n, 1, |_, _| 1.0);
        let c = Mat::from_fn(1, n, |_, j| out[j]);
        StateSpace::new(a, b, c, Mat::from_fn(1, 1, |_, _| d), None)
    }
}
