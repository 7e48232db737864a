//! The radial loop of each AMB axis as the rotor file builds it: the controller of
//! `[controller] kind` (or its per-AMB override) and the signal chain `[controller.chain]`,
//! in the two forms the analyses need.
//!
//! - For frequency responses ([`AxisLoop::controller`] with [`AxisLoop::chain`], evaluated by
//!   [`crate::control::LoopTransfer`]): the controller `e → i` alone; the chain is applied
//!   exactly there (delay `e^{−jωτ}`, sampled-data loop on the unit circle).
//! - For eigenvalue analyses and the LQ / LQG design model ([`AxisLoop::path`], an
//!   [`AxisPath`] of the augmented system): sensor lag → controller → delay → amplifier lag,
//!   the delay by its Padé approximant of `pade_order`. A digital controller (the chain's
//!   `sample_rate_hz`) enters this continuous model as its continuous law plus the zero-order hold's
//!   average delay `T/2` (`e^{−sT/2}`, added to `delay_s` before the Padé approximant): the
//!   continuous-time model of the sampled loop, exact as `ωT → 0`.
//!
//! For `kind = "leadlag"` the controller is the paper's: the sensor filter `[controller.filter]`
//! then eq. 27 with the tuned or given gain of that AMB; for the other kinds it is the law as
//! given (the `[controller.filter]` and `[controller.pid]` tables do not apply).

use super::augmented::{Axis, AxisPath};
use crate::control::band_stop::notched;
use crate::control::low_pass::low_passed;
use crate::control::{
    amplifier, pade_delay, sensor, AxisChain, Controller, ControllerError, LeadLag, SensorFilter,
    SignalChain,
};
use crate::input::{ControllerLaw, RotorSpec};
use crate::statespace::StateSpace;

/// The loop of one axis.
#[derive(Clone, Debug)]
pub struct AxisLoop {
    /// The paper's sensor filter, before the law (lead-lag only).
    pub filter: Option<StateSpace>,
    /// The law `e → i` (m → A, applied as `i = −C(s) e`).
    pub law: StateSpace,
    /// The axis's analog elements.
    pub chain: AxisChain,
    /// The DSP's sample rate, Hz (None: the analog loop).
    pub sample_rate_hz: Option<f64>,
}

impl AxisLoop {
    /// The whole controller `e → i`: filter (if any) then the law.
    pub fn controller(&self) -> Result<StateSpace, ControllerError> {
        Ok(match &self.filter {
            Some(f) => f.series(&self.law)?,
            None => self.law.clone(),
        })
    }

    /// The continuous delay of the eigenvalue model: `delay_s + T/2` (s; None when both are
    /// absent).
    pub fn model_delay_s(&self) -> Option<f64> {
        let hold = self.sample_rate_hz.map(|f| 0.5 / f);
        match (self.chain.delay(), hold) {
            (None, None) => None,
            (a, b) => Some(a.unwrap_or(0.0) + b.unwrap_or(0.0)),
        }
    }

    /// The path of the augmented system (module doc). With an ideal chain it is the paper's
    /// path (filter, eq. 27) unchanged.
    pub fn path(&self) -> Result<AxisPath, ControllerError> {
        let mut measurement = Vec::new();
        if self.chain.sensor_bandwidth_hz.is_some() {
            measurement.push(sensor(&self.chain)?);
        }
        measurement.extend(self.filter.iter().cloned());
        let mut actuation = Vec::new();
        if let Some(tau) = self.model_delay_s() {
            actuation.push(pade_delay(tau, self.chain.pade_order)?);
        }
        if self.chain.amplifier_bandwidth_hz.is_some() {
            actuation.push(amplifier(&self.chain)?);
        }
        Ok(AxisPath {
            measurement,
            controller: self.law.clone(),
            actuation,
        })
    }
}

/// True when every AMB of `spec` uses the lead-lag of eq. 27 (the kind the gain tuning applies
/// to).
pub fn all_lead_lag(spec: &RotorSpec) -> bool {
    spec.ambs
        .iter()
        .all(|a| spec.controller.radial.for_amb(&a.name).law == ControllerLaw::LeadLag)
}

/// The loop of every axis with its elements of `chain` (one per axis, in `axes`' order); `gains`
/// (A/m, one per AMB, the last repeated) are the lead-lag gains (unused by the other kinds).
pub fn axis_loops(
    spec: &RotorSpec,
    axes: &[Axis],
    chain: &SignalChain,
    filter: &SensorFilter,
    gains: &[f64],
) -> Result<Vec<AxisLoop>, ControllerError> {
    let elements = chain.axes_of(axes.len())?;
    axes.iter()
        .zip(elements)
        .map(|(ax, element)| {
            let c = spec.controller.radial.for_amb(&ax.amb);
            let gain = gains
                .get(ax.amb_index.min(gains.len().saturating_sub(1)))
                .copied();
            let (filter, law) = match (&c.law, gain) {
                (ControllerLaw::LeadLag, Some(g)) => (
                    Some(filter.state_space(&ax.name)?),
                    LeadLag::new(&spec.controller.pid, g).state_space(&ax.name)?,
                ),
                (ControllerLaw::LeadLag, None) => {
                    return Err(ControllerError::NoGain {
                        amb: ax.amb.clone(),
                    })
                }
                (law, _) => (
                    None,
                    Controller::new(law, &spec.controller.pid, 1.0)?.state_space(&ax.name)?,
                ),
            };
            let notches = &spec.controller.radial.notch_filters;
            let law = notched(law, notches, (&ax.amb, &ax.name), chain.sampling())?;
            let law = low_passed(
                law,
                spec.controller.low_pass.as_ref(),
                &ax.name,
                chain.sampling(),
            )?;
            Ok(AxisLoop {
                filter,
                law,
                chain: element,
                sample_rate_hz: chain.sample_rate_hz,
            })
        })
        .collect()
}

/// The augmented-system paths of `loops`.
pub fn paths(loops: &[AxisLoop]) -> Result<Vec<AxisPath>, ControllerError> {
    loops.iter().map(AxisLoop::path).collect()
}
