//! `--amb` for `ambrotor modes` and `ambrotor campbell`: the rotor on its AMBs with the loops
//! of the rotor file closed (controller kind, signal chain, gains tuned to the rigid-mode
//! targets or given) and `--controller pid|lqg|lq` (default: the one the design recommends,
//! PID + LQG when its loop is stable as built, else PID; stated), its closed-loop modes on the
//! whole rotor as built (PID + LQ: the design model, ideal) and their 1× crossings (the
//! machine's critical speeds); the controllers are the design's synthesis (the study's), PID
//! alone asked needs only the tuning.

use crate::cli::common::{wrote, Output};
use crate::cli::design::{controller_modes, study_as_built};
use ambrotor::closedloop::whole_campbell::speed_runs;
use ambrotor::closedloop::{AmbCampbell, LoopController};
use ambrotor::control::LoopAsBuilt;
use ambrotor::report::{figures, format_table, write_csv_rows, Cell};
use anyhow::Result;
use serde_json::json;
use std::path::Path;

/// `--controller` and `--analog`.
pub type Choice = (Option<LoopController>, bool);

/// The rotor's name, the loop of one controller on the rotor as built, the controller's label
/// (with the file's radial law), how the controller was chosen, the loop as built.
type Points = (String, AmbCampbell, String, String, LoopAsBuilt);

/// The loop of the rotor file at `speeds_hz` with `choice` (None: the design's recommendation)
/// on the whole rotor as built (PID + LQ: the design model), and how the controller was
/// chosen ([`ambrotor::study::Study::amb_campbell`]: the design's controllers).
fn points(
    rotor: &Path,
    speeds_hz: &[f64],
    (choice, analog): Choice,
    crossings: bool,
) -> Result<Points> {
    let (study, lab) = study_as_built(rotor, analog)?;
    let a = study.amb_campbell(speeds_hz, choice, crossings)?;
    Ok((
        study.spec.name.clone(),
        a.campbell,
        a.label,
        a.chosen_by,
        lab,
    ))
}

/// The rotor the loop was closed around, in words.
fn rotor_words(c: &AmbCampbell) -> String {
    if c.ideal {
        "the design model (ideal: its full state measured)".into()
    } else {
        format!("the whole rotor in {} plane modes", c.plane_modes)
    }
}

fn mode_rows(c: &AmbCampbell, count: usize) -> Vec<Vec<Cell>> {
    let rows: Vec<(f64, f64, Option<String>, Option<String>)> = match c.poles.first() {
        Some(poles) => poles
            .iter()
            .map(|p| {
                let whirl = p.whirl.map(|w| w.to_string());
                (
                    p.frequency_hz,
                    p.damping_ratio,
                    whirl,
                    p.mode.map(|m| m.to_string()),
                )
            })
            .collect(),
        None => c.points[0]
            .modes
            .iter()
            .map(|m| (m.frequency_hz, m.damping_ratio, None, None))
            .collect(),
    };
    let text = |v: Option<String>| Cell::Text(v.unwrap_or_else(|| "-".into()));
    rows.into_iter()
        .take(count)
        .enumerate()
        .map(|(i, (f, z, whirl, mode))| {
            vec![
                Cell::Int(i as i64 + 1),
                Cell::Float(f),
                Cell::Float(z),
                text(whirl),
                text(mode),
            ]
        })
        .collect()
}

/// The crossings' rows: speed, rpm, damping ratio, whirl, plane mode, shape.
fn crossing_rows(c: &AmbCampbell) -> Vec<Vec<Cell>> {
    let text = |v: Option<String>| Cell::Text(v.unwrap_or_else(|| "-".into()));
    c.crossings
        .iter()
        .map(|x| {
            vec![
                Cell::Float(x.speed_hz),
                Cell::Float(60.0 * x.speed_hz),
                Cell::Float(x.damping_ratio),
                text(x.whirl.map(|w| w.to_string())),
                text(x.mode.map(|m| m.to_string())),
                text(
                    x.rigid
                        .map(|r| if r { "rigid" } else { "elastic" }.to_string()),
                ),
            ]
        })
        .collect()
}

