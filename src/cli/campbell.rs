//! `ambrotor campbell ROTOR.toml --speeds START:STOP:COUNT [--rpm]`: the Campbell diagram.

use super::args::ModesArgs;
use super::common::{progress, study, wrote, Output};
use ambrotor::input::limits;
use ambrotor::modal::{Campbell, ModalOptions};
use ambrotor::report::{self, format_table, write_csv, write_csv_rows, Cell};
use ambrotor::study::{CampbellCurves, Study};
use anyhow::{bail, Context, Result};
use serde_json::json;
use std::path::{Path, PathBuf};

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
    #[command(flatten)]
    pub model: ModesArgs,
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

pub fn run(args: &Args) -> Result<()> {
    show(&study(&args.rotor)?, args)
}

/// The Campbell diagram of a study over `args.speeds` (the study's: computed once per grid
/// and count, shared with the page of `report`).
pub fn show(study: &Study, args: &Args) -> Result<()> {
    let mut speeds = parse_range(&args.speeds, "--speeds")?;
    if args.rpm {
        speeds.iter_mut().for_each(|s| *s /= 60.0);
    }
    anyhow::ensure!(args.count >= 1, "--count must be at least 1");
    if args.model.amb {
        return amb::campbell(&args.rotor, &speeds, args.model.choice(), &args.output);
    }
    let spec = &study.spec;
    let opts = ModalOptions {
        count: args.count,
        basis: args.model.basis,
    };
    let bar = progress(speeds.len() as u64, "campbell");
    let tick = || bar.inc(1);
    let c = study.campbell(&speeds, &opts, Some(&tick))?;
    bar.finish_and_clear();
    let doc = json!({
        "rotor": spec.name,
        "speed_hz": c.speeds_hz,
        "basis_size": c.basis_size,
        "critical_speeds_hz": c.critical_speeds.iter().map(|s| s.speed_hz).collect::<Vec<_>>(),
        "critical_speeds": c.critical_speeds,
        "branches": c.branches,
    });
    args.output
        .print("campbell", &doc, &table(&c, &spec.name))?;
    if let Some(dir) = args.output.dir()? {
        let mut written = files(&c, dir)?;
        let mut fig = report::figures::campbell(&CampbellCurves::from(&*c), &spec.name);
        if args.rpm {
            in_rpm(&mut fig);
        }
        written.extend(fig.save(&dir.join("campbell"))?);
        wrote(&written);
    }
    Ok(())
}

/// The branches' table, the unstable ones named, and the critical speeds' table.
fn table(c: &Campbell, rotor: &str) -> String {
    let speeds = &c.speeds_hz;
    let mut table = format!(
        "Campbell diagram of {rotor}: {} speeds from {} to {} Hz, {} branches\n",
        speeds.len(),
        speeds[0],
        speeds[speeds.len() - 1],
        c.branches.len()
    );
    let branch_rows: Vec<Vec<Cell>> = c
        .branches
        .iter()
        .map(|b| {
            let (first, last) = b.end_frequencies();
            let zeta = b.smallest_damping();
            let kind = if b.rigid { "rigid" } else { "elastic" };
            let stability = if zeta.is_some_and(|z| z < 0.0) {
                "UNSTABLE"
            } else {
                "stable"
            };
            vec![
                Cell::Text(b.label.clone()),
                Cell::Text(b.whirl.to_string()),
                Cell::Text(kind.into()),
                Cell::Float(first),
                Cell::Float(last),
                Cell::Float(zeta.unwrap_or(f64::NAN)),
                Cell::Text(stability.into()),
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
        .filter(|b| b.is_unstable())
        .map(|b| b.label.as_str())
        .collect();
    if !unstable.is_empty() {
        table += &format!(
            "UNSTABLE: negative damping ratio on branches {}\n",
            unstable.join(", ")
        );
    }
    table + "\ncritical speeds (1× crossings)\n" + &critical_table(c)
}

/// What a row of [`critical_rows`] is for: the table (speed also in rpm) or the CSV (the branch's
/// kind after its whirl).
#[derive(Clone, Copy, PartialEq)]
enum Layout {
    Table,
    Csv,
}

/// One row per critical speed: speed, branch, whirl and damping ratio, laid out for `layout`.
fn critical_rows(c: &Campbell, layout: Layout) -> Vec<Vec<Cell>> {
    c.critical_speeds
        .iter()
        .map(|s| {
            let mut row = vec![Cell::Float(s.speed_hz)];
            if layout == Layout::Table {
                row.push(Cell::Float(s.speed_hz * 60.0));
            }
            row.extend([
                Cell::Text(s.branch.clone()),
                Cell::Text(s.whirl.to_string()),
            ]);
            if layout == Layout::Csv {
                row.push(Cell::Text(s.rigid.to_string()));
            }
            row.push(Cell::Float(s.damping_ratio));
            row
        })
        .collect()
}

fn critical_table(c: &Campbell) -> String {
    let rows = critical_rows(c, Layout::Table);
    format_table(
        &[
            "speed [Hz]",
            "speed [rpm]",
            "branch",
            "whirl",
            "damping ratio",
        ],
        &rows,
    )
}

/// `campbell.csv` (every branch's frequency and damping per speed) and `critical_speeds.csv`.
fn files(c: &Campbell, dir: &Path) -> Result<Vec<PathBuf>> {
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
    let q = dir.join("critical_speeds.csv");
    let rows = critical_rows(c, Layout::Csv);
    write_csv_rows(
        &q,
        &["speed_hz", "branch", "whirl", "rigid", "damping_ratio"],
        &rows,
    )?;
    Ok(vec![p, q])
}

/// Speeds in rpm on the x axis (the frequencies stay in Hz).
fn in_rpm(fig: &mut report::Figure) {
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
