//! `[controller.low_pass]`: a second-order low-pass filter the DSP runs in series after the
//! radial law of every AMB (after its notch filters), to take the bending modes above its
//! corner out of the loop ([`crate::control::low_pass`]).
//!
//! ```toml
//! [controller.low_pass]
//! frequency_hz = 450.0   # corner, Hz (below the DSP's Nyquist frequency when sampled)
//! damping_ratio = 0.7071 # of the section's poles (optional, default 1/√2: Butterworth)
//! ```
//!
//! Validated in `validate/low_pass.rs`; only in `[controller]` (one low-pass for every AMB).

use super::raw::S;
use serde::{Deserialize, Serialize};

/// The damping ratio of the section's poles when the file gives none: `1/√2`, the flattest
/// pass band (second-order Butterworth).
pub const DEFAULT_LOW_PASS_DAMPING: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLowPass {
    pub frequency_hz: S<f64>,
    pub damping_ratio: Option<S<f64>>,
}

/// The second-order low-pass of the radial controller,
/// `L(s) = ω² / (s² + 2 ζ ω s + ω²)`, `ω = 2π f` (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LowPass {
    /// Corner frequency `f`, Hz.
    pub frequency_hz: f64,
    /// Damping ratio `ζ` of the section's poles.
    pub damping_ratio: f64,
}
