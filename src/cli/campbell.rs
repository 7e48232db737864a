//! `ambrotor campbell ROTOR.toml --speeds START:STOP:COUNT [--rpm]`: the Campbell diagram.

use super::common::{progress, study, wrote, Output};
use ambrotor::input::limits;
use ambrotor::modal::{Campbell, ModalOptions};
use ambrotor::report::{self, format_table, write_csv, write_csv_rows, Cell};
use ambrotor::study::{CampbellCurves, Study};
use anyhow::{bail, Context, Result};
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML).
    pub rotor: PathBuf,
    /// Speed range START:STOP:COUNT, Hz (with --rpm: rpm).
    #[arg(long, default_value = "0:400:81")]
    pub speeds: String,
    /// Take --speeds in rpm.
    #[arg(long)]
    pub rpm: bool,
    /// Branches per whirl direction.
    #[arg(long, default_value_t = 6)]
    pub count: usize,
    /// Plane modes in the reduction basis (default: 3·count + 10, at least 24; all if fewer).
    #[arg(long)]
    pub basis: Option<usize>,
    /// The rotor on its AMBs with their PID loops closed ([controller] kind, chain, gains):
    /// closed-loop modes and damping, and their 1× crossings.
    #[arg(long)]
    pub amb: bool,
    /// With --amb: pid, lqg or lq (ideal); default the one the design recommends, stated.
    #[arg(long, value_enum, requires = "amb")]
    pub controller: Option<ambrotor::closedloop::LoopController>,
    #[command(flatten)]
    pub as_built: super::design::LoopArg,
    #[command(flatten)]
    pub output: Output,
}

pub(super) mod amb;

/// Parses `START:STOP:COUNT` into `COUNT` evenly spaced values.
pub fn parse_range(s: &str, what: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        bail!("{what} must be START:STOP:COUNT, got \"{s}\"");
    }
    let start: f64 = parts[0]
        .trim()
        .parse()
        .with_context(|| format!("{what}: START \"{}\" is not a number", parts[0]))?;
    let stop: f64 = parts[1]
        .trim()
        .parse()
        .with_context(|| format!("{what}: STOP \"{}\" is not a number", parts[1]))?;
    let count: usize = parts[2]
        .trim()
        .parse()
        .with_context(|| format!("{what}: COUNT \"{}\" is not a whole number", parts[2]))?;
    if !(start.is_finite() && stop.is_finite()) || start < 0.0 || stop <= start || count < 2 {
        bail!("{what} must have 0 ≤ START < STOP and COUNT ≥ 2, got \"{s}\"");
    }
    let (max_hz, max_count) = (limits::MAX_SPEED_HZ, limits::MAX_SPEED_COUNT);
    if stop > max_hz || count > max_count {
        bail!("{what} \"{s}\": {count} speeds up to {stop:e} Hz, above the limits of {max_count} speeds and {max_hz:e} Hz");
    }
    Ok((0..count)
        .map(|i| start + (stop - start) * i as f64 / (count - 1) as f64)
        .collect())
}

/// "UNSTABLE" for a negative damping ratio (the mode grows), else "stable".
fn stability(smallest_damping: f64) -> &'static str {
    if smallest_damping < 0.0 {
        "UNSTABLE"
    } else {
        "stable"
    }
}

pub fn run(args: &Args) -> Result<()> {
    show(&study(&args.rotor)?, args)
}

