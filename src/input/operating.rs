//! The machine's operating speed range (`[operating]`, for the API 617 separation margins) and
//! the rotor's orientation (`[rotor] orientation`, for gravity).

use serde::{Deserialize, Serialize};

use super::error::RotorFileError;
use super::raw::{RawRotor, S};
use super::validate::Checker;

type R<T> = Result<T, RotorFileError>;

/// The `[operating]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOperating {
    pub min_speed_hz: S<f64>,
    pub max_speed_hz: S<f64>,
}

/// Minimum operating and maximum continuous speed, Hz (`0 < min ≤ max`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OperatingRange {
    pub min_speed_hz: f64,
    pub max_speed_hz: f64,
}

/// Direction of the rotor axis relative to gravity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Orientation {
    /// Axis along gravity: no radial static load (the paper's rotor; the default).
    #[default]
    Vertical,
    /// Axis across gravity: the weight is a radial static load the AMBs carry (along −y).
    Horizontal,
}

/// `[operating]`: None when absent (no separation verdict).
pub(super) fn operating(c: &Checker, raw: Option<&S<RawOperating>>) -> R<Option<OperatingRange>> {
    let Some(o) = raw else {
        return Ok(None);
    };
    let o = o.get_ref();
    let min = c.positive(&o.min_speed_hz, "operating.min_speed_hz")?;
    let max = c.positive(&o.max_speed_hz, "operating.max_speed_hz")?;
    if max < min {
        return Err(c.err(
            o.max_speed_hz.span(),
            "operating.max_speed_hz",
            format!("the maximum continuous speed {max} Hz is below the minimum {min} Hz"),
        ));
    }
    Ok(Some(OperatingRange {
        min_speed_hz: min,
        max_speed_hz: max,
    }))
}

/// `[rotor] orientation`: "vertical" (default) or "horizontal".
pub(super) fn orientation(c: &Checker, rotor: Option<&RawRotor>) -> R<Orientation> {
    match rotor.and_then(|r| r.orientation.as_ref()) {
        None => Ok(Orientation::Vertical),
        Some(v) => match v.get_ref().as_str() {
            "vertical" => Ok(Orientation::Vertical),
            "horizontal" => Ok(Orientation::Horizontal),
            other => Err(c.err(
                v.span(),
                "rotor.orientation",
                format!("unknown orientation \"{other}\": use \"vertical\" or \"horizontal\""),
            )),
        },
    }
}
