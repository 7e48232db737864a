//! The signal chain of the AMB loops: the chain as built ([`SignalChain`], resolved once from the
//! rotor file's `[controller.chain]` and its per-AMB overrides, [`SignalChain::from_spec`]) and
//! its elements as continuous blocks ([`amplifier`], [`sensor`], [`delay_pade`] of one axis's
//! [`AxisChain`]; the rotor file's table of one AMB is read once, by [`SignalChain::from_spec`]).
//! Per axis `k` the loop runs
//!
//! ```text
//! e_k → controller → delay e^{−sτ} → amplifier ω_a/(s + ω_a) → plant input k
//! plant output k → sensor ω_s/(s + ω_s) → e_k
//! ```
//!
//! in the time domain `di/dt = ω_a (i_c(t − τ) − i)` (the command `i_c[k]` held) and
//! `dy_m/dt = ω_s (y − y_m)` (the reading `y_m[k]` sampled). Frequency responses use the delay
//! exactly (`e^{−jωτ}`); eigenvalue analyses use its Padé approximant of the chain's order
//! (`pade_delay`). An absent key is an ideal element (`i = i_c(t − τ)`, `y_m = y`).
//!
//! *The loop as built* ([`LoopAsBuilt`]): a magnetic bearing is run by a DSP, so where the rotor
//! file gives no `sample_rate_hz` the controller is sampled at [`DEFAULT_SAMPLE_RATE_HZ`] in every
//! analysis, the simulation and the export alike; the analog loop (no sampling) is analysed only
//! when asked for ([`LoopAsBuilt::apply`] with `analog`).

use super::{first_order_lag, pade_delay, ControllerError};
use crate::input::{ChainSpec, Discretisation, RotorSpec};
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use serde::Serialize;
use std::f64::consts::PI;

pub use crate::input::limits::DEFAULT_SAMPLE_RATE_HZ;

mod resolved;
pub use resolved::{AxisChain, SignalChain};

/// Where the loop's sample rate comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RateSource {
    /// `[controller.chain] sample_rate_hz` of the rotor file.
    File,
    /// [`DEFAULT_SAMPLE_RATE_HZ`]: the file gives none.
    Default,
    /// No sampling: the analog loop, asked for explicitly.
    Analog,
}

/// The loop every analysis of one run is made on: the rotor file's `[controller.chain]` with
/// its sample rate (or the default), its discretisation rule, delay, amplifier and sensor.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopAsBuilt {
    pub sampled: bool,
    /// Hz; None for the analog loop.
    pub sample_rate_hz: Option<f64>,
    pub rate_source: RateSource,
    /// The rule turning `C(s)` into the DSP's difference equation (None for the analog loop).
    pub discretisation: Option<Discretisation>,
    /// Computation and transport delay τ, s (None: none).
    pub delay_s: Option<f64>,
    pub amplifier_bandwidth_hz: Option<f64>,
    pub sensor_bandwidth_hz: Option<f64>,
    /// AMBs with a chain of their own (`[controller.amb.<name>]`), in name order.
    pub own_chain_ambs: Vec<String>,
}

impl LoopAsBuilt {
    /// Makes `spec`'s chains the loop as built: the default rate wherever the file gives none;
    /// with `analog`, no sampling anywhere (the analog loop asked for).
    pub fn apply(spec: &mut RotorSpec, analog: bool) -> LoopAsBuilt {
        let radial = &mut spec.controller.radial;
        let source = if analog {
            RateSource::Analog
        } else if radial.chain.sample_rate_hz.is_some() {
            RateSource::File
        } else {
            RateSource::Default
        };
        let set = |c: &mut ChainSpec| {
            if analog {
                c.sample_rate_hz = None;
            } else if c.sample_rate_hz.is_none() {
                c.sample_rate_hz = Some(DEFAULT_SAMPLE_RATE_HZ);
            }
        };
        set(&mut radial.chain);
        radial.overrides.iter_mut().for_each(|o| set(&mut o.chain));
        let c = &radial.chain;
        LoopAsBuilt {
            sampled: !analog,
            sample_rate_hz: c.sample_rate_hz,
            rate_source: source,
            discretisation: (!analog).then_some(c.discretisation),
            delay_s: c.delay_s,
            amplifier_bandwidth_hz: c.amplifier_bandwidth_hz,
            sensor_bandwidth_hz: c.sensor_bandwidth_hz,
            own_chain_ambs: radial
                .overrides
                .iter()
                .filter(|o| o.chain != *c)
                .map(|o| o.amb.clone())
                .collect(),
        }
    }

