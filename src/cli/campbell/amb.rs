//! `--amb` for `ambrotor modes` and `ambrotor campbell`: the rotor on its AMBs with the loops
//! of the rotor file closed (controller kind, signal chain, gains tuned to the rigid-mode
//! targets or given) and `--controller pid|lqg|lq` (default: the one the design recommends,
//! PID + LQG when its recovery met the targets with a stable loop, else PID; stated), its
//! closed-loop modes and their 1× crossings (the closed-loop critical speeds).

use crate::cli::common::{wrote, Output};
use crate::cli::design::{frequencies, smallest_damping, study_as_built};
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::whole_campbell::{campbell_point, machine_crossings};
use ambrotor::closedloop::{crossings, DesignError, Designer, LoopController, SpeedPoint};
use ambrotor::control::LoopAsBuilt;
use ambrotor::report::{figures, format_table, write_csv_rows, Cell};
use ambrotor::statespace::StateSpace;
use anyhow::Result;
use serde_json::json;
use std::path::Path;

/// `--controller` of `modes --amb` and `campbell --amb`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerArg {
    Pid,
    Lqg,
    Lq,
}

/// `--controller` and `--analog`.
pub type Choice = (Option<ControllerArg>, bool);

/// The closed-loop points of the rotor file at `speeds_hz` with `choice` (None: the design's
/// recommendation) on the loop as built: PID alone and PID + LQG on the whole rotor (the
/// design's converged model, its plane mode count from the design at rest and the top speed),
/// PID + LQ (ideal) on the design model; with the crossings, the controller, how it was chosen,
/// the loop and the model in words.
fn points(rotor: &Path, speeds_hz: &[f64], (choice, analog): Choice) -> Result<Points> {
    let (study, lab) = study_as_built(rotor, analog)?;
    let spec = &study.spec;
    let d = Designer::new(spec, study.erom()?, &spec.controller.design)?;
    let asked = choice.map(|c| match c {
        ControllerArg::Pid => LoopController::Pid,
        ControllerArg::Lqg => LoopController::Lqg,
        ControllerArg::Lq => LoopController::Lq,
    });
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
    if ctrl == LoopController::Lq {
        let p: Vec<SpeedPoint> = speeds_hz
            .iter()
            .map(|&s| d.closed_loop_point_with(s, ctrl, vib.as_ref()))
            .collect::<Result<_, _>>()?;
        let crit = serde_json::to_value(crossings(&p))?;
        let model = "the design model (PID + LQ feeds back its full state: ideal)".to_string();
        return Ok((spec.name.clone(), p, crit, (ctrl, how), (lab, model)));
    }
    let w_count = study
        .design(&[0.0, top.max(1.0)])?
        .whole_rotor
        .as_ref()
        .map(|w| w.plane_modes)
        .ok_or_else(|| anyhow::anyhow!("no whole-rotor model"))?;
    let modal = ModalRotor::new(study.model(), w_count, spec.erom.damping_ratio)?;
    let pid = d.pid_as_run()?;
    let k = |s: f64| -> Result<StateSpace, DesignError> {
        match &vib {
            Some(v) if ctrl == LoopController::Lqg => {
                d.lqg_loop_controller(s, v.weight, &v.estimator())
            }
            _ => Ok(pid.clone()),
        }
    };
    let poles = d.whole_rotor_poles(&modal, speeds_hz, &k)?;
    let p: Vec<SpeedPoint> = speeds_hz
        .iter()
        .zip(&poles)
        .map(|(&s, ps)| campbell_point(s, ps))
        .collect();
    let crit = serde_json::to_value(machine_crossings(&poles, modal.rigid))?;
    let model = format!(
        "the whole rotor ({w_count} plane modes, {} rigid)",
        modal.rigid
    );
    Ok((spec.name.clone(), p, crit, (ctrl, how), (lab, model)))
}

/// What [`points`] returns: rotor name, points, crossings (JSON), (controller, how chosen),
/// (loop, model in words).
type Points = (
    String,
    Vec<SpeedPoint>,
    serde_json::Value,
    (LoopController, String),
    (LoopAsBuilt, String),
);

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
    let (name, p, _, (ctrl, how), (lab, model)) = points(rotor, &[speed_hz], choice)?;
    let p = &p[0];
    let doc = json!({
        "rotor": name,
        "speed_hz": speed_hz,
        "amb_loops_closed": true,
        "loop_as_built": lab,
        "controller": ctrl,
        "controller_chosen_by": how,
        "model": model,
        "stable": p.stable,
        "max_real_part_per_s": p.max_real,
        "modes": p.modes.iter().take(count).collect::<Vec<_>>(),
    });
    let table = format!(
        "{}\nclosed-loop modes of {name} on its AMBs ({} loops closed, {how}; {model}) at {speed_hz} Hz: {}\n{}",
        lab.line(),
        ctrl.label(),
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
    let (name, pts, crit, (ctrl, how), (lab, model)) = points(rotor, speeds_hz, choice)?;
    let doc = json!({
        "rotor": name,
        "amb_loops_closed": true,
        "loop_as_built": lab,
        "controller": ctrl,
        "controller_chosen_by": how,
        "model": model,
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
        "{}\nclosed-loop Campbell diagram of {name} on its AMBs ({} loops closed, {how}; {model}): {} speeds from {} to {} Hz, {}\n",
        lab.line(),
        ctrl.label(),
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
    let rows = crossing_rows(&crit);
    table += &format_table(
        &[
            "speed [Hz]",
            "speed [rpm]",
            "damping ratio",
            "whirl",
            "rigid",
        ],
        &rows,
    );
    output.print("campbell", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        let mut written = Vec::new();
        let p = dir.join("critical_speeds_amb.csv");
        write_csv_rows(
            &p,
            &["speed_hz", "speed_rpm", "damping_ratio", "whirl", "rigid"],
            &rows,
        )?;
        written.push(p);
        let c = figures::ClosedLoopCampbell {
            speeds_hz,
            controllers: vec![figures::ControllerModes {
                label: ctrl.label(),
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

/// The table rows of the crossings (JSON of [`machine_crossings`] or [`crossings`]).
fn crossing_rows(crit: &serde_json::Value) -> Vec<Vec<Cell>> {
    let text = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Bool(b) => b.to_string(),
        _ => "-".to_string(),
    };
    crit.as_array()
        .map(|a| a.as_slice())
        .unwrap_or_default()
        .iter()
        .map(|c| {
            let f = c["speed_hz"].as_f64().unwrap_or(f64::NAN);
            vec![
                Cell::Float(f),
                Cell::Float(60.0 * f),
                Cell::Float(c["damping_ratio"].as_f64().unwrap_or(f64::NAN)),
                Cell::Text(text(&c["whirl"])),
                Cell::Text(text(&c["rigid"])),
            ]
        })
        .collect()
}