/// The Campbell diagram of a study over `args.speeds`.
pub fn show(study: &Study, args: &Args) -> Result<()> {
    let mut speeds = parse_range(&args.speeds, "--speeds")?;
    if args.rpm {
        speeds.iter_mut().for_each(|s| *s /= 60.0);
    }
    anyhow::ensure!(args.count >= 1, "--count must be at least 1");
    if args.amb {
        return amb::campbell(
            &args.rotor,
            &speeds,
            (args.controller, args.as_built.analog),
            &args.output,
        );
    }
    let spec = &study.spec;
    let opts = ModalOptions {
        count: args.count,
        basis: args.basis,
    };
    let bar = progress(speeds.len() as u64, "campbell");
    let tick = || bar.inc(1);
    // Frequencies from the full model by continuation where the rotor is conservative.
    let c = Campbell::compute_followed(study.model(), &speeds, &opts, Some(&tick))?;
    bar.finish_and_clear();
    let doc = json!({
        "rotor": spec.name,
        "speed_hz": c.speeds_hz,
        "basis_size": c.basis_size,
        "critical_speeds_hz": c.critical_speeds.iter().map(|s| s.speed_hz).collect::<Vec<_>>(),
        "critical_speeds": c.critical_speeds,
        "branches": c.branches,
    });
    let mut table = format!(
        "Campbell diagram of {}: {} speeds from {} to {} Hz, {} branches\n",
        spec.name,
        speeds.len(),
        speeds[0],
        speeds[speeds.len() - 1],
        c.branches.len()
    );
    let branch_rows: Vec<Vec<Cell>> = c
        .branches
        .iter()
        .map(|b| {
            let first = b
                .frequency_hz
                .iter()
                .copied()
                .find(|v| v.is_finite())
                .unwrap_or(f64::NAN);
            let last = b
                .frequency_hz
                .iter()
                .rev()
                .copied()
                .find(|v| v.is_finite())
                .unwrap_or(f64::NAN);
            let zeta = b
                .damping_ratio
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(f64::INFINITY, f64::min);
            vec![
                Cell::Text(b.label.clone()),
                Cell::Text(b.whirl.to_string()),
                Cell::Text(if b.rigid {
                    "rigid".into()
                } else {
                    "elastic".into()
                }),
                Cell::Float(first),
                Cell::Float(last),
                Cell::Float(if zeta.is_finite() { zeta } else { f64::NAN }),
                Cell::Text(stability(zeta).into()),
            ]
        })
        .collect();
    table += &format_table(
        &[
            "branch",
            "whirl",
            "kind",
            "frequency at the first speed [Hz]",
            "frequency at the last speed [Hz]",
            "smallest damping ratio",
            "stability",
        ],
        &branch_rows,
    );
    let unstable: Vec<&str> = c
        .branches
        .iter()
        .filter(|b| b.damping_ratio.iter().any(|v| *v < 0.0))
        .map(|b| b.label.as_str())
        .collect();
    if !unstable.is_empty() {
        table += &format!(
            "UNSTABLE: negative damping ratio on branches {}\n",
            unstable.join(", ")
        );
    }
    table += "\ncritical speeds (1× crossings)\n";
    let crit_rows: Vec<Vec<Cell>> = c
        .critical_speeds
        .iter()
        .map(|s| {
            vec![
                Cell::Float(s.speed_hz),
                Cell::Float(s.speed_hz * 60.0),
                Cell::Text(s.branch.clone()),
                Cell::Text(s.whirl.to_string()),
                Cell::Float(s.damping_ratio),
            ]
        })
        .collect();
    table += &format_table(
        &[
            "speed [Hz]",
            "speed [rpm]",
            "branch",
            "whirl",
            "damping ratio",
        ],
        &crit_rows,
    );
    args.output.print("campbell", &doc, &table)?;
    if let Some(dir) = args.output.dir()? {
        let mut written = Vec::new();
        let p = dir.join("campbell.csv");
        let mut headers = vec!["speed_hz".to_string()];
        let mut cols = vec![c.speeds_hz.clone()];
        for b in &c.branches {
            headers.push(format!("{}_frequency_hz", b.label));
            cols.push(b.frequency_hz.clone());
            headers.push(format!("{}_damping_ratio", b.label));
            cols.push(b.damping_ratio.clone());
        }
        let h: Vec<&str> = headers.iter().map(String::as_str).collect();
        write_csv(&p, &h, &cols)?;
        written.push(p);
        let p = dir.join("critical_speeds.csv");
        let rows: Vec<Vec<Cell>> = c
            .critical_speeds
            .iter()
            .map(|s| {
                vec![
                    Cell::Float(s.speed_hz),
                    Cell::Text(s.branch.clone()),
                    Cell::Text(s.whirl.to_string()),
                    Cell::Text(s.rigid.to_string()),
                    Cell::Float(s.damping_ratio),
                ]
            })
            .collect();
        write_csv_rows(
            &p,
            &["speed_hz", "branch", "whirl", "rigid", "damping_ratio"],
            &rows,
        )?;
        written.push(p);
        let mut fig = report::figures::campbell(&CampbellCurves::from(&c), &spec.name);
        if args.rpm {
            // Speeds in rpm on the x axis (the frequencies stay in Hz).
            for p in &mut fig.panels {
                p.x_label = "spin speed [rpm]".into();
                p.x_range = p.x_range.map(|(a, b)| (60.0 * a, 60.0 * b));
                p.series
                    .iter_mut()
                    .for_each(|s| s.x.iter_mut().for_each(|v| *v *= 60.0));
                p.markers.iter_mut().for_each(|m| {
                    m.x *= 60.0;
                    m.label = format!("{:.0} rpm, {}", 60.0 * m.y, m.label);
                });
            }
        }
        written.extend(fig.save(&dir.join("campbell"))?);
        wrote(&written);
    }
    Ok(())
}
