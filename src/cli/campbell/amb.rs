//! `--amb` for `ambrotor modes` and `ambrotor campbell`: the rotor on its AMBs with the loops
//! of the rotor file closed (controller kind, signal chain, gains tuned to the rigid-mode
//! targets or given) and `--controller pid|lqg|lq` (default: the one the design recommends,
//! PID + LQG when its recovery met the targets with a stable loop, else PID; stated), its
//! closed-loop modes and their 1× crossings (the closed-loop critical speeds).

use crate::cli::common::{wrote, Output};
use crate::cli::design::{frequencies, smallest_damping, study_as_built};
use ambrotor::closedloop::{crossings, Designer, LoopController, SpeedPoint};
use ambrotor::control::LoopAsBuilt;
use ambrotor::report::{figures, format_table, write_csv_rows, Cell};
use anyhow::Result;
use serde_json::json;
use std::path::Path;

/// `--controller` and `--analog`.
pub type Choice = (Option<LoopController>, bool);

/// The rotor's name, its closed-loop points, the controller with the file's radial law (what
/// its label names), how the controller was chosen, the loop as built.
type Points = (
    String,
    Vec<SpeedPoint>,
    (LoopController, &'static str),
    String,
    LoopAsBuilt,
);

/// The closed-loop points of the rotor file at `speeds_hz` with `choice` (None: the design's
/// recommendation), the controller used and how it was chosen.
fn points(rotor: &Path, speeds_hz: &[f64], (choice, analog): Choice) -> Result<Points> {
    let (study, lab) = study_as_built(rotor, analog)?;
    let spec = &study.spec;
    let d = Designer::new(spec, study.erom()?, &spec.controller.design)?;
    let asked = choice;
    let top = speeds_hz.iter().copied().fold(0.0, f64::max);
    let vib = match asked {
        Some(LoopController::Pid) => None,
        _ => Some(d.vibration(study.model(), top.max(400.0))?),
    };
    let (ctrl, how) = match (asked, &vib) {
        (Some(c), _) => (c, "--controller".to_string()),
        (None, Some(v)) => (
            v.recommended,
            format!(
                "recommended by the design ({})",
                if v.recommended == LoopController::Lqg {
                    "its Kalman filter met the targets with a stable loop"
                } else {
                    "PID + LQG did not meet its targets"
                }
            ),
        ),
        (None, None) => (LoopController::Pid, "--controller".to_string()),
    };
    let p = speeds_hz
        .iter()
        .map(|&s| d.closed_loop_point_with(s, ctrl, vib.as_ref()))
        .collect::<Result<_, _>>()?;
    let law = ambrotor::control::radial_law_name(spec);
    Ok((spec.name.clone(), p, (ctrl, law), how, lab))
}

fn mode_rows(p: &SpeedPoint, count: usize) -> Vec<Vec<Cell>> {
    p.modes
        .iter()
        .take(count)
        .enumerate()
        .map(|(i, m)| {
            vec![
                Cell::Int(i as i64 + 1),
                Cell::Float(m.frequency_hz),
                Cell::Float(m.damping_ratio),
            ]
        })
        .collect()
}

/// `ambrotor modes --amb`: the lowest `count` closed-loop modes at `speed_hz`.
pub fn modes(
    rotor: &Path,
    speed_hz: f64,
    count: usize,
    choice: Choice,
    output: &Output,
) -> Result<()> {
    let (name, p, (ctrl, law), how, lab) = points(rotor, &[speed_hz], choice)?;
    let p = &p[0];
    let doc = json!({
        "rotor": name,
        "speed_hz": speed_hz,
        "amb_loops_closed": true,
        "loop_as_built": lab,
        "controller": ctrl,
        "controller_chosen_by": how,
        "stable": p.stable,
        "max_real_part_per_s": p.max_real,
        "modes": p.modes.iter().take(count).collect::<Vec<_>>(),
    });
    let table = format!(
        "{}\nclosed-loop modes of {name} on its AMBs ({} loops closed, {how}) at {speed_hz} Hz: {}\n{}",
        lab.line(),
        ctrl.label_with(law),
        if p.stable { "stable" } else { "UNSTABLE" },
        format_table(
            &["mode", "frequency [Hz]", "damping ratio"],
            &mode_rows(p, count)
        )
    );
    output.print("modes", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        let path = dir.join("modes_amb.csv");
        write_csv_rows(
            &path,
            &["mode", "frequency_hz", "damping_ratio"],
            &mode_rows(p, count),
        )?;
        wrote(&[path]);
    }
    Ok(())
}

/// `ambrotor campbell --amb`: the closed-loop Campbell diagram and its 1× crossings.
pub fn campbell(rotor: &Path, speeds_hz: &[f64], choice: Choice, output: &Output) -> Result<()> {
    let (name, pts, (ctrl, law), how, lab) = points(rotor, speeds_hz, choice)?;
    let crit = crossings(&pts);
    let doc = json!({
        "rotor": name,
        "amb_loops_closed": true,
        "loop_as_built": lab,
        "controller": ctrl,
        "controller_chosen_by": how,
        "speed_hz": speeds_hz,
        "points": pts,
        "closed_loop_critical_speeds_hz": crit,
    });
    let unstable: Vec<f64> = pts
        .iter()
        .filter(|p| !p.stable)
        .map(|p| p.speed_hz)
        .collect();
    let mut table = format!(
        "{}\nclosed-loop Campbell diagram of {name} on its AMBs ({} loops closed, {how}): {} speeds from {} to {} Hz, {}\n",
        lab.line(),
        ctrl.label_with(law),
        speeds_hz.len(),
        speeds_hz[0],
        speeds_hz[speeds_hz.len() - 1],
        if unstable.is_empty() {
            "stable at every speed".to_string()
        } else {
            format!("UNSTABLE at {unstable:?} Hz")
        }
    );
    table += "closed-loop critical speeds (1× crossings, rigid modes included)\n";
    let rows: Vec<Vec<Cell>> = crit
        .iter()
        .map(|c| {
            vec![
                Cell::Float(c.speed_hz),
                Cell::Float(60.0 * c.speed_hz),
                Cell::Float(c.damping_ratio),
            ]
        })
        .collect();
    table += &format_table(&["speed [Hz]", "speed [rpm]", "damping ratio"], &rows);
    output.print("campbell", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        let mut written = Vec::new();
        let p = dir.join("critical_speeds_amb.csv");
        write_csv_rows(&p, &["speed_hz", "speed_rpm", "damping_ratio"], &rows)?;
        written.push(p);
        let label = ctrl.label_with(law);
        let c = figures::ClosedLoopCampbell {
            speeds_hz,
            controllers: vec![figures::ControllerModes {
                label: &label,
                points: frequencies(&pts),
                smallest_damping: smallest_damping(&pts),
            }],
            f_max_hz: 1.5 * speeds_hz[speeds_hz.len() - 1].max(100.0),
        };
        written.extend(
            figures::closed_loop_campbell(&format!("{name}: Campbell diagram on the AMBs"), &c)
                .save(&dir.join("campbell_amb"))?,
        );
        wrote(&written);
    }
    Ok(())
}
