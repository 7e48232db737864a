//! The rotor on its AMBs' equivalent bearings, as a design's result: the model of the paper's
//! Fig. 4-5 ([`EquivalentBearings`]) fitted twice to the design's closed-loop rigid modes at
//! rest, with light damping (the EROM's modal damping ratio, at least 1e-3: the paper's §4
//! model, before any controller) and with the loop's own rigid damping; each with its response
//! between the stations of the design's reference responses and the peaks of that response.

use crate::closedloop::equivalent::{peaks_hz, EquivalentBearings};
use crate::closedloop::{Design, ResponseKind};
use crate::erom::LinearErom;
use crate::input::RotorSpec;
use serde::Serialize;

/// The equivalent bearings' response at one spin speed, between the stations of the design's
/// reference response there.
#[derive(Clone, Debug, Serialize)]
pub struct EquivalentResponse {
    pub speed_hz: f64,
    /// Local maxima of `|H|` over the design's response grid at this speed, Hz.
    pub peaks_hz: Vec<f64>,
    /// `|H|` over the reference response's frequency grid, m/N.
    #[serde(skip)]
    pub magnitude_m_per_n: Vec<f64>,
}

/// One fit: the bearings and their responses, or why there are none.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum EquivalentFit {
    Fitted {
        #[serde(flatten)]
        bearings: EquivalentBearings,
        responses: Vec<EquivalentResponse>,
    },
    Failed {
        error: String,
    },
}

/// Both fits of a design (the `equivalent_bearings` of `ambrotor design --json`).
#[derive(Clone, Debug, Serialize)]
pub struct EquivalentSets {
    /// The loop's rigid frequencies, each support damped to `light_damping_ratio`.
    pub light_damping: EquivalentFit,
    /// The loop's rigid frequencies and damping ratios.
    pub loop_damping: EquivalentFit,
    #[serde(skip)]
    pub light_damping_ratio: f64,
}

impl EquivalentFit {
    /// The response at `speed_hz`, if fitted and computed there.
    pub fn response(&self, speed_hz: f64) -> Option<&EquivalentResponse> {
        match self {
            EquivalentFit::Fitted { responses, .. } => {
                responses.iter().find(|r| r.speed_hz == speed_hz)
            }
            EquivalentFit::Failed { .. } => None,
        }
    }

    fn new(
        spec: &RotorSpec,
        d: &Design,
        lin: &LinearErom,
        damping_ratio: Option<f64>,
    ) -> EquivalentFit {
        match fitted(spec, d, lin, damping_ratio) {
            Ok((bearings, responses)) => EquivalentFit::Fitted {
                bearings,
                responses,
            },
            Err(error) => EquivalentFit::Failed { error },
        }
    }
}

impl EquivalentSets {
    /// Both fits of the design `d` on the EROM `lin` of the rotor `spec`.
    pub fn of_design(spec: &RotorSpec, d: &Design, lin: &LinearErom) -> EquivalentSets {
        let light = spec.erom.damping_ratio.max(1e-3);
        EquivalentSets {
            light_damping: EquivalentFit::new(spec, d, lin, Some(light)),
            loop_damping: EquivalentFit::new(spec, d, lin, None),
            light_damping_ratio: light,
        }
    }
}

/// The z of the signal `f_<AMB>_x` or `<sensor>_x` of the rotor file.
fn station(spec: &RotorSpec, signal: &str) -> Option<f64> {
    let name = signal.strip_suffix("_x")?;
    match name.strip_prefix("f_") {
        Some(amb) => spec.ambs.iter().find(|a| a.name == amb).map(|a| a.z),
        None => spec.sensors.iter().find(|s| s.name == name).map(|s| s.z),
    }
}

fn fitted(
    spec: &RotorSpec,
    d: &Design,
    lin: &LinearErom,
    damping_ratio: Option<f64>,
) -> Result<(EquivalentBearings, Vec<EquivalentResponse>), String> {
    let b =
        EquivalentBearings::of_design(d, lin, spec, damping_ratio).map_err(|e| e.to_string())?;
    let mut curves = Vec::new();
    for r in d
        .analyses
        .responses
        .iter()
        .filter(|r| r.kind == ResponseKind::Reference)
    {
        let (Some(zi), Some(zo)) = (station(spec, &r.input), station(spec, &r.output)) else {
            continue;
        };
        let h = b
            .response(lin, spec, r.speed_hz, zi, zo, &r.frequency_hz)
            .map_err(|e| e.to_string())?;
        // The peaks over the grid of the design's first response at this speed.
        let peaks = d
            .analyses
            .responses
            .iter()
            .find(|x| x.speed_hz == r.speed_hz)
            .map(|x| peaks_hz(&x.frequency_hz, &h))
            .unwrap_or_default();
        curves.push(EquivalentResponse {
            speed_hz: r.speed_hz,
            peaks_hz: peaks,
            magnitude_m_per_n: h,
        });
    }
    Ok((b, curves))
}
