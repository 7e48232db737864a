//! The speed grid of `ambrotor design`: `--speeds` when given, else the grid covering the
//! rotor's operating range ([`ambrotor::study::stability::design_speeds_for`]), said at the top
//! of the output; a verdict unstable only above `[operating] max_speed_hz` says so.

use crate::cli::campbell::parse_range;
use ambrotor::closedloop::whole_rotor::ControllerOnRotor;
use ambrotor::closedloop::WholeRotor;
use ambrotor::input::RotorSpec;
use ambrotor::study::stability::{above_operating_range, OPERATING_MARGIN};
use anyhow::Result;

/// `--speeds START:STOP:COUNT` parsed, None when not given.
pub fn given(speeds: Option<&str>) -> Result<Option<Vec<f64>>> {
    speeds.map(|s| parse_range(s, "--speeds")).transpose()
}

/// The speed grid analysed, in words: its range and count, the default rule and the operating
/// range.
pub fn line(spec: &RotorSpec, speeds: &[f64]) -> String {
    let (first, last) = (speeds[0], speeds[speeds.len() - 1]);
    let operating = spec.operating.as_ref().map_or(String::new(), |o| {
        format!("; [operating] {}-{} Hz", o.min_speed_hz, o.max_speed_hz)
    });
    format!(
        "speeds analysed: {first}-{last} Hz, {} speeds (default: 0 to the larger of 400 Hz and \
         {OPERATING_MARGIN} × [operating] max_speed_hz, every 10 Hz; --speeds START:STOP:COUNT)\
         {operating}\n",
        speeds.len()
    )
}

/// `verdict` (`NAME: UNSTABLE … at 210-400 Hz…`) with `, above the operating range (max N Hz)`
/// after its first speeds when every speed of `unstable_hz` lies above the operating range.
pub fn with_operating_range(verdict: String, spec: &RotorSpec, unstable_hz: &[f64]) -> String {
    match above_operating_range(spec, unstable_hz) {
        Some(above) => verdict.replacen(" Hz", &format!(" Hz, {above}"), 1),
        None => verdict,
    }
}

/// The whole-rotor verdict of `c` ([`WholeRotor::verdict_line`]) with the operating range
/// ([`with_operating_range`]).
pub fn verdict(w: &WholeRotor, c: &ControllerOnRotor, spec: &RotorSpec) -> String {
    with_operating_range(w.verdict_line(c), spec, &c.unstable_speeds_hz)
}
