//! `[[controller.notch_filter]]`: a structural notch (band-stop) filter the DSP runs in series
//! with the radial law, to take a bending mode out of the loop ([`crate::control::band_stop`]).
//!
//! ```toml
//! [[controller.notch_filter]]
//! frequency_hz = 730.0   # centre, Hz (below the DSP's Nyquist frequency when sampled)
//! width_hz = 150.0       # the band between the -3 dB points of a notch of infinite depth
//! depth_db = 30.0        # attenuation at the centre, dB (optional, default 40)
//! amb = "AMB2"           # only on this AMB's axes (optional; absent: every AMB)
//! ```
//!
//! Tables are applied in the order written, each in series with the law of every AMB it names.

use super::error::RotorFileError;
use super::raw::S;
use super::validate::Checker;
use serde::{Deserialize, Serialize};

type R<T> = Result<T, RotorFileError>;

/// The attenuation at the centre when the file gives none, dB.
pub const DEFAULT_NOTCH_DEPTH_DB: f64 = 40.0;

/// One table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNotchFilter {
    pub frequency_hz: S<f64>,
    pub width_hz: S<f64>,
    pub depth_db: Option<S<f64>>,
    pub amb: Option<S<String>>,
}

/// A structural notch filter of the radial controller (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NotchFilter {
    /// Centre frequency, Hz.
    pub frequency_hz: f64,
    /// Width between the −3 dB points of the infinitely deep notch of the same poles, Hz.
    pub width_hz: f64,
    /// Attenuation at the centre, dB (positive).
    pub depth_db: f64,
    /// The AMB whose axes run it (None: every AMB).
    pub amb: Option<String>,
}

impl NotchFilter {
    /// True when the filter runs on the axes of the AMB named `amb`.
    pub fn applies_to(&self, amb: &str) -> bool {
        self.amb.as_deref().is_none_or(|a| a == amb)
    }
}

/// The validated tables; `ambs` are the AMB names.
pub(super) fn notch_filters(
    c: &Checker,
    raw: &[S<RawNotchFilter>],
    ambs: &[String],
) -> R<Vec<NotchFilter>> {
    raw.iter()
        .enumerate()
        .map(|(i, t)| {
            let k = |f: &str| format!("controller.notch_filter[{i}].{f}");
            let r = t.get_ref();
            let frequency_hz = c.positive(&r.frequency_hz, &k("frequency_hz"))?;
            let width_hz = c.positive(&r.width_hz, &k("width_hz"))?;
            if width_hz >= 2.0 * frequency_hz {
                return Err(c.err(
                    r.width_hz.span(),
                    &k("width_hz"),
                    format!(
                        "a notch of {width_hz} Hz width at {frequency_hz} Hz has overdamped \
                         poles: the width must be below twice the frequency"
                    ),
                ));
            }
            let depth_db = match &r.depth_db {
                Some(v) => c.positive(v, &k("depth_db"))?,
                None => DEFAULT_NOTCH_DEPTH_DB,
            };
            let amb = match &r.amb {
                Some(a) if !ambs.contains(a.get_ref()) => {
                    return Err(c.err(
                        a.span(),
                        &k("amb"),
                        format!("no AMB named \"{}\" (known: {ambs:?})", a.get_ref()),
                    ))
                }
                Some(a) => Some(a.get_ref().clone()),
                None => None,
            };
            Ok(NotchFilter {
                frequency_hz,
                width_hz,
                depth_db,
                amb,
            })
        })
        .collect()
}
