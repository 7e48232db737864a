//! `[controller.unbalance_rejection]`: the generalized notch filter of the digital controller
//! ([`crate::control::notch`]) — where it is active (`on_above_hz`, bands where it fades out),
//! what it removes (`mode`), and optionally its gain.
//!
//! ```toml
//! [controller.unbalance_rejection]
//! on_above_hz = 60.0                 # active above this speed (faded in over fade_hz)
//! off_bands_hz = [[180.0, 220.0]]    # faded out inside each band (the AMBs damp a mode there)
//! fade_hz = 10.0                     # width of each smooth fade (optional)
//! mode = "force_free"                # or "displacement_free"
//! gain = 30.0                        # ε, 1/s: the filter's convergence rate (optional)
//! ```

use super::error::RotorFileError;
use super::raw::S;
use super::validate::Checker;
use serde::{Deserialize, Serialize};

type R<T> = Result<T, RotorFileError>;

/// The `off_bands_hz` list as written: `[[lo, hi], ...]`.
type RawBands = S<Vec<S<Vec<S<f64>>>>>;

/// The table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRejection {
    pub on_above_hz: S<f64>,
    pub off_bands_hz: Option<RawBands>,
    pub fade_hz: Option<S<f64>>,
    pub mode: Option<S<String>>,
    pub gain: Option<S<f64>>,
}

/// What the filter removes the synchronous (1×) component from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RejectionMode {
    /// The control current: the bearings stop fighting the unbalance, the rotor spins about its
    /// axis of inertia.
    ForceFree,
    /// The measured displacement: the rotor spins about the sensors' axis.
    DisplacementFree,
}

impl RejectionMode {
    pub fn name(self) -> &'static str {
        match self {
            Self::ForceFree => "force_free",
            Self::DisplacementFree => "displacement_free",
        }
    }
}

/// The validated table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UnbalanceRejection {
    /// Active above this speed, Hz.
    pub on_above_hz: f64,
    /// Speed bands `[lo, hi]` (Hz, increasing, disjoint) where the filter is faded out.
    pub off_bands_hz: Vec<[f64; 2]>,
    /// Width of each fade, Hz (default: a tenth of `on_above_hz`, at least 1 Hz).
    pub fade_hz: f64,
    pub mode: RejectionMode,
    /// The filter's gain ε (1/s); None: chosen from the speed ([`crate::control::notch`]).
    pub gain: Option<f64>,
}

pub(crate) fn rejection(c: &Checker, raw: &RawRejection) -> R<UnbalanceRejection> {
    const T: &str = "controller.unbalance_rejection";
    let k = |f: &str| format!("{T}.{f}");
    let on = c.non_negative(&raw.on_above_hz, &k("on_above_hz"))?;
    let fade_hz = match &raw.fade_hz {
        Some(v) => c.positive(v, &k("fade_hz"))?,
        None => (0.1 * on).max(1.0),
    };
    let gain = match &raw.gain {
        Some(v) => Some(c.positive(v, &k("gain"))?),
        None => None,
    };
    let mode = match &raw.mode {
        None => RejectionMode::ForceFree,
        Some(v) => match v.get_ref().as_str() {
            "force_free" => RejectionMode::ForceFree,
            "displacement_free" => RejectionMode::DisplacementFree,
            other => {
                return Err(c.err(
                    v.span(),
                    &k("mode"),
                    format!(
                        "unknown mode \"{other}\": use \"force_free\" or \"displacement_free\""
                    ),
                ))
            }
        },
    };
    let mut off_bands_hz: Vec<[f64; 2]> = Vec::new();
    for band in raw.off_bands_hz.iter().flat_map(|b| b.get_ref()) {
        let key = k("off_bands_hz");
        let v = band.get_ref();
        if v.len() != 2 {
            return Err(c.err(
                band.span(),
                &key,
                format!("each band is [lo, hi] in Hz, got {} values", v.len()),
            ));
        }
        let (lo, hi) = (c.non_negative(&v[0], &key)?, c.non_negative(&v[1], &key)?);
        if hi <= lo {
            return Err(c.err(
                band.span(),
                &key,
                format!("band [{lo}, {hi}] Hz: hi must exceed lo"),
            ));
        }
        if let Some(prev) = off_bands_hz.last() {
            if lo <= prev[1] {
                return Err(c.err(
                    band.span(),
                    &key,
                    format!(
                        "band [{lo}, {hi}] Hz must lie above the band before it ([{}, {}] Hz)",
                        prev[0], prev[1]
                    ),
                ));
            }
        }
        off_bands_hz.push([lo, hi]);
    }
    Ok(UnbalanceRejection {
        on_above_hz: on,
        off_bands_hz,
        fade_hz,
        mode,
        gain,
    })
}
