//! The page is drawn from the study's typed results alone: written into an empty directory
//! (no command wrote a figure there), it holds every figure of the report and the API 617
//! rows at the machine's crossings (a factor from the pole's damping is checked against
//! `1/(2ζ)`). A page that still looked a figure up in its directory would miss it here.

use super::{fmt, write};
use crate::cli::campbell::parse_range;
use crate::cli::design::study_as_built;
use ambrotor::closedloop::api617_crossings::{AmplificationSource, CurrentBeyondBias};
use std::path::Path;

#[test]
fn the_page_draws_every_figure_without_the_files_beside_it() {
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed_rotor.toml");
    let (study, lab) = study_as_built(&rotor, false).unwrap();
    let speeds = parse_range("0:400:21", "--speeds").unwrap();
    let d = study.design(&speeds).unwrap();
    study.equivalent_bearings(&speeds).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let page = write(&rotor, (&study, &lab), dir.path(), (&speeds, 8), None).unwrap();
    let html = std::fs::read_to_string(page).unwrap();
    let mut stems: Vec<String> = [
        "mode_shapes",
        "erom_modes",
        "frf_0hz",
        "frf_30hz",
        "campbell",
        "controller_bode",
        "thrust_frf",
        "thrust_step",
        "closed_loop_campbell",
        "sensitivity_controller_input",
        "sensitivity",
        "whole_rotor_stability",
    ]
    .map(String::from)
    .to_vec();
    let critical: Vec<String> = d
        .analyses
        .responses
        .iter()
        .filter(|r| r.kind == ambrotor::closedloop::ResponseKind::CriticalSpeed)
        .map(crate::cli::design::response_stem)
        .collect();
    assert!(!critical.is_empty(), "no response at a critical speed");
    stems.extend(critical);
    for stem in &stems {
        // A figure's caption names its file; a caption is only written with its figure.
        assert!(html.contains(&format!("({stem}.svg)")), "no figure {stem}");
    }
    // The rotor drawing and every figure above are inline SVG.
    let svgs = html.matches("<svg").count();
    assert!(svgs > stems.len(), "{svgs} SVG for {} figures", stems.len());
    let rows = &d.analyses.api617_crossings;
    for (key, list) in [("pid", &rows.pid), ("lqg", &rows.lqg)] {
        assert!(!list.is_empty(), "no {key} crossing");
        let caption = format!(
            "its {} crossings with 1× (design.json api617_at_critical_speeds.{key})",
            list.len()
        );
        assert!(html.contains(&caption), "no table: {caption}");
        // A row whose amplification factor is the single mode's is 1/(2ζ) of its pole: the
        // cell shows the closed form of the row's own ζ, in the page's number format.
        for r in list
            .iter()
            .filter(|r| r.amplification_source == AmplificationSource::Damping)
        {
            let z = r.crossing.damping_ratio;
            let cells = format!("<td>{z:.4}</td><td>{}</td><td>1/(2ζ)</td>", fmt(0.5 / z));
            assert!(html.contains(&cells), "no row {cells}");
            let speed = format!("<tr><td>{}</td>", fmt(r.crossing.speed_hz));
            assert!(html.contains(&speed), "no row at {speed}");
            if z >= 0.2 {
                let words = format!("a heavily damped pole (ζ {z:.2}), not a resonance");
                assert!(html.contains(&words), "row at {speed}: no {words}");
            }
        }
    }
    api617_current_beyond_bias_is_on_the_page(&html, d);
}

/// The API 617 tables carry the design's `current_beyond_bias` per row in words: on the shipped
/// seed no AMB exceeds its 0.4 A bias (the largest is below it), so every row reads `none`; a
/// row flagged beyond the bias names the AMB, its peak, its speed, the bias and the range.
fn api617_current_beyond_bias_is_on_the_page(html: &str, d: &ambrotor::closedloop::Design) {
    assert!(html.contains("<th>1× current beyond the bias (API 617 unbalance)</th>"));
    let rows = &d.analyses.api617_crossings;
    let all: Vec<_> = rows.pid.iter().chain(&rows.lq).chain(&rows.lqg).collect();
    assert!(all.iter().all(|r| r.current_beyond_bias.is_empty()));
    let none = html.matches("<td>none</td></tr>").count();
    assert!(none >= all.len(), "{none} rows read none of {}", all.len());
    let mut flagged = all[0].clone();
    flagged.current_beyond_bias.push(CurrentBeyondBias {
        amb: "B2".into(),
        bias_current_a: 0.4,
        peak_current_a: 0.82,
        peak_speed_hz: 330.0,
        speed_range_hz: [320.0, 345.0],
    });
    assert_eq!(
        super::crossings::beyond_bias(&flagged),
        "B2: 0.820 A at 330.0 Hz against its 0.400 A bias (320.0-345.0 Hz): beyond the linear range"
    );
}
