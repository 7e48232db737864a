//! The report's section on API 617 Level I stability (`ambrotor stability`): for a rotor file
//! with `[[impeller]]` entries and `[operating] max_speed_hz`, the log decrement of the first
//! forward mode against the added cross-coupling (figure), Q0, QA, the screening criteria and
//! the verdict in words.

use super::fmt;
use ambrotor::report::html::{Block, Section};
use ambrotor::standards::api617_level1::{MIN_LOG_DECREMENT, MIN_Q_RATIO};
use ambrotor::study::stability::{StabilityOptions, StabilityStudy};
use ambrotor::study::Study;
use std::path::Path;

/// The stem of the section's figure in DIR.
pub(super) const LEVEL1_STEM: &str = "stability_log_decrement";

/// The section, None when the rotor has no impeller; an analysis that fails is said in words.
/// `speeds_hz`: the grid of the report's design, whose controller the section analyses.
pub(super) fn level1_section(
    study: &Study,
    dir: &Path,
    rotor: &str,
    speeds_hz: &[f64],
) -> Option<Section> {
    if study.spec.impellers.is_empty() {
        return None;
    }
    let mut s = Section::new(
        "level1",
        "API 617 Level I stability (aerodynamic cross-coupling)",
    );
    let opts = StabilityOptions {
        speeds_hz: speeds_hz.to_vec(),
        ..StabilityOptions::default()
    };
    let r = match study.stability(&opts) {
        Ok(r) => r,
        Err(e) => {
            return Some(s.block(Block::text(format!(
                "The Level I analysis could not be made: {e}."
            ))))
        }
    };
    let fig = super::super::stability::figure(&r, &study.spec.name);
    if let Ok((_, svg)) = fig.save_with_svg(&dir.join(LEVEL1_STEM)) {
        s = s.block(Block::figure(
                &svg,
                format!(
                    "Log decrement of the first forward mode of the AMB loop as built ({}, {}, {} loop) at the maximum continuous speed {} Hz against the cross-coupled stiffness Q added at the impellers (shared in proportion to their anticipated q_A); QA and Q0 marked, the criterion δ ≥ {MIN_LOG_DECREMENT} at QA dashed. Made by: ambrotor stability {rotor} --out DIR.",
                    r.controller.label_with(r.law),
                    r.controller_choice,
                    r.loop_model,
                    r.speed_hz
                ),
                &[],
            ));
    }
    let rows = screening_rows(&r);
    s = s.block(Block::table(
        "API 617 Level I screening (ambrotor stability, stability.json)",
        &["quantity", "value", "criterion"],
        rows,
    ));
    Some(s.block(Block::text(r.verdict.join(" "))))
}

/// The screening table: QA, Q0, their ratio, the log decrements, CSR, the loop and the verdict.
fn screening_rows(r: &StabilityStudy) -> Vec<Vec<String>> {
    let q0 = r
        .q0_n_per_m
        .map_or_else(|| format!("above {}", fmt(r.q0_bracket_n_per_m[0])), fmt);
    let yes = |b: bool| if b { "met" } else { "NOT met" }.to_string();
    vec![
        vec![
            "anticipated cross-coupling QA [N/m]".into(),
            fmt(r.qa_n_per_m),
            "-".into(),
        ],
        vec![
            "Q0 (first forward mode's δ = 0) [N/m]".into(),
            q0,
            "-".into(),
        ],
        vec![
            "Q0 / QA".into(),
            format!("{:.3}", r.screening.q_ratio),
            format!("≥ {MIN_Q_RATIO}: {}", yes(r.screening.ratio_met)),
        ],
        vec![
            "δ of the first forward mode at QA".into(),
            format!(
                "{:.4} at {:.2} Hz",
                r.log_decrement, r.mode_at_qa.frequency_hz
            ),
            format!(
                "≥ {MIN_LOG_DECREMENT}: {}",
                yes(r.screening.log_decrement_met)
            ),
        ],
        vec![
            "δ of the first forward mode at Q = 0".into(),
            format!(
                "{:.4} at {:.2} Hz",
                r.mode_at_zero.log_decrement, r.mode_at_zero.frequency_hz
            ),
            "-".into(),
        ],
        vec![
            "CSR criterion (c)".into(),
            r.csr.as_ref().map_or("-".into(), |c| {
                format!("CSR {:.3}, boundary {:.3}", c.csr, c.boundary_csr)
            }),
            r.screening
                .csr_met
                .map_or("not applicable or unknown".into(), yes),
        ],
        vec![
            "whole loop stable at QA".into(),
            if r.loop_stable_at_qa { "yes" } else { "NO" }.into(),
            "-".into(),
        ],
        vec![
            "Level I".into(),
            if r.level1_pass {
                "PASSED"
            } else {
                "FAILED: Level II required"
            }
            .into(),
            "-".into(),
        ],
    ]
}
