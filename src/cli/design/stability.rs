//! The per-speed stability of the loops as built, as a figure and CSV files: the largest
//! `Re s` (continuous loop) or `|z|` (sampled loop) against speed per controller, on the whole
//! rotor and on the design model, the stability limit marked; and the spillover table.

use ambrotor::closedloop::{LoopController, WholeRotor};
use ambrotor::report::{write_csv, write_csv_rows, Cell, Figure, Panel, Series, Style};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// The stem of the per-speed stability figure and its CSV.
pub const STEM: &str = "whole_rotor_stability";

/// Writes `whole_rotor_stability.{svg,png,csv}` and `whole_rotor_spillover.csv` into `dir`.
pub fn write(w: &WholeRotor, rotor: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let sampled = w.sample_time_s.is_some();
    let mut out: Vec<PathBuf> = figure(w, rotor).save(&dir.join(STEM))?.into();
    let unit = if sampled { "radius" } else { "max_re_per_s" };
    let heads: Vec<String> = ["pid", "lqg", "pid_design_model", "lqg_design_model"]
        .iter()
        .map(|c| format!("{c}_{unit}"))
        .collect();
    let mut head = vec!["speed_hz"];
    head.extend(heads.iter().map(String::as_str));
    let csv = dir.join(format!("{STEM}.csv"));
    let cols = [
        &w.pid.worst,
        &w.lqg.worst,
        &w.pid.design_model_worst,
        &w.lqg.design_model_worst,
    ];
    let mut columns = vec![w.speeds_hz.clone()];
    columns.extend(cols.iter().map(|c| c.to_vec()));
    write_csv(&csv, &head, &columns)?;
    out.push(csv);
    out.push(spillover_csv(w, dir)?);
    Ok(out)
}

/// One row per spillover mode, controller and speed.
fn spillover_csv(w: &WholeRotor, dir: &Path) -> Result<PathBuf> {
    let mut rows = Vec::new();
    for m in &w.spillover {
        for p in &m.poles {
            rows.push(vec![
                Cell::Text(m.controller.label_with(w.law)),
                Cell::Float(m.mode as f64),
                Cell::Float(m.free_free_hz),
                Cell::Float(p.speed_hz),
                Cell::Float(p.frequency_hz),
                Cell::Float(p.damping_ratio),
                Cell::Float(p.growth_per_s),
            ]);
        }
    }
    let path = dir.join("whole_rotor_spillover.csv");
    write_csv_rows(
        &path,
        &[
            "controller",
            "plane_mode",
            "at_rest_hz",
            "speed_hz",
            "frequency_hz",
            "damping_ratio",
            "growth_per_s",
        ],
        &rows,
    )?;
    Ok(path)
}

/// The per-speed stability figure: the largest `|z|` (sampled loop) or `Re s` per controller
/// against speed, on the whole rotor and on the design model, the stability limit dashed.
pub fn figure(w: &WholeRotor, rotor: &str) -> Figure {
    let (label, limit) = if w.sample_time_s.is_some() {
        ("largest |z| of the sampled loop", 1.0)
    } else {
        ("largest Re s [1/s]", 0.0)
    };
    let s = &w.speeds_hz;
    let mut panel = Panel::new("spin speed [Hz]", label);
    let (pid, lqg) = (w.law, LoopController::Lqg.label_with(w.law));
    let curves = [
        (format!("{pid}, whole rotor"), &w.pid.worst, Style::Line, 0),
        (format!("{lqg}, whole rotor"), &w.lqg.worst, Style::Line, 1),
        (
            format!("{pid}, design model"),
            &w.pid.design_model_worst,
            Style::Dashed,
            0,
        ),
        (
            format!("{lqg}, design model"),
            &w.lqg.design_model_worst,
            Style::Dashed,
            1,
        ),
    ];
    for (name, y, style, c) in curves {
        panel = panel.series(
            Series::new(name, s.clone(), y.clone())
                .style(style)
                .color(c),
        );
    }
    let (lo, hi) = (
        s.first().copied().unwrap_or(0.0),
        s.last().copied().unwrap_or(1.0),
    );
    panel = panel.series(
        Series::new("stability limit", vec![lo, hi], vec![limit, limit])
            .style(Style::Dashed)
            .color(ambrotor::report::BLACK_INDEX),
    );
    Figure::new(format!("{rotor}: stability of the loops as built")).panel(panel.legend(true))
}
