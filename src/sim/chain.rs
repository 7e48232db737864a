//! The signal chain of the simulation (`[controller.chain]`, per AMB with its overrides): the
//! sample rate of the digital controller (10 kHz when absent) and per axis
//!
//! ```text
//! command i_c[k] (held) → delay τ → amplifier  di/dt = ω_a (i_c(t − τ) − i)  → coil current i
//! sensor displacement y → sensor  dy_m/dt = ω_s (y − y_m)  → sampled reading y_m[k]
//! ```
//!
//! (an absent bandwidth is an ideal element: `i = i_c(t − τ)`, `y_m = y`). The same chain is
//! integrated in the nonlinear simulation ([`super::engine`]) and discretised exactly for the
//! linear checks ([`sampled_plant`]: the design's sampled plant, [`crate::control::sampled_plant`],
//! zero-order hold with the input delay).

use super::SimError;
use crate::input::RotorSpec;
use crate::statespace::StateSpace;
use faer::Mat;
use serde::Serialize;

/// The default sample rate of the digital controller, Hz.
pub const DEFAULT_SAMPLE_RATE_HZ: f64 = crate::control::DEFAULT_SAMPLE_RATE_HZ;

/// The analog elements of one axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AxisChain {
    /// First-order current loop bandwidth `ω_a/2π`, Hz (None: ideal).
    pub amplifier_bandwidth_hz: Option<f64>,
    /// First-order sensor bandwidth `ω_s/2π`, Hz (None: ideal).
    pub sensor_bandwidth_hz: Option<f64>,
    /// Computation and transport delay τ of the current command, s.
    pub delay_s: f64,
}

/// The sample rate and the chain of every axis (x, y of each AMB in file order).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalChain {
    pub sample_rate_hz: f64,
    /// The rule of the DSP's law (`[controller.chain] discretisation`; Tustin by default).
    pub discretisation: crate::input::Discretisation,
    /// One per axis; empty: every axis ideal.
    pub axes: Vec<AxisChain>,
}

impl Default for SignalChain {
    fn default() -> Self {
        Self::ideal(DEFAULT_SAMPLE_RATE_HZ)
    }
}

impl SignalChain {
    /// Ideal amplifier and sensor, no delay, sampled at `sample_rate_hz`.
    pub fn ideal(sample_rate_hz: f64) -> Self {
        Self {
            sample_rate_hz,
            discretisation: crate::input::Discretisation::default(),
            axes: Vec::new(),
        }
    }

    /// The chain of the rotor file: `[controller.chain]` and its per-AMB overrides; the sample
    /// rate from the file, else 10 kHz. Error if the AMBs are sampled at different rates.
    pub fn from_spec(spec: &RotorSpec) -> Result<Self, SimError> {
        let radial = &spec.controller.radial;
        let mut rate: Option<f64> = None;
        let mut axes = Vec::with_capacity(2 * spec.ambs.len());
        for a in &spec.ambs {
            let c = radial.for_amb(&a.name).chain;
            if let Some(f) = c.sample_rate_hz {
                if rate.is_some_and(|r| r != f) {
                    return Err(SimError::MixedSampleRates {
                        amb: a.name.clone(),
                        rate_hz: f,
                        other_hz: rate.unwrap_or(f),
                    });
                }
                rate = Some(f);
            }
            let ax = AxisChain {
                amplifier_bandwidth_hz: c.amplifier_bandwidth_hz,
                sensor_bandwidth_hz: c.sensor_bandwidth_hz,
                delay_s: c.delay_s.unwrap_or(0.0),
            };
            axes.extend([ax, ax]);
        }
        let out = Self {
            sample_rate_hz: rate.unwrap_or(DEFAULT_SAMPLE_RATE_HZ),
            discretisation: radial.chain.discretisation,
            axes,
        };
        out.check()?;
        Ok(out)
    }

    /// The same chain with another rule for the DSP's law.
    pub fn with_discretisation(mut self, rule: crate::input::Discretisation) -> Self {
        self.discretisation = rule;
        self
    }

    /// The same chain at another sample rate.
    pub fn with_sample_rate(mut self, sample_rate_hz: f64) -> Self {
        self.sample_rate_hz = sample_rate_hz;
        self
    }

    /// The chain of each of `n_axes` axes as a rotor file's table gives it (the form of the
    /// design's loops): its lags, its delay (none when zero), this chain's sample rate and rule.
    pub fn axis_tables(&self, n_axes: usize) -> Vec<crate::input::SignalChain> {
        (0..n_axes)
            .map(|k| {
                let a = self.axis(k);
                crate::input::SignalChain {
                    amplifier_bandwidth_hz: a.amplifier_bandwidth_hz,
                    sensor_bandwidth_hz: a.sensor_bandwidth_hz,
                    delay_s: (a.delay_s > 0.0).then_some(a.delay_s),
                    sample_rate_hz: Some(self.sample_rate_hz),
                    discretisation: self.discretisation,
                    ..Default::default()
                }
            })
            .collect()
    }

    /// Axis `k`'s elements (ideal when not given).
    pub fn axis(&self, k: usize) -> AxisChain {
        self.axes.get(k).copied().unwrap_or_default()
    }

    /// Whether any axis has an amplifier or sensor lag or a delay.
    pub fn is_ideal(&self) -> bool {
        self.axes.iter().all(|a| *a == AxisChain::default())
    }

    /// Checks the values: a positive finite sample rate, positive finite bandwidths, a finite
    /// delay ≥ 0.
    pub fn check(&self) -> Result<(), SimError> {
        let fs = self.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(SimError::BadValue {
                what: "the sample rate",
                must: "positive",
                value: fs,
                unit: "Hz",
            });
        }
        for (k, a) in self.axes.iter().enumerate() {
            for (what, v) in [
                ("amplifier_bandwidth_hz", a.amplifier_bandwidth_hz),
                ("sensor_bandwidth_hz", a.sensor_bandwidth_hz),
            ] {
                if let Some(f) = v.filter(|f| !(f.is_finite() && *f > 0.0)) {
                    return Err(SimError::BadChainValue {
                        axis: k,
                        key: what,
                        must: "positive",
                        value: f,
                    });
                }
            }
            if !(a.delay_s.is_finite() && a.delay_s >= 0.0) {
                return Err(SimError::BadChainValue {
                    axis: k,
                    key: "delay_s",
                    must: "finite and ≥ 0",
                    value: a.delay_s,
                });
            }
        }
        Ok(())
    }
}

pub use crate::closedloop::sampled_loop::SampledPlant;

/// The plant `ẋ = A x + B i`, `y = C x` (one input and one output per axis) with each axis'
/// amplifier and sensor lags and delays, zero-order-hold discretised at `t`: the sampled plant of
/// the design's analyses ([`crate::control::sampled_plant`] on the chain of every axis,
/// [`SignalChain::axis_tables`]; states: the amplifier lags, the plant's, the sensors', then
/// the delay registers, the plant's located by [`SampledPlant::plant_states`]).
pub fn sampled_plant(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    chain: &SignalChain,
    t: f64,
) -> Result<SampledPlant, SimError> {
    let na = b.ncols();
    let part = StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(na, na), None)?;
    let tables = chain.axis_tables(na);
    Ok(crate::closedloop::rejection::sampled_part(
        &part, &tables, t,
    )?)
}
