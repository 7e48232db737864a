//! `ambrotor rejection ROTOR.toml`: the run-up with and without the rotor file's
//! `[controller.unbalance_rejection]` (the generalized notch filter in the DSP,
//! `ambrotor::study::rejection`): the 1× current per AMB (`current_1x_a`), the 1× transmitted
//! force and the 1× orbit against speed, the loop with the filter (its phase parameter,
//! convergence rate and stability), and the verdict; `--out DIR` writes `rejection.json`,
//! `rejection.csv` and the figure `rejection_1x` (SVG + PNG).

use super::common::{progress, study, wrote, Output};
use ambrotor::report::{write_csv, Figure, Panel, Series, Style};
use ambrotor::sim::ControllerKind;
use ambrotor::study::rejection::{RejectionStudy, TARGET_REDUCTION_DB};
use anyhow::Result;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [controller.unbalance_rejection].
    pub rotor: PathBuf,
    /// The controller the filter is added to.
    #[arg(long, value_enum, default_value = "pid")]
    pub controller: ControllerKind,
    /// The ramp at the rotor file's [runup] rate times this.
    #[arg(long, default_value_t = 1.0)]
    pub rate_factor: f64,
    #[command(flatten)]
    pub output: Output,
}

/// The figure comparing the runs: 1× current, transmitted force and orbit against speed.
pub fn figure(r: &RejectionStudy, rotor: &str) -> Figure {
    let mut cur = Panel::new("speed [Hz]", "1× current [A]");
    let mut force = Panel::new("speed [Hz]", "1× transmitted force [N]");
    let mut orbit = Panel::new("speed [Hz]", "1× orbit [m]").log_y();
    for (a, amb) in r.ambs.iter().enumerate() {
        for (run, style, tag) in [
            (&r.without, Style::Dashed, "without"),
            (&r.with, Style::Line, "with"),
        ] {
            let line = |y: &[Vec<f64>]| {
                Series::new(format!("{amb} {tag}"), run.speed_hz.clone(), y[a].clone())
                    .style(style)
                    .color(a)
            };
            cur = cur.series(line(&run.current_1x_a));
            force = force.series(line(&run.force_1x_n));
        }
        if let Some(b) = r.bias_current_a[a] {
            let x = r.with.speed_hz.clone();
            let (lo, hi) = (
                x.first().copied().unwrap_or(0.0),
                x.last().copied().unwrap_or(1.0),
            );
            cur = cur.series(
                Series::new(format!("{amb} bias"), vec![lo, hi], vec![b; 2])
                    .style(Style::Dashed)
                    .color(5),
            );
        }
    }
    for (s, sensor) in r.sensors.iter().enumerate() {
        for (run, style, tag) in [
            (&r.without, Style::Dashed, "without"),
            (&r.with, Style::Line, "with"),
        ] {
            let y: Vec<f64> = run.orbit_1x_m[s].iter().map(|v| v.max(1e-12)).collect();
            orbit = orbit.series(
                Series::new(format!("{sensor} {tag}"), run.speed_hz.clone(), y)
                    .style(style)
                    .color(s),
            );
        }
    }
    cur = cur.vline(r.on_above_hz, "on");
    for [lo, hi] in &r.off_bands_hz {
        cur = cur.vline(*lo, "off").vline(*hi, "on");
    }
    Figure::new(format!(
        "{rotor}: run-up with and without unbalance rejection ({}, {})",
        r.controller.name(),
        r.mode.name()
    ))
    .panel(cur.legend(true))
    .panel(force.legend(true))
    .panel(orbit.legend(true))
    .size(900, 1100)
}

/// The summary in words and numbers.
pub fn summary(r: &RejectionStudy) -> String {
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |v| format!("{v:.2}{unit}"));
    format!(
        "unbalance rejection ({}), controller {}, gain ε = {:.2} 1/s, on above {} Hz, off bands {:?} Hz\n\
         loop with the filter: stable at every analysed speed: {}; slowest convergence rate {:.2} 1/s\n\
         where fully active: smallest 1× current reduction {} (asked ≥ {TARGET_REDUCTION_DB} dB), \
         largest 1× current / bias {}\n\
         largest displacement / air gap: without {:.3}, with {:.3}\n{}\n",
        r.mode.name(),
        r.controller.name(),
        r.gain_per_s,
        r.on_above_hz,
        r.off_bands_hz,
        r.stable_with_filter,
        r.slowest_convergence_per_s(),
        opt(r.min_reduction_db, " dB"),
        opt(r.max_current_1x_over_bias, ""),
        r.max_displacement_over_gap[0],
        r.max_displacement_over_gap[1],
        r.verdict
    )
}

pub fn run(args: &Args) -> Result<()> {
    let s = study(&args.rotor)?;
    let kind = args.controller;
    let bar = progress(1000, "run-up without and with rejection");
    let r = s.rejection(kind, args.rate_factor, |i, n| {
        bar.set_position((1000 * i / n.max(1)) as u64)
    })?;
    bar.finish_and_clear();
    let doc = json!({
        "rotor": s.spec.name,
        "current_1x_a": { "speed_hz": r.with.speed_hz, "without": r.without.current_1x_a, "with": r.with.current_1x_a },
        "met": r.met,
        "analysis": r,
    });
    let text = format!("{}\n{}", s.loop_as_built().line(), summary(&r));
    args.output.print("rejection", &doc, &text)?;
    if let Some(dir) = args.output.dir()? {
        let mut files = Vec::new();
        let p = dir.join("rejection.csv");
        let mut headers = vec!["speed_hz".to_string(), "activity".to_string()];
        let mut cols = vec![r.with.speed_hz.clone(), r.activity.clone()];
        for (a, amb) in r.ambs.iter().enumerate() {
            for (run, tag) in [(&r.without, "without"), (&r.with, "with")] {
                headers.push(format!("current_1x_a_{amb}_{tag}"));
                cols.push(run.current_1x_a[a].clone());
                headers.push(format!("force_1x_n_{amb}_{tag}"));
                cols.push(run.force_1x_n[a].clone());
            }
        }
        for (k, sensor) in r.sensors.iter().enumerate() {
            for (run, tag) in [(&r.without, "without"), (&r.with, "with")] {
                headers.push(format!("orbit_1x_m_{sensor}_{tag}"));
                cols.push(run.orbit_1x_m[k].clone());
            }
        }
        let n = cols.iter().map(Vec::len).min().unwrap_or(0);
        cols.iter_mut().for_each(|c| c.truncate(n));
        let h: Vec<&str> = headers.iter().map(String::as_str).collect();
        write_csv(&p, &h, &cols)?;
        files.push(p);
        files.extend(figure(&r, &s.spec.name).save(&dir.join("rejection_1x"))?);
        wrote(&files);
    }
    Ok(())
}
