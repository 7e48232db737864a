//! The stability verdict of one AMB axis from its loop `l(jω)` (broken at that axis, the others
//! closed): the ISO 14839-3 sensitivity `S = 1/(1 + l)` with its peak and zone, and the gain and
//! phase margins, as `ambrotor design` reports them (`sensitivity_peaks`, `sensitivity_peak_hz`,
//! `gain_margin_db`, `phase_margin_deg`).

use super::iso14839::{sensitivity_peak, Zone};
use super::margins::{stability_margins, StabilityMargins};
use faer::c64;
use serde::Serialize;

/// Margins and sensitivity of one axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisStability {
    /// `|S|max` (absolute).
    pub sensitivity_peak: f64,
    /// Hz.
    pub sensitivity_peak_hz: f64,
    pub zone: Zone,
    pub gain_margin_db: Option<f64>,
    pub phase_margin_deg: Option<f64>,
    /// Every crossing.
    pub margins: StabilityMargins,
}

/// The verdict over the increasing grid `hz` (Hz); `loop_at(f)` gives `l` at the frequencies
/// `f` (Hz). None when `l` is nowhere finite on the grid.
pub fn axis_stability<E>(
    hz: &[f64],
    mut loop_at: impl FnMut(&[f64]) -> Result<Vec<c64>, E>,
) -> Result<Option<AxisStability>, E> {
    let one = c64::new(1.0, 0.0);
    let l = loop_at(hz)?;
    let s: Vec<f64> = l.iter().map(|v| (one / (one + v)).norm()).collect();
    let mut single = |f: f64| loop_at(&[f]).map(|v| v[0]);
    let Some(peak) = sensitivity_peak(hz, &s, |f| single(f).map(|v| (one / (one + v)).norm()))?
    else {
        return Ok(None);
    };
    let margins = stability_margins(hz, &l, &mut single)?;
    Ok(Some(AxisStability {
        sensitivity_peak: peak.peak,
        sensitivity_peak_hz: peak.frequency_hz,
        zone: peak.zone(),
        gain_margin_db: margins.gain_margin_db,
        phase_margin_deg: margins.phase_margin_deg,
        margins,
    }))
}
