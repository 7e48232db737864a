//! The radial controller of one AMB axis, whichever law the rotor file chose, as one SISO
//! [`StateSpace`] from the measured displacement `e_<axis>` (m) to the control current
//! `i_<axis>` (A), applied as `i = −C(s) e`.

use super::{ControllerError, LeadLag, Pid, TransferFunction};
use crate::input::{ControllerLaw, PidSpec, RotorFileError, RotorSpec};
use crate::statespace::StateSpace;
use faer::{c64, Mat};

/// A controller of one axis.
#[derive(Clone, Debug, PartialEq)]
pub enum Controller {
    /// Eq. 27.
    LeadLag(LeadLag),
    /// PID with a filtered derivative.
    Pid(Pid),
    /// A proper transfer function.
    Transfer(TransferFunction),
    /// A SISO state-space system (continuous).
    StateSpace(Box<StateSpace>),
}

impl Controller {
    /// The controller of `law`; a lead-lag takes the constants of `lead_lag` and the gain
    /// `lead_lag_gain` (A/m, tuned or given).
    pub fn new(
        law: &ControllerLaw,
        lead_lag: &PidSpec,
        lead_lag_gain: f64,
    ) -> Result<Self, ControllerError> {
        Ok(match law {
            ControllerLaw::LeadLag => Self::LeadLag(LeadLag::new(lead_lag, lead_lag_gain)),
            ControllerLaw::Pid {
                kp,
                ki,
                kd,
                derivative_filter_hz,
            } => Self::Pid(Pid::new(*kp, *ki, *kd, *derivative_filter_hz)?),
            ControllerLaw::Transfer {
                numerator,
                denominator,
                gain,
            } => Self::Transfer(TransferFunction::new(numerator, denominator, *gain)?),
            ControllerLaw::StateSpace { a, b, c, d } => {
                let n = a.len();
                if a.iter().any(|r| r.len() != n) || b.len() != n || c.len() != n {
                    return Err(ControllerError::StateSpaceShape { order: n });
                }
                Self::StateSpace(Box::new(StateSpace::new(
                    Mat::from_fn(n, n, |i, j| a[i][j]),
                    Mat::from_fn(n, 1, |i, _| b[i]),
                    Mat::from_fn(1, n, |_, j| c[j]),
                    Mat::from_fn(1, 1, |_, _| *d),
                    None,
                )?))
            }
        })
    }

    /// A SISO state-space controller; error unless it has one input and one output.
    pub fn from_state_space(sys: StateSpace) -> Result<Self, ControllerError> {
        if sys.ninputs() != 1 || sys.noutputs() != 1 {
            return Err(ControllerError::NotSiso {
                inputs: sys.ninputs(),
                outputs: sys.noutputs(),
            });
        }
        if let Some(t) = sys.dt() {
            return Err(crate::statespace::StateSpaceError::NotContinuous(t).into());
        }
        Ok(Self::StateSpace(Box::new(sys)))
    }

    /// `C(s)` at one complex point.
    pub fn transfer(&self, s: c64) -> Result<c64, ControllerError> {
        Ok(match self {
            Self::LeadLag(l) => l.transfer(s),
            Self::Pid(p) => p.transfer(s),
            Self::Transfer(t) => t.transfer(s),
            Self::StateSpace(sys) => sys.evaluate(s)?[(0, 0)],
        })
    }

    /// The controller times `factor` (the overall gain a tuning scales).
    pub fn scaled(&self, factor: f64) -> Result<Self, ControllerError> {
        if !factor.is_finite() {
            return Err(ControllerError::BadValue {
                what: "gain factor",
                must: "finite",
                value: factor,
            });
        }
        Ok(match self {
            Self::LeadLag(l) => Self::LeadLag(LeadLag {
                gain: l.gain * factor,
                ..l.clone()
            }),
            Self::Pid(p) => Self::Pid(Pid::new(
                p.kp * factor,
                p.ki * factor,
                p.kd * factor,
                p.derivative_filter_hz,
            )?),
            Self::Transfer(t) => Self::Transfer(TransferFunction {
                gain: t.gain * factor,
                ..t.clone()
            }),
            Self::StateSpace(sys) => Self::StateSpace(Box::new(StateSpace::new(
                sys.a().to_owned(),
                sys.b().to_owned(),
                sys.c() * faer::Scale(factor),
                sys.d() * faer::Scale(factor),
                None,
            )?)),
        })
    }

    /// The realisation with input `e_<axis>`, output `i_<axis>` and states `ctl_<axis>_<k>`.
    pub fn state_space(&self, axis: &str) -> Result<StateSpace, ControllerError> {
        let sys = match self {
            Self::LeadLag(l) => l.state_space(axis)?,
            Self::Pid(p) => p.state_space()?,
            Self::Transfer(t) => t.state_space()?,
            Self::StateSpace(sys) => (**sys).clone(),
        };
        let states: Vec<String> = (0..sys.nstates())
            .map(|k| format!("ctl_{axis}_{k}"))
            .collect();
        Ok(sys
            .with_state_names(&states)?
            .with_input_names(&[format!("e_{axis}")])?
            .with_output_names(&[format!("i_{axis}")])?)
    }
}

/// The rotor file's laws realised as the loop will realise them ([`Controller::new`], then
/// its state space): a law whose matrices overflow or whose derived constants are not usable
/// (a PID whose default derivative filter underflows) is refused here, at the table and the
/// line of its `kind` ([`crate::input::LawSource`]), instead of in the middle of a design with
/// no key. A lead-lag's gain is tuned later and is not checked here. The input stage validates
/// what the file says; this is the control stage's judgement of it.
pub fn check_file_laws(spec: &RotorSpec) -> Result<(), RotorFileError> {
    for (at, law) in &spec.controller.radial.law_sources {
        Controller::new(law, &PidSpec::default(), 1.0)
            .and_then(|ctl| ctl.state_space("x"))
            .map_err(|e| {
                at.error(format!(
                    "this law cannot be realised as a state-space controller: {e}"
                ))
            })?;
    }
    Ok(())
}

/// A rotor file read ([`crate::input::load`]) and its laws checked ([`check_file_laws`]).
pub fn load_rotor(path: impl AsRef<std::path::Path>) -> Result<RotorSpec, RotorFileError> {
    let spec = crate::input::load(path)?;
    check_file_laws(&spec)?;
    Ok(spec)
}

/// A rotor file's text parsed ([`crate::input::parse_rotor`], `name` the file name of its
/// errors) and its laws checked ([`check_file_laws`]).
pub fn parse_rotor(text: &str, name: &str) -> Result<RotorSpec, RotorFileError> {
    let spec = crate::input::parse_rotor(text, name)?;
    check_file_laws(&spec)?;
    Ok(spec)
}
