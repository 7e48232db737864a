//! The report's section on the loop's acceptance at the controller input (ISO 14839-3 zones,
//! gain and phase margins) and the input-side LQ loop beside it.

use super::fmt;
use ambrotor::closedloop::Design;
use ambrotor::report::html::{Block, Section};
use ambrotor::study::Study;

/// The rows of PID alone and PID + LQG at the controller input, each zone of a loop unstable
/// as built marked, and that in words.
fn as_built_rows(design: &Design, law: &str) -> (Vec<Vec<String>>, Vec<String>) {
    use ambrotor::closedloop::LoopController as C;
    let a = &design.analyses.acceptance;
    let opt = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
    let [pid, _, lqg] = ambrotor::control::ControllerKind::ALL.map(|c| c.label_with(law));
    let unstable = |c| crate::cli::design::unstable_as_built(design, c);
    let (mut rows, mut words) = (Vec::new(), Vec::new());
    for (name, v, c) in [
        (format!("{pid} alone"), &a.pid, C::Pid),
        (lqg, &a.lqg, C::Lqg),
    ] {
        if unstable(c) {
            words.push(format!(
                "{name} is unstable as built (design.json verdicts): its |S|, margins and \
                 zone describe no steady machine and are not a verdict."
            ));
        }
        for ax in v.axes.iter().flatten() {
            let st = &ax.stability;
            rows.push(vec![
                name.clone(),
                ax.axis.clone(),
                format!("{:.2}", st.sensitivity_peak),
                format!("{:.1}", 20.0 * st.sensitivity_peak.log10()),
                format!("{:.1}", st.sensitivity_peak_hz),
                crate::cli::design::zone_words(st.zone.letter(), unstable(c)),
                opt(st.gain_margin_db),
                opt(st.phase_margin_deg),
                format!("{:.1}", ax.speed_hz),
            ]);
        }
    }
    (rows, words)
}

/// ISO 14839-3 at the controller input (sensitivity peak, zone, gain and phase margins) for
/// PID alone and PID + LQG, and the input-side full-state LQ loop beside it.
pub(super) fn iso_section(study: &Study) -> Option<Section> {
    let speeds = study.design_speeds_hz()?;
    let design = study.design(speeds).ok()?;
    let d = study.design_summary(speeds).ok()?;
    let a = &design.analyses.acceptance;
    let law = ambrotor::control::radial_law_name(&study.spec);
    let [pid, _, _] = ambrotor::control::ControllerKind::ALL.map(|c| c.label_with(law));
    let (rows, words) = as_built_rows(design, law);
    let chain = if a.sampled {
        "the sampled-data loop, exact on the unit circle"
    } else {
        "the signal chain of the rotor file, the delay exact"
    };
    let input_side: Vec<Vec<String>> = d
        .axes
        .iter()
        .enumerate()
        .map(|(i, a)| {
            vec![
                format!("{} (AMB {}, sensor {})", a.name, a.amb, a.sensor),
                d.sensitivity_peaks_pid
                    .get(i)
                    .map_or("-".into(), |v| fmt(*v)),
                d.sensitivity_peaks
                    .get(&a.name)
                    .map_or("-".into(), |v| fmt(*v)),
                d.sensitivity_zones.get(i).cloned().unwrap_or_default(),
            ]
        })
        .collect();
    let mut section = Section::new("iso", "Sensitivity, margins and ISO 14839-3 zones");
    if !words.is_empty() {
        section = section.block(Block::text(words.join(" ")));
    }
    Some(
        section
            .block(Block::table(
                super::verdicts::relabel(&format!("At the controller input, where ISO 14839-3 takes it (excitation added to the sensor signal, one axis at a time, every other loop closed), with {chain}: peak |S| per axis, its ISO 14839-3 zone (A below 3 = 9.5 dB, B below 4 = 12 dB, C below 5 = 14 dB, D above), the gain and phase margins of the loop broken there, the worst of rest and the speeds the LQ is designed for; ambrotor design, design.json (sensitivity_peaks, iso_zone, gain_margin_db, phase_margin_deg; *_pid for PID alone)"), law),
                &[
                    "controller",
                    "axis",
                    "|S|max",
                    "|S|max [dB]",
                    "at [Hz]",
                    "zone",
                    "gain margin [dB]",
                    "phase margin [deg]",
                    "worst at spin [Hz]",
                ],
                rows,
            ))
            .block(Block::table(
                "The input-side loop (broken at the current input of the full-state LQ loop, the design model without the chain): peak |S| per axis over rest and the speeds the LQ is designed for; design.json (sensitivity_peaks_lq_input_side, sensitivity_peaks_pid_input_side)",
                &["axis", &pid, &format!("{pid} + LQ"), &format!("zone ({pid} + LQ)")],
                input_side,
            )),
    )
}
