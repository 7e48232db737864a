//! The AMB actuator of one radial axis (differential driving, docs/method.md §5), and the optional
//! signal-chain blocks around the controller.
//!
//! Force law of the two opposed magnets, with `k = μ0 N² A cos α / 4`:
//! `f = k [(i0 + i)² / (g0 − x)² − (i0 − i)² / (g0 + x)²]`, whose linearisation at `i = x = 0` is
//! `f = k_i i + k_s x`, `k_i = 4 k i0 / g0²`, `k_s = 4 k i0² / g0³` (`k_s > 0` destabilises — the
//! sign used by every analysis here). The control current is clipped to `±i_max` and each coil
//! current `i0 ± i` to `≥ 0`.
//!
//! Signal chain (state-space blocks): amplifier and sensor as first-order lags
//! `ω_c / (s + ω_c)`, and a digital delay `e^{−sτ}` by its Padé approximant of order 1 or 2.

use crate::input::Amb;
use crate::plant::AxisPoint;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;

/// One AMB axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator {
    pub current_gain: f64,
    pub negative_stiffness: f64,
    /// `(k, i0, g0)` of the magnetic circuit, when known.
    pub circuit: Option<(f64, f64, f64)>,
    pub current_limit: Option<f64>,
}

impl Actuator {
    pub fn new(amb: &Amb) -> Self {
        Self {
            current_gain: amb.current_gain,
            negative_stiffness: amb.negative_stiffness,
            circuit: amb
                .circuit
                .as_ref()
                .map(|c| (c.force_constant(), c.bias_current, c.air_gap)),
            current_limit: amb.current_limit,
        }
    }

    /// This axis linearised at the centre with the static control current `i_s`
    /// ([`crate::plant::operating_point`]: `k_s (1 + (i_s/i_0)²)` below the bias).
    pub fn at_static_current(&self, i_s: f64) -> AxisPoint {
        let bias = self.circuit.map(|(_, i0, _)| i0);
        AxisPoint::new(self.current_gain, self.negative_stiffness, bias, i_s)
    }

    /// The control current after the amplifier's limit.
    pub fn limit(&self, i: f64) -> f64 {
        match self.current_limit {
            Some(l) => i.clamp(-l, l),
            None => i,
        }
    }

    /// `f = k_i i + k_s x` (current limited).
    pub fn linear_force(&self, i: f64, x: f64) -> f64 {
        self.current_gain * self.limit(i) + self.negative_stiffness * x
    }

    /// The nonlinear force law (current limited, coil currents not below zero); the linear law
    /// when no magnetic circuit is given. `x` must stay inside the gap: `|x| < g0`.
    pub fn force(&self, i: f64, x: f64) -> f64 {
        let Some((k, i0, g0)) = self.circuit else {
            return self.linear_force(i, x);
        };
        let i = self.limit(i);
        let (up, down) = ((i0 + i).max(0.0), (i0 - i).max(0.0));
        k * (up * up / (g0 - x).powi(2) - down * down / (g0 + x).powi(2))
    }
}

/// A first-order lag `ω_c / (s + ω_c)` (amplifier or sensor bandwidth, `ω_c` in rad/s).
pub fn first_order_lag(omega_c: f64) -> Result<StateSpace, StateSpaceError> {
    let one = |v: f64| Mat::from_fn(1, 1, |_, _| v);
    StateSpace::new(one(-omega_c), one(omega_c), one(1.0), one(0.0), None)
}

/// Padé approximant of the delay `e^{−sτ}`: order 1 `(1 − sτ/2)/(1 + sτ/2)`, order 2
/// `(1 − sτ/2 + (sτ)²/12)/(1 + sτ/2 + (sτ)²/12)`, in controllable canonical form.
pub fn pade_delay(tau: f64, order: usize) -> Result<StateSpace, StateSpaceError> {
    match order {
        1 => {
            // (1 − sτ/2)/(1 + sτ/2) = −1 + 2 (2/τ)/(s + 2/τ)
            let p = 2.0 / tau;
            let one = |v: f64| Mat::from_fn(1, 1, |_, _| v);
            StateSpace::new(one(-p), one(1.0), one(2.0 * p), one(-1.0), None)
        }
        2 => {
            // Monic in s: (s² − 6s/τ + 12/τ²)/(s² + 6s/τ + 12/τ²) = 1 + (−12 s/τ)/(s² + 6s/τ + 12/τ²)
            let (a1, a0) = (6.0 / tau, 12.0 / (tau * tau));
            let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => 1.0,
                (1, 0) => -a0,
                (1, 1) => -a1,
                _ => 0.0,
            });
            let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
            let c = Mat::from_fn(1, 2, |_, j| if j == 1 { -2.0 * a1 } else { 0.0 });
            StateSpace::new(a, b, c, Mat::from_fn(1, 1, |_, _| 1.0), None)
        }
        _ => Err(StateSpaceError::Singular("Padé order must be 1 or 2")),
    }
}
