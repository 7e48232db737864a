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
//! linear checks (the design's sampled plant, [`crate::control::sampled_plant`]: zero-order
//! hold with the input delay, its plant states located by
//! [`crate::closedloop::rejection::sampled_part`]).

pub use crate::control::{AxisChain, SignalChain, DEFAULT_SAMPLE_RATE_HZ};

pub use crate::closedloop::sampled_loop::SampledPlant;
