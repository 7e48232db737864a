//! The chain as built: the sample rate of the digital controller, the rule of its law and the
//! analog elements of every axis, resolved once from the rotor file.

use super::DEFAULT_SAMPLE_RATE_HZ;
use crate::control::ControllerError;
use crate::input::{ChainSpec, Discretisation, RotorSpec};
use serde::Serialize;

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

/// The chain of the machine as built: the sample rate, the rule of the DSP's law and the chain
/// of every axis (x, y of each AMB in file order).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalChain {
    pub sample_rate_hz: f64,
    /// The rule of the DSP's law (`[controller.chain] discretisation`; Tustin by default).
    pub discretisation: Discretisation,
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
            discretisation: Discretisation::default(),
            axes: Vec::new(),
        }
    }

    /// The chain of the rotor file: `[controller.chain]` and its per-AMB overrides; the sample
    /// rate from the file, else [`DEFAULT_SAMPLE_RATE_HZ`]. Error if the AMBs are sampled at
    /// different rates.
    pub fn from_spec(spec: &RotorSpec) -> Result<Self, ControllerError> {
        let radial = &spec.controller.radial;
        let mut rate: Option<f64> = None;
        let mut axes = Vec::with_capacity(2 * spec.ambs.len());
        for a in &spec.ambs {
            let c = radial.for_amb(&a.name).chain;
            if let Some(f) = c.sample_rate_hz {
                if rate.is_some_and(|r| r != f) {
                    return Err(ControllerError::MixedSampleRates {
                        amb: a.name.clone(),
                        rate_hz: f,
                        other_hz: rate.unwrap_or(f),
                    });
                }
                rate = Some(f);
            }
            let ax = AxisChain::of_table(&c);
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
    pub fn with_discretisation(mut self, rule: Discretisation) -> Self {
        self.discretisation = rule;
        self
    }

    /// The same chain at another sample rate.
    pub fn with_sample_rate(mut self, sample_rate_hz: f64) -> Self {
        self.sample_rate_hz = sample_rate_hz;
        self
    }

    /// The sample time `1/f_s`, s.
    pub fn sample_time_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// The chain of each of `n_axes` axes as a rotor file's table gives it (the form of the
    /// design's loops): its lags, its delay (none when zero), this chain's sample rate and rule.
    pub fn axis_tables(&self, n_axes: usize) -> Vec<ChainSpec> {
        (0..n_axes)
            .map(|k| {
                let a = self.axis(k);
                ChainSpec {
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
    pub fn check(&self) -> Result<(), ControllerError> {
        let fs = self.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ControllerError::SampleRate { value: fs });
        }
        for (k, a) in self.axes.iter().enumerate() {
            for (what, v) in [
                ("amplifier_bandwidth_hz", a.amplifier_bandwidth_hz),
                ("sensor_bandwidth_hz", a.sensor_bandwidth_hz),
            ] {
                if let Some(f) = v.filter(|f| !(f.is_finite() && *f > 0.0)) {
                    return Err(ControllerError::BadChainValue {
                        axis: k,
                        key: what,
                        must: "positive",
                        value: f,
                    });
                }
            }
            if !(a.delay_s.is_finite() && a.delay_s >= 0.0) {
                return Err(ControllerError::BadChainValue {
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

impl AxisChain {
    /// The elements of one AMB's table (`[controller.chain]` with its override): its lags, its
    /// delay (zero when absent).
    pub fn of_table(c: &ChainSpec) -> Self {
        Self {
            amplifier_bandwidth_hz: c.amplifier_bandwidth_hz,
            sensor_bandwidth_hz: c.sensor_bandwidth_hz,
            delay_s: c.delay_s.unwrap_or(0.0),
        }
    }
}
