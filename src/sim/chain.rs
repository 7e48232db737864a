//! The signal chain of the simulation: the chain as built ([`SignalChain`], `control`'s, from
//! `[controller.chain]` per AMB with its overrides; 10 kHz when the file gives no sample rate),
//! per axis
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
use crate::statespace::StateSpace;
use faer::Mat;

pub use crate::control::{AxisChain, SignalChain, DEFAULT_SAMPLE_RATE_HZ};

pub use crate::closedloop::sampled_loop::SampledPlant;

/// The plant `ẋ = A x + B i`, `y = C x` (one input and one output per axis) with each axis'
/// amplifier and sensor lags and delays, zero-order-hold discretised at `t`: the sampled plant of
/// the design's analyses ([`crate::closedloop::rejection::sampled_part`] on the chain of every
/// axis; states: the amplifier lags, the plant's, the sensors', then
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
    Ok(crate::closedloop::rejection::sampled_part(&part, chain, t)?)
}
