//! The chain as built: the sample rate of the digital controller, the rule of its law and the
//! analog elements of every axis, resolved once from the rotor file.

use super::DEFAULT_SAMPLE_RATE_HZ;
use crate::control::ControllerError;
use crate::input::{ChainSpec, Discretisation, RotorSpec};
use serde::Serialize;

/// The analog elements of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AxisChain {
    /// First-order current loop bandwidth `ω_a/2π`, Hz (None: ideal).
    pub amplifier_bandwidth_hz: Option<f64>,
    /// First-order sensor bandwidth `ω_s/2π`, Hz (None: ideal).
    pub sensor_bandwidth_hz: Option<f64>,
    /// Computation and transport delay τ of the current command, s.
    pub delay_s: f64,
    /// Order (1 or 2) of the Padé approximant of the delay in eigenvalue analyses of the
    /// continuous model; frequency responses and the sampled loop use the delay exactly. An
    /// approximation of the analysis, not an element of the machine: not written with the chain.
    #[serde(skip)]
    pub pade_order: usize,
}

impl Default for AxisChain {
    /// Ideal elements, no delay; the Padé order of the rotor file's default (2).
    fn default() -> Self {
        Self {
            amplifier_bandwidth_hz: None,
            sensor_bandwidth_hz: None,
            delay_s: 0.0,
            pade_order: ChainSpec::default().pade_order,
        }
    }
}

