//! The report's section on unbalance rejection (`ambrotor rejection`): for a rotor file with
//! `[controller.unbalance_rejection]`, the run-up with and without the generalized notch filter
//! (PID + LQG, else PID when the LQG could not be designed; the file's ramp), the figure comparing the 1× current, transmitted force and orbit, the
//! loop with the filter and the verdict.

use super::fmt;
use ambrotor::report::html::{Block, Section};
use ambrotor::sim::ControllerKind;
use ambrotor::study::Study;
use std::path::Path;

/// The stem of the section's figure in DIR.
pub(super) const REJECTION_STEM: &str = "rejection_1x";

/// The section, None when the rotor file has no unbalance rejection.
/// The run-ups are made under the controllers of the design over `speeds_hz`.
pub(super) fn rejection_section(
    study: &Study,
    dir: &Path,
    speeds_hz: &[f64],
    rotor: &str,
) -> Option<Section> {
    study.spec.controller.radial.unbalance_rejection.as_ref()?;
    let mut s = Section::new(
        "rejection",
        "Unbalance rejection (generalized notch filter) in the run-up",
    );
    let run = |kind| study.rejection_of_design(speeds_hz, kind, 1.0, |_, _| {});
    let r = match run(ControllerKind::Lqg).or_else(|_| run(ControllerKind::Pid)) {
        Ok(r) => r,
        Err(e) => {
            return Some(s.block(Block::text(format!(
                "The run-up with unbalance rejection could not be made: {e}."
            ))))
        }
    };
    let fig = super::super::rejection::figure(&r, &study.spec.name);
    if let Ok((_, svg)) = fig.save_with_svg(&dir.join(REJECTION_STEM)) {
        s = s.block(Block::figure(
                &svg,
                format!(
                    "The same run-up ({:.0} Hz/s) under {} without (dashed) and with (solid) the generalized notch filter ({}, ε = {:.1} 1/s, on above {} Hz, off bands {:?} Hz): 1× current per AMB (its bias dashed), 1× transmitted force (k_i I + k_s X, X at the AMB read off the line through the sensors), 1× orbit per sensor; 1× read over windows of 8 revolutions. Made by: ambrotor rejection {rotor} --out DIR.",
                    r.rate_hz_per_s,
                    r.controller.name(),
                    r.mode.name(),
                    r.gain_per_s,
                    r.on_above_hz,
                    r.off_bands_hz
                ),
                &[],
            ));
    }
    let first = r.analysis.first().map_or(0.0, |p| p.speed_hz);
    let rows: Vec<Vec<String>> = r
        .analysis
        .iter()
        .filter(|p| !p.stable || (p.speed_hz - first).rem_euclid(10.0) < 1e-6)
        .map(|p| {
            vec![
                fmt(p.speed_hz),
                format!("{:.2}", p.activity),
                format!("{:.2}", p.convergence_rate_per_s),
                if p.stable { "yes" } else { "NO" }.into(),
                format!("{:.2}", p.sensitivity_peak),
                format!("{:.2}", p.sensitivity_peak_without),
            ]
        })
        .collect();
    s = s.block(Block::table(
        "The loop with the filter as the DSP closes it (phase parameter T = −κ H⁻¹ from the loop at each speed): every 10 Hz of the 2 Hz analysis, and every speed where it is unstable",
        &["speed [Hz]", "activity", "convergence rate [1/s]", "stable", "max |S| with", "max |S| without"],
        rows,
    ));
    Some(s.block(Block::text(
        super::super::rejection::summary(&r).replace('\n', " "),
    )))
}
