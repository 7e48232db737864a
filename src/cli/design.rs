//! `ambrotor design ROTOR.toml`: PID levitation and filtered LQ vibration control (paper §5-6):
//! gains, closed-loop rigid modes, stability over the speed range, peak reductions at the
//! critical speeds, sensitivity zones; `--out DIR` adds the figures of the paper (Fig. 4-6, 8,
//! 10-12) and the data.

use super::campbell::parse_range;
use super::common::{load, rows, wrote, Output};
use ambrotor::closedloop::{design, Design, SpeedPoint};
use ambrotor::report::{format_table, write_csv, Cell, Figure, Panel, Series, Style, BLACK_INDEX};
use anyhow::Result;
use faer::c64;
use serde_json::json;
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

fn verdict(points: &[SpeedPoint]) -> (bool, Vec<f64>) {
    let bad: Vec<f64> = points
        .iter()
        .filter(|p| !p.stable)
        .map(|p| p.speed_hz)
        .collect();
    (bad.is_empty(), bad)
}

fn min_damping(points: &[SpeedPoint]) -> f64 {
    points
        .iter()
        .flat_map(|p| p.modes.iter().map(|m| m.damping_ratio))
        .fold(f64::INFINITY, f64::min)
}

pub fn run(args: &Args) -> Result<()> {
    let speeds = parse_range(&args.speeds, "--speeds")?;
    let (spec, model) = load(&args.rotor)?;
    let d = design(&spec, &model, &speeds)?;
    let (stable_pid, bad_pid) = verdict(&d.campbell_pid);
    let (stable_lq, bad_lq) = verdict(&d.campbell_lq);
    let (stable_lqg, bad_lqg) = verdict(&d.campbell_lqg);
    let axes: Vec<&str> = d.axes.iter().map(|a| a.name.as_str()).collect();
    let k = &d.lq.k;
    let doc = json!({
        "rotor": spec.name,
        "gains_a_per_m": d.gains,
        "gains_tuned": d.gains_tuned,
        "axes": d.axes,
        "critical_speeds_hz": d.critical_speeds_hz,
        "rigid_modes_hz": d.rigid_modes_hz,
        "stable": stable_lq,
        "stable_pid": stable_pid,
        "stable_lqg": stable_lqg,
        "unstable_speeds_hz": {"pid": bad_pid, "lq": bad_lq, "lqg": bad_lqg},
        "min_damping_ratio": {"pid": min_damping(&d.campbell_pid), "lq": min_damping(&d.campbell_lq), "lqg": min_damping(&d.campbell_lqg)},
        "sensitivity_peaks": d.axes.iter().zip(&d.sensitivity_lq).map(|(a, p)| (a.name.clone(), json!(p))).collect::<serde_json::Map<_, _>>(),
        "sensitivity_peaks_pid": d.sensitivity_pid,
        "sensitivity_zones": d.zones().iter().map(|z| z.to_string()).collect::<Vec<_>>(),
        "peak_reduction_db": d.reductions,
        "rigid_mode_change_db": d.rigid_change_db.iter().map(|(s, v)| json!({"critical_speed_hz": s, "change_db": v})).collect::<Vec<_>>(),
        "lq_weight": d.lq.weight,
        "lq_weight_met_10db": d.weight_met,
        "lq_weight_search": d.weight_search.iter().map(|(w, r)| json!({"weight": w, "worst_reduction_db": r})).collect::<Vec<_>>(),
        "lq_gain": rows(k.as_ref()),
        "riccati_residual": d.lq.residual,
        "kalman_riccati_residual": d.kalman_residual,
        "campbell": {"pid": d.campbell_pid, "lq": d.campbell_lq, "lqg": d.campbell_lqg},
    });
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
    t += &format!(
        "closed-loop rigid modes at rest: {:.2?} Hz (targets {:?})\n",
        d.rigid_modes_hz, spec.controller.pid.rigid_targets_hz
    );
    t += &format!(
        "critical speeds (free-free Campbell): {:.1?} Hz\n",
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
    t += &say("PID", stable_pid, &bad_pid);
    t += &say("PID+LQ", stable_lq, &bad_lq);
    t += &say("PID+LQG (Kalman filter)", stable_lqg, &bad_lqg);
    t += &format!(
        "LQ weight {:e}{}; Riccati residual {:.2e}\n\n",
        d.lq.weight,
        if d.weight_met {
            ""
        } else {
            " (10 dB not reached at every peak)"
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
        0.7 * d.rigid_modes_hz.first().copied().unwrap_or(0.0),
        1.3 * d.rigid_modes_hz.last().copied().unwrap_or(0.0),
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
    args.output.print("design", &doc, &t)?;
    if let Some(dir) = args.output.dir()? {
        let mut files = figures(&d, &spec.name, dir)?;
        let [a, b, q, r] = &d.lq_problem;
        let p = dir.join("lq_problem.json");
        std::fs::write(
            &p,
            serde_json::to_string(
                &json!({"A": rows(a.as_ref()), "B": rows(b.as_ref()), "Q": rows(q.as_ref()), "R": rows(r.as_ref())}),
            )?,
        )?;
        files.push(p);
        wrote(&files);
    }
    Ok(())
}

fn figures(d: &Design, rotor: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut w = Vec::new();
    for r in &d.responses {
        let stem = format!("frf_{:.0}hz", r.speed_hz);
        let mut panel = Panel::new("frequency [Hz]", "|x_B1 / F_B2| [m/N]")
            .log_x()
            .log_y()
            .series(Series::new("PID", r.frequency_hz.clone(), r.pid.clone()).color(0));
        if r.speed_hz > 35.0 {
            panel = panel
                .series(Series::new("PID + LQ", r.frequency_hz.clone(), r.lq.clone()).color(1))
                .series(
                    Series::new("PID + LQG", r.frequency_hz.clone(), r.lqg.clone())
                        .style(Style::Dashed)
                        .color(2),
                );
        }
        w.extend(
            Figure::new(format!("{rotor}: response at {:.0} Hz spin", r.speed_hz))
                .panel(panel.legend(true))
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
    let scatter = |pts: &[SpeedPoint], name: &str, color: usize| {
        let (x, y): (Vec<f64>, Vec<f64>) = pts
            .iter()
            .flat_map(|p| {
                p.modes
                    .iter()
                    .filter(|m| m.frequency_hz < 600.0)
                    .map(move |m| (p.speed_hz, m.frequency_hz))
            })
            .unzip();
        Series::new(name, x, y).style(Style::Points).color(color)
    };
    let s: Vec<f64> = d.campbell_pid.iter().map(|p| p.speed_hz).collect();
    let panel = Panel::new("spin speed [Hz]", "closed-loop natural frequency [Hz]")
        .series(scatter(&d.campbell_pid, "PID", 0))
        .series(scatter(&d.campbell_lq, "PID + LQ", 1))
        .series(Series::new("1×", s.clone(), s.clone()).color(BLACK_INDEX))
        .y_range(0.0, 600.0);
    let (zs, zp): (Vec<f64>, Vec<f64>) = d
        .campbell_lq
        .iter()
        .map(|p| {
            (
                p.speed_hz,
                p.modes
                    .iter()
                    .map(|m| m.damping_ratio)
                    .fold(f64::INFINITY, f64::min),
            )
        })
        .unzip();
    let zpid: Vec<f64> = d
        .campbell_pid
        .iter()
        .map(|p| {
            p.modes
                .iter()
                .map(|m| m.damping_ratio)
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let damp = Panel::new("spin speed [Hz]", "smallest damping ratio")
        .series(Series::new("PID", zs.clone(), zpid).color(0))
        .series(Series::new("PID + LQ", zs, zp).color(1));
    w.extend(
        Figure::new(format!("{rotor}: closed-loop Campbell diagram"))
            .panel(panel.legend(true))
            .panel(damp.legend(true))
            .size(1000, 900)
            .save(&dir.join("closed_loop_campbell"))?,
    );
    let mut sp = Panel::new("frequency [Hz]", "|S| (PID + LQ, at rest)").log_x();
    for (i, c) in d.sensitivity_curves.iter().enumerate() {
        sp = sp.series(
            Series::new(d.axes[i].name.clone(), d.sensitivity_hz.clone(), c.clone()).color(i),
        );
    }
    for (v, name) in [(3.0, "A/B"), (4.0, "B/C"), (5.0, "C/D")] {
        sp = sp.series(
            Series::new(format!("zone {name}"), vec![1.0, 2000.0], vec![v, v])
                .style(Style::Dashed)
                .color(BLACK_INDEX),
        );
    }
    w.extend(
        Figure::new(format!("{rotor}: sensitivity (ISO 14839-3)"))
            .panel(sp.legend(true))
            .save(&dir.join("sensitivity"))?,
    );
    let hz = ambrotor::closedloop::analysis::log_grid(0.1, 10_000.0, 600);
    let pid = &d.pids[0];
    let h: Vec<c64> = hz
        .iter()
        .map(|f| pid.transfer(c64::new(0.0, 2.0 * std::f64::consts::PI * f)))
        .collect();
    let mag: Vec<f64> = h.iter().map(|v| 20.0 * v.norm().log10()).collect();
    let ph: Vec<f64> = h.iter().map(|v| v.arg().to_degrees()).collect();
    w.extend(
        Figure::new(format!(
            "{rotor}: PID controller of {} (eq. 27)",
            d.axes[0].name
        ))
        .panel(
            Panel::new("", "gain [dB A/m]")
                .log_x()
                .series(Series::new("|C|", hz.clone(), mag)),
        )
        .panel(
            Panel::new("frequency [Hz]", "phase [deg]")
                .log_x()
                .series(Series::new("arg C", hz, ph)),
        )
        .size(1000, 800)
        .save(&dir.join("controller_bode"))?,
    );
    Ok(w)
}