/// The chain of the machine as built: the sample rate, the rule of the DSP's law and the chain
/// of every axis (x, y of each AMB in file order). It is the one form of the chain below the
/// rotor file: the design, its checks, the loop transfer and the simulation take it.
///
/// The sample rate is an `Option` because the one distinction an analysis makes is whether the
/// loop is sampled: `Some(f_s)` is the DSP's loop (the law discretised by `discretisation`, the
/// plant held over `T = 1/f_s`), `None` the analog loop (no DSP, asked for explicitly: the
/// continuous law, the delay exact in frequency responses and by its Padé approximant of each
/// axis's `pade_order` in eigenvalue analyses). The analog elements are the same in both, so
/// one type carries them; a separate analog type would repeat them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalChain {
    /// The DSP's sample rate `f_s`, Hz; None for the analog loop.
    pub sample_rate_hz: Option<f64>,
    /// The rule of the DSP's law (`[controller.chain] discretisation`; Tustin by default);
    /// unused by the analog loop.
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
            sample_rate_hz: Some(sample_rate_hz),
            discretisation: Discretisation::default(),
            axes: Vec::new(),
        }
    }

    /// The analog loop (no DSP) of the axes `axes` (empty: every axis ideal).
    pub fn analog_loop(axes: Vec<AxisChain>) -> Self {
        Self {
            sample_rate_hz: None,
            discretisation: Discretisation::default(),
            axes,
        }
    }

    /// The chain of the rotor file: `[controller.chain]` and its per-AMB overrides; the sample
    /// rate from the file, else [`DEFAULT_SAMPLE_RATE_HZ`]. Error if the AMBs are sampled at
    /// different rates.
    pub fn from_spec(spec: &RotorSpec) -> Result<Self, ControllerError> {
        let mut out = Self::as_written(spec)?;
        out.sample_rate_hz.get_or_insert(DEFAULT_SAMPLE_RATE_HZ);
        out.check()?;
        Ok(out)
    }

    /// The chain as the rotor file writes it: as [`SignalChain::from_spec`], but the analog
    /// loop (no sample rate) where no table gives a rate (the design's loop, whose rate
    /// [`crate::control::LoopAsBuilt::apply`] has set or removed).
    pub fn as_written(spec: &RotorSpec) -> Result<Self, ControllerError> {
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
            // One DSP runs every axis by one rule: an AMB's own rule other than the loop's is
            // refused, not silently replaced by it.
            if c.discretisation != radial.chain.discretisation {
                return Err(ControllerError::MixedSampling);
            }
            let ax = AxisChain::of_table(&c);
            axes.extend([ax, ax]);
        }
        let out = Self {
            sample_rate_hz: rate,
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
        self.sample_rate_hz = Some(sample_rate_hz);
        self
    }

    /// The same analog elements without the DSP: the analog loop.
    pub fn analog(&self) -> Self {
        Self {
            sample_rate_hz: None,
            ..self.clone()
        }
    }

    /// The same chain with every axis's delay multiplied by `factor`.
    pub fn with_delays_scaled(&self, factor: f64) -> Self {
        Self {
            axes: self
                .axes
                .iter()
                .map(|a| AxisChain {
                    delay_s: a.delay_s * factor,
                    ..*a
                })
                .collect(),
            ..self.clone()
        }
    }

    /// True for the DSP's loop (a sample rate), false for the analog loop.
    pub fn is_sampled(&self) -> bool {
        self.sample_rate_hz.is_some()
    }

    /// The sample time `T = 1/f_s`, s; None for the analog loop.
    pub fn sample_time_s(&self) -> Option<f64> {
        self.sample_rate_hz.map(|f| 1.0 / f)
    }

    /// `(T, rule)` of the DSP's loop; None for the analog loop.
    pub fn sampling(&self) -> Option<(f64, Discretisation)> {
        self.sample_time_s().map(|t| (t, self.discretisation))
    }

    /// The DSP's sample rate, Hz: an error for the analog loop, which no digital controller
    /// runs.
    pub fn dsp_rate_hz(&self) -> Result<f64, ControllerError> {
        self.sample_rate_hz
            .ok_or(ControllerError::DigitalInAnalogLoop)
    }

    /// `(T, rule)` of the DSP's loop: an error for the analog loop, as
    /// [`SignalChain::dsp_rate_hz`].
    pub fn dsp_sampling(&self) -> Result<(f64, Discretisation), ControllerError> {
        self.sampling().ok_or(ControllerError::DigitalInAnalogLoop)
    }

    /// The chain of each of `n_axes` axes as a rotor file's table gives it (the inverse of
    /// [`AxisChain::of_table`]): its lags, its delay (none when zero), its Padé order, this
    /// chain's sample rate and rule.
    pub fn axis_tables(&self, n_axes: usize) -> Vec<ChainSpec> {
        (0..n_axes)
            .map(|k| {
                let a = self.axis(k);
                ChainSpec {
                    amplifier_bandwidth_hz: a.amplifier_bandwidth_hz,
                    sensor_bandwidth_hz: a.sensor_bandwidth_hz,
                    delay_s: a.delay(),
                    pade_order: a.pade_order,
                    sample_rate_hz: self.sample_rate_hz,
                    discretisation: self.discretisation,
                }
            })
            .collect()
    }

    /// Axis `k`'s elements (ideal when not given).
    pub fn axis(&self, k: usize) -> AxisChain {
        self.axes.get(k).copied().unwrap_or_default()
    }

    /// The elements of each of `n_axes` axes: the chain's own (one per axis), or every axis
    /// ideal when it gives none; error when it gives another number.
    pub fn axes_of(&self, n_axes: usize) -> Result<Vec<AxisChain>, ControllerError> {
        if !self.axes.is_empty() && self.axes.len() != n_axes {
            return Err(ControllerError::AxisCount {
                inputs: n_axes,
                outputs: n_axes,
                chains: self.axes.len(),
            });
        }
        Ok((0..n_axes).map(|k| self.axis(k)).collect())
    }

    /// Whether every axis is ideal: no amplifier or sensor lag, no delay.
    pub fn is_ideal(&self) -> bool {
        self.axes.iter().all(AxisChain::is_ideal)
    }

    /// Checks the values: a positive finite sample rate (when sampled), positive finite
    /// bandwidths, a finite delay ≥ 0.
    pub fn check(&self) -> Result<(), ControllerError> {
        if let Some(fs) = self.sample_rate_hz.filter(|f| !(f.is_finite() && *f > 0.0)) {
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
    /// delay (zero when absent), its Padé order.
    pub(crate) fn of_table(c: &ChainSpec) -> Self {
        Self {
            amplifier_bandwidth_hz: c.amplifier_bandwidth_hz,
            sensor_bandwidth_hz: c.sensor_bandwidth_hz,
            delay_s: c.delay_s.unwrap_or(0.0),
            pade_order: c.pade_order,
        }
    }

    /// The delay τ, None when there is none (zero).
    pub fn delay(&self) -> Option<f64> {
        (self.delay_s > 0.0).then_some(self.delay_s)
    }

    /// No amplifier or sensor lag and no delay (the Padé order is then unused).
    pub fn is_ideal(&self) -> bool {
        self.amplifier_bandwidth_hz.is_none()
            && self.sensor_bandwidth_hz.is_none()
            && self.delay_s == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sampled loop and the analog loop of one chain: the same analog elements, a sample
    /// time `1/f_s` and the rule for the first, none for the second; the DSP's rate is refused
    /// for the analog loop (no digital controller runs it).
    #[test]
    fn the_analog_loop_is_the_chain_without_its_sampling() {
        let chain = SignalChain {
            axes: vec![
                AxisChain {
                    delay_s: 2e-5,
                    amplifier_bandwidth_hz: Some(3000.0),
                    ..AxisChain::default()
                };
                2
            ],
            ..SignalChain::ideal(20_000.0)
        }
        .with_discretisation(Discretisation::Zoh);
        assert!(chain.is_sampled());
        assert_eq!(
            chain.sampling(),
            Some((1.0 / 20_000.0, Discretisation::Zoh))
        );
        assert_eq!(chain.dsp_rate_hz(), Ok(20_000.0));
        let analog = chain.analog();
        assert!(!analog.is_sampled());
        assert_eq!(analog.sampling(), None);
        assert_eq!(analog.axes, chain.axes);
        assert_eq!(
            analog.dsp_rate_hz(),
            Err(ControllerError::DigitalInAnalogLoop)
        );
        assert_eq!(analog.with_sample_rate(20_000.0), chain);
    }

    /// An axis with a delay of zero has no delay (the file's absent key); a Padé order alone
    /// does not make an axis non-ideal; a chain of no axes is ideal on any number of axes and
    /// one of another number of axes is refused.
    #[test]
    fn zero_delay_is_no_delay_and_the_axis_count_is_checked() {
        let first = AxisChain {
            pade_order: 1,
            ..AxisChain::default()
        };
        assert!(first.is_ideal());
        assert_eq!(first.delay(), None);
        assert_eq!(AxisChain::default().pade_order, 2);
        let ideal = SignalChain::ideal(1e4);
        assert_eq!(ideal.axes_of(3), Ok(vec![AxisChain::default(); 3]));
        let two = SignalChain {
            axes: vec![first; 2],
            ..ideal
        };
        assert_eq!(
            two.axes_of(4),
            Err(ControllerError::AxisCount {
                inputs: 4,
                outputs: 4,
                chains: 2
            })
        );
        let doubled = SignalChain {
            axes: vec![AxisChain {
                delay_s: 1e-5,
                ..first
            }],
            ..two
        }
        .with_delays_scaled(2.0);
        assert_eq!(doubled.axis(0).delay(), Some(2e-5));
    }
}