const MODE_HEADS: [&str; 5] = [
    "mode",
    "frequency_hz",
    "damping_ratio",
    "whirl",
    "plane_mode",
];

/// `ambrotor modes --amb`: the lowest `count` closed-loop modes of the rotor at `speed_hz`.
pub fn modes(
    rotor: &Path,
    speed_hz: f64,
    count: usize,
    choice: Choice,
    output: &Output,
) -> Result<()> {
    let (name, c, label, how, lab) = points(rotor, &[speed_hz], choice, false)?;
    let p = &c.points[0];
    let doc = json!({
        "rotor": name,
        "speed_hz": speed_hz,
        "amb_loops_closed": true,
        "loop_as_built": lab,
        "controller": c.controller,
        "controller_chosen_by": how,
        "rotor_model": {"plane_modes": c.plane_modes, "ideal": c.ideal},
        "stable": p.stable,
        "max_real_part_per_s": p.max_real,
        "modes": match c.poles.first() {
            Some(poles) => json!(poles.iter().take(count).collect::<Vec<_>>()),
            None => json!(p.modes.iter().take(count).collect::<Vec<_>>()),
        },
    });
    let table = format!(
        "{}\nclosed-loop modes of {name} on its AMBs ({label} loops closed, {how}) on {} at {speed_hz} Hz: {}\n{}",
        lab.line(),
        rotor_words(&c),
        if p.stable { "stable" } else { "UNSTABLE" },
        format_table(&MODE_HEADS, &mode_rows(&c, count))
    );
    output.print("modes", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        let path = dir.join("modes_amb.csv");
        write_csv_rows(&path, &MODE_HEADS, &mode_rows(&c, count))?;
        wrote(&[path]);
    }
    Ok(())
}

/// `ambrotor campbell --amb`: the closed-loop Campbell diagram and its 1× crossings.
pub fn campbell(rotor: &Path, speeds_hz: &[f64], choice: Choice, output: &Output) -> Result<()> {
    let (name, c, label, how, lab) = points(rotor, speeds_hz, choice, true)?;
    let pts = &c.points;
    let doc = json!({
        "rotor": name,
        "amb_loops_closed": true,
        "loop_as_built": lab,
        "controller": c.controller,
        "controller_chosen_by": how,
        "rotor_model": {"plane_modes": c.plane_modes, "ideal": c.ideal},
        "speed_hz": speeds_hz,
        "points": pts,
        "closed_loop_critical_speeds_hz": c.crossings,
    });
    let unstable = c.unstable_speeds_hz();
    let mut table = format!(
        "{}\nclosed-loop Campbell diagram of {name} on its AMBs ({label} loops closed, {how}) on {}: {} speeds from {} to {} Hz, {}\n",
        lab.line(),
        rotor_words(&c),
        speeds_hz.len(),
        speeds_hz[0],
        speeds_hz[speeds_hz.len() - 1],
        if unstable.is_empty() {
            "stable at every speed".to_string()
        } else {
            format!("UNSTABLE at {}", speed_runs(speeds_hz, &unstable))
        }
    );
    table +=
        "closed-loop critical speeds (1× crossings, forward and backward, rigid modes included)\n";
    let rows = crossing_rows(&c);
    let heads = [
        "speed_hz",
        "speed_rpm",
        "damping_ratio",
        "whirl",
        "plane_mode",
        "shape",
    ];
    table += &format_table(&heads, &rows);
    output.print("campbell", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        let mut written = Vec::new();
        let p = dir.join("critical_speeds_amb.csv");
        write_csv_rows(&p, &heads, &rows)?;
        written.push(p);
        let f = figures::ClosedLoopCampbell {
            speeds_hz,
            controllers: vec![controller_modes(&label, pts)],
            f_max_hz: 1.5 * speeds_hz[speeds_hz.len() - 1].max(100.0),
        };
        written.extend(
            figures::closed_loop_campbell(&format!("{name}: Campbell diagram on the AMBs"), &f)
                .save(&dir.join("campbell_amb"))?,
        );
        wrote(&written);
    }
    Ok(())
}