    /// The loop in words, the first line of every output.
    pub fn line(&self) -> String {
        let lag = |f: Option<f64>| f.map_or("ideal".to_string(), |f| format!("{f} Hz lag"));
        let rate = match (self.sample_rate_hz, self.rate_source) {
            (Some(f), RateSource::File) => format!("sampled at {f} Hz (the rotor file's rate)"),
            (Some(f), _) => format!(
                "sampled at {f} Hz (the default DSP rate: the rotor file gives no \
                 [controller.chain] sample_rate_hz)"
            ),
            (None, _) => "ANALOG (no sampling, asked for with --analog)".to_string(),
        };
        let rule = match self.discretisation {
            Some(Discretisation::Tustin) => ", Tustin",
            Some(Discretisation::Zoh) => ", zero-order hold",
            None => "",
        };
        let own = if self.own_chain_ambs.is_empty() {
            String::new()
        } else {
            format!("; own chain at {}", self.own_chain_ambs.join(", "))
        };
        format!(
            "loop as built: {rate}{rule}, delay {}, amplifier {}, sensor {}{own}",
            self.delay_s
                .map_or("none".to_string(), |d| format!("{:.1} µs", d * 1e6)),
            lag(self.amplifier_bandwidth_hz),
            lag(self.sensor_bandwidth_hz),
        )
    }
}

/// `ω/(s + ω)` for a bandwidth in Hz, or the unit gain when absent.
fn lag_or_unit(bandwidth_hz: Option<f64>) -> Result<StateSpace, ControllerError> {
    Ok(match bandwidth_hz {
        Some(f) => first_order_lag(2.0 * PI * f)?,
        None => StateSpace::gain(Mat::identity(1, 1))?,
    })
}

/// The amplifier block of one axis (unit gain when ideal).
pub fn amplifier(axis: &AxisChain) -> Result<StateSpace, ControllerError> {
    lag_or_unit(axis.amplifier_bandwidth_hz)
}

/// The sensor block of one axis (unit gain when ideal).
pub fn sensor(axis: &AxisChain) -> Result<StateSpace, ControllerError> {
    lag_or_unit(axis.sensor_bandwidth_hz)
}

/// The delay of one axis by its Padé approximant of `axis.pade_order` (unit gain when none).
pub fn delay_pade(axis: &AxisChain) -> Result<StateSpace, ControllerError> {
    Ok(match axis.delay() {
        Some(tau) => pade_delay(tau, axis.pade_order)?,
        None => StateSpace::gain(Mat::identity(1, 1))?,
    })
}

/// `e^{−jωτ}` exactly.
pub fn delay_factor(axis: &AxisChain, omega: f64) -> c64 {
    axis.delay()
        .map_or(c64::new(1.0, 0.0), |tau| c64::from_polar(1.0, -omega * tau))
}

/// Block-diagonal stack of `blocks` (all SISO here): inputs and outputs in order.
pub fn block_diagonal(blocks: &[StateSpace]) -> Result<StateSpace, ControllerError> {
    let Some((first, rest)) = blocks.split_first() else {
        return Err(ControllerError::NoBlocks);
    };
    Ok(rest
        .iter()
        .try_fold(first.clone(), |acc, b| acc.append(b))?)
}

/// Checks that `plant` is square with one axis of `chain` per input (or a chain of no axes:
/// every axis ideal), and gives the elements of each axis.
pub(crate) fn check_axes(
    plant: &StateSpace,
    chain: &SignalChain,
) -> Result<Vec<AxisChain>, ControllerError> {
    let (m, p) = (plant.ninputs(), plant.noutputs());
    if m != p {
        return Err(ControllerError::AxisCount {
            inputs: m,
            outputs: p,
            chains: chain.axes.len(),
        });
    }
    chain.axes_of(m)
}

/// The continuous part between the controller's output and its input, per axis `k`:
/// `sensor_k ∘ plant ∘ amplifier_k`, plus the Padé delay `delay_k` first when `pade` is true.
/// Inputs and outputs keep the plant's names.
pub fn analog_plant(
    plant: &StateSpace,
    chain: &SignalChain,
    pade: bool,
) -> Result<StateSpace, ControllerError> {
    let chains = check_axes(plant, chain)?;
    let front: Vec<StateSpace> = chains
        .iter()
        .map(|c| {
            let amp = amplifier(c)?;
            if pade {
                Ok(delay_pade(c)?.series(&amp)?)
            } else {
                Ok(amp)
            }
        })
        .collect::<Result<_, ControllerError>>()?;
    let back: Vec<StateSpace> = chains.iter().map(sensor).collect::<Result<_, _>>()?;
    let sys = block_diagonal(&front)?
        .series(plant)?
        .series(&block_diagonal(&back)?)?;
    Ok(sys
        .with_input_names(plant.inputs())?
        .with_output_names(plant.outputs())?)
}
