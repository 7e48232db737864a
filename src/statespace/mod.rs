//! Linear time-invariant state-space models that compose by signal name, after python-control.
//!
//! [`StateSpace`] holds `(A, B, C, D)`, names for states, inputs and outputs, and a sample time
//! (`None` = continuous). Systems combine with [`StateSpace::series`], [`StateSpace::parallel`],
//! [`StateSpace::feedback`], [`StateSpace::append`] and, by names across many systems,
//! [`connect`]. Analyses: [`StateSpace::poles`], [`StateSpace::is_stable`],
//! [`StateSpace::dc_gain`], [`StateSpace::evaluate`], [`StateSpace::freqresp`]; discretisation
//! by zero-order hold ([`StateSpace::c2d_zoh`]) or Tustin ([`StateSpace::c2d_tustin`]).
//!
//! Why hand-written: no crate provides a composable, named state-space model on faer matrices
//! (python-control's `StateSpace`/`interconnect` have no Rust counterpart), and the fast
//! frequency response (Hessenberg reduction once, O(n²) per frequency) is needed for the
//! 100–400-state rotor models swept over thousands of frequencies.
//!
//! Every constructor validates its data and every operation returns a [`StateSpaceError`] rather
//! than panicking on user data.

mod algebra;
mod connect;
mod direct;
mod discrete;
mod error;
mod freqresp;
mod hessenberg;
mod modal_form;
mod model;
mod names;

pub use connect::connect;
pub use error::{SignalKind, StateSpaceError};
pub use freqresp::{unwrapped_phase_deg, FrequencyResponse, PreparedResponse};
pub use model::StateSpace;
