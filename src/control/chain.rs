//! The signal chain of the AMB loops as continuous blocks (module `input::SignalChain` holds
//! the keys): per axis `k` the loop runs
//!
//! ```text
//! e_k → controller → delay e^{−sτ} → amplifier ω_a/(s + ω_a) → plant input k
//! plant output k → sensor ω_s/(s + ω_s) → e_k
//! ```
//!
//! Frequency responses use the delay exactly (`e^{−jωτ}`); eigenvalue analyses use its Padé
//! approximant of the chain's order (`pade_delay`). An absent key is an ideal element.

use super::{first_order_lag, pade_delay, ControllerError};
use crate::input::SignalChain;
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// `ω/(s + ω)` for a bandwidth in Hz, or the unit gain when absent.
fn lag_or_unit(bandwidth_hz: Option<f64>) -> Result<StateSpace, ControllerError> {
    Ok(match bandwidth_hz {
        Some(f) => first_order_lag(2.0 * PI * f)?,
        None => StateSpace::gain(Mat::identity(1, 1))?,
    })
}

/// The amplifier block of one axis (unit gain when ideal).
pub fn amplifier(chain: &SignalChain) -> Result<StateSpace, ControllerError> {
    lag_or_unit(chain.amplifier_bandwidth_hz)
}

/// The sensor block of one axis (unit gain when ideal).
pub fn sensor(chain: &SignalChain) -> Result<StateSpace, ControllerError> {
    lag_or_unit(chain.sensor_bandwidth_hz)
}

/// The delay of one axis by its Padé approximant of `chain.pade_order` (unit gain when absent).
pub fn delay_pade(chain: &SignalChain) -> Result<StateSpace, ControllerError> {
    Ok(match chain.delay_s {
        Some(tau) => pade_delay(tau, chain.pade_order)?,
        None => StateSpace::gain(Mat::identity(1, 1))?,
    })
}

/// `e^{−jωτ}` exactly.
pub fn delay_factor(chain: &SignalChain, omega: f64) -> c64 {
    chain
        .delay_s
        .map_or(c64::new(1.0, 0.0), |tau| c64::from_polar(1.0, -omega * tau))
}

/// The sample time `1/f_s` of a digital controller, None for an analog one.
pub fn sample_time(chain: &SignalChain) -> Option<f64> {
    chain.sample_rate_hz.map(|f| 1.0 / f)
}

/// Block-diagonal stack of `blocks` (all SISO here): inputs and outputs in order.
pub fn block_diagonal(blocks: &[StateSpace]) -> Result<StateSpace, ControllerError> {
    let Some((first, rest)) = blocks.split_first() else {
        return Err(ControllerError::Loop("no blocks to stack".into()));
    };
    Ok(rest
        .iter()
        .try_fold(first.clone(), |acc, b| acc.append(b))?)
}

/// Checks that `plant` is square with one chain per axis.
pub(crate) fn check_axes(
    plant: &StateSpace,
    chains: &[SignalChain],
) -> Result<(), ControllerError> {
    let (m, p) = (plant.ninputs(), plant.noutputs());
    if m != p || chains.len() != m {
        return Err(ControllerError::Loop(format!(
            "plant with {m} inputs and {p} outputs for {} axis chains: one input (AMB current) and one output (sensor) per axis",
            chains.len()
        )));
    }
    Ok(())
}

/// The continuous part between the controller's output and its input, per axis `k`:
/// `sensor_k ∘ plant ∘ amplifier_k`, plus the Padé delay `delay_k` first when `pade` is true.
/// Inputs and outputs keep the plant's names.
pub fn analog_plant(
    plant: &StateSpace,
    chains: &[SignalChain],
    pade: bool,
) -> Result<StateSpace, ControllerError> {
    check_axes(plant, chains)?;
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
