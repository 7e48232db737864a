//! `ambrotor design ROTOR.toml`: PID levitation and filtered LQ vibration control (paper §5-6):
//! gains, closed-loop rigid modes, stability over the speed range, peak reductions at the
//! critical speeds, sensitivity zones; `--out DIR` adds the figures of the paper (Fig. 4-6, 8,
//! 10-12) and the data.

use super::campbell::parse_range;
use super::common::{rows, spinner, wrote, Output};
use ambrotor::closedloop::analysis::log_grid;
use ambrotor::closedloop::{Design, ResponseKind, SpeedPoint};
use ambrotor::report::{figures, format_table, write_csv, Cell, Style};
use ambrotor::study::Study;
use anyhow::Result;
use faer::c64;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]], [[sensor]] and optionally [controller] tables.
    pub rotor: PathBuf,
    /// Speed range of the closed-loop analysis START:STOP:COUNT, Hz.
    #[arg(long, default_value = "0:400:41")]
    pub speeds: String,
    #[command(flatten)]
    pub output: Output,
}

pub fn run(args: &Args) -> Result<()> {
    let speeds = parse_range(&args.speeds, "--speeds")?;
    let study = Study::load(&args.rotor)?;
    show(&study, &speeds, &args.output)
}

/// The design of a study over `speeds` (Hz): table or JSON, and with `--out` the figures and data.
pub fn show(study: &Study, speeds: &[f64], output: &Output) -> Result<()> {
    let spec = &study.spec;
    let bar = spinner("control design");
    let d = study.design(speeds)?;
    bar.finish_and_clear();
    let doc = study.design_summary(speeds)?;
    let axes: Vec<&str> = d.axes.iter().map(|a| a.name.as_str()).collect();
    let mut t = format!("control design of {}\n", spec.name);
    let grows: Vec<Vec<Cell>> = spec
        .ambs
        .iter()
        .zip(&d.gains)
        .map(|(a, g)| vec![Cell::Text(a.name.clone()), Cell::Float(*g)])
        .collect();
    t += &format_table(
        &[
            "AMB",
            if d.gains_tuned {
                "PID gain [A/m] (tuned)"
            } else {
                "PID gain [A/m]"
            },
        ],
        &grows,
    );
    t += &match doc.rigid_targets_hz {
        Some(targets) => format!(
            "closed-loop rigid modes at rest: {:.2?} Hz (targets {targets:?})\n",
            d.rigid_modes_hz
        ),
        None => format!(
            "closed-loop rigid modes at rest: {:.2?} Hz (given gains)\n",
            d.rigid_modes_hz
        ),
    };
    t += &format!(
        "critical speeds (Campbell of the supported FE model): {:.1?} Hz\n",
        d.critical_speeds_hz
    );
    let say = |name: &str, ok: bool, bad: &[f64]| {
        if ok {
            format!(
                "{name}: stable over {}-{} Hz\n",
                speeds[0],
                speeds[speeds.len() - 1]
            )
        } else {
            format!("{name}: UNSTABLE at {bad:?} Hz\n")
        }
    };
    let bad = &doc.unstable_speeds_hz;
    t += &say("PID", doc.stable_pid, &bad.pid);
    t += &say("PID+LQ", doc.stable, &bad.lq);
    t += &say("PID+LQG (Kalman filter)", doc.stable_lqg, &bad.lqg);
    t += &format!(
        "LQ weight {:e}{}; Riccati residual {:.2e}\n\n",
        d.lq.weight,
        match &d.weight.unmet {
            None => String::new(),
            Some(why) => format!(
                " ({} dB not reached at every peak: {why})",
                d.options.target_reduction_db
            ),
        },
        d.lq.residual
    );
    let rrows: Vec<Vec<Cell>> = d
        .reductions
        .iter()
        .map(|r| {
            vec![
                Cell::Float(r.critical_speed_hz),
                Cell::Float(r.mode_hz),
                Cell::Float(r.pid_peak),
                Cell::Float(r.lq_peak),
                Cell::Float(r.reduction_db),
                Cell::Float(r.lqg_reduction_db),
            ]
        })
        .collect();
    t += &format_table(
        &[
            "critical speed [Hz]",
            "mode [Hz]",
            "PID peak [m/N]",
            "PID+LQ peak [m/N]",
            "LQ reduction [dB]",
            "LQG reduction [dB]",
        ],
        &rrows,
    );
    t += &format!(
        "rigid-mode response with LQ (peak over {:.0}-{:.0} Hz vs PID): {}\n",
        d.rigid_band_hz[0],
        d.rigid_band_hz[1],
        d.rigid_change_db
            .iter()
            .map(|(s, v)| format!("{v:+.1} dB at {s:.0} Hz"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    t += "\nsensitivity (ISO 14839-3, peak |S| over rest and the critical speeds)\n";
    let srows: Vec<Vec<Cell>> = axes
        .iter()
        .enumerate()
        .map(|(i, a)| {
            vec![
                Cell::Text(a.to_string()),
                Cell::Float(d.sensitivity_pid[i]),
                Cell::Float(d.sensitivity_lq[i]),
                Cell::Text(d.zones()[i].to_string()),
            ]
        })
        .collect();
    t += &format_table(&["axis", "PID", "PID+LQ", "zone (PID+LQ)"], &srows);
    for n in &d.notes {
        t += &format!("note: {n}\n");
    }
    output.print("design", &serde_json::to_value(&doc)?, &t)?;
    if let Some(dir) = output.dir()? {
        let mut files = figures(d, &spec.name, dir)?;
        let [a, b, q, r] = &d.lq_problem;
        let p = dir.join("lq_problem.json");
        std::fs::write(
            &p,
            serde_json::to_string(&LqProblem {
                a: rows(a.as_ref()),
                b: rows(b.as_ref()),
                q: rows(q.as_ref()),
                r: rows(r.as_ref()),
            })?,
        )?;
        files.push(p);
        wrote(&files);
    }
    Ok(())
}

/// The LQ problem `(A, B, Q, R)` as written to `lq_problem.json`.
#[derive(serde::Serialize)]
#[serde(rename_all = "UPPERCASE")]
struct LqProblem {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
}

fn smallest_damping(points: &[SpeedPoint]) -> Vec<f64> {
    points
        .iter()
        .map(|p| {
            p.modes
                .iter()
                .map(|m| m.damping_ratio)
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

fn frequencies(points: &[SpeedPoint]) -> Vec<(f64, f64)> {
    points
        .iter()
        .flat_map(|p| p.modes.iter().map(move |m| (p.speed_hz, m.frequency_hz)))
        .collect()
}

fn figures(d: &Design, rotor: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut w = Vec::new();
    for r in &d.responses {
        let stem = format!("frf_{:.0}hz", r.speed_hz);
        let mut curves = vec![("PID", r.pid.as_slice(), Style::Line)];
        if r.kind == ResponseKind::CriticalSpeed {
            curves.push(("PID + LQ", r.lq.as_slice(), Style::Line));
            curves.push(("PID + LQG", r.lqg.as_slice(), Style::Dashed));
        }
        w.extend(
            figures::frequency_response(
                &format!("{rotor}: response at {:.0} Hz spin", r.speed_hz),
                &format!("|{} / {}| [m/N]", r.output, r.input),
                &r.frequency_hz,
                &curves,
            )
            .save(&dir.join(&stem))?,
        );
        write_csv(
            &dir.join(format!("{stem}.csv")),
            &["frequency_hz", "pid_m_per_n", "lq_m_per_n", "lqg_m_per_n"],
            &[
                r.frequency_hz.clone(),
                r.pid.clone(),
                r.lq.clone(),
                r.lqg.clone(),
            ],
        )?;
        w.push(dir.join(format!("{stem}.csv")));
    }
    let speeds: Vec<f64> = d.campbell_pid.iter().map(|p| p.speed_hz).collect();
    let campbell = figures::ClosedLoopCampbell {
        speeds_hz: &speeds,
        controllers: vec![
            figures::ControllerModes {
                label: "PID",
                points: frequencies(&d.campbell_pid),
                smallest_damping: smallest_damping(&d.campbell_pid),
            },
            figures::ControllerModes {
                label: "PID + LQ",
                points: frequencies(&d.campbell_lq),
                smallest_damping: smallest_damping(&d.campbell_lq),
            },
        ],
        f_max_hz: 600.0,
    };
    w.extend(
        figures::closed_loop_campbell(&format!("{rotor}: closed-loop Campbell diagram"), &campbell)
            .save(&dir.join("closed_loop_campbell"))?,
    );
    let curves: Vec<(String, Vec<f64>)> = d
        .axes
        .iter()
        .map(|a| a.name.clone())
        .zip(d.sensitivity_curves.iter().cloned())
        .collect();
    w.extend(
        figures::sensitivity(
            &format!("{rotor}: sensitivity (ISO 14839-3)"),
            "|S| (PID + LQ, at rest)",
            &d.sensitivity_hz,
            &curves,
        )
        .save(&dir.join("sensitivity"))?,
    );
    let hz = log_grid(0.1, 10_000.0, 600);
    let pid = &d.pids[0];
    let h: Vec<c64> = hz
        .iter()
        .map(|f| pid.transfer(c64::new(0.0, 2.0 * std::f64::consts::PI * f)))
        .collect();
    w.extend(
        figures::bode(
            &format!("{rotor}: PID controller of {} (eq. 27)", d.axes[0].name),
            "gain [dB A/m]",
            &hz,
            &h,
        )
        .save(&dir.join("controller_bode"))?,
    );
    Ok(w)
}
