//! `ambrotor frf ROTOR.toml --speed HZ --input NAME --output NAME`: the receptance of the full FE
//! model (with its supports) from a force at one station to a displacement at another, as a Bode
//! plot and CSV. NAME is a station name (AMB, sensor, disk, bearing, EROM element) with `_x` or
//! `_y`, e.g. `B2_x`.

use super::common::{load, wrote, Output};
use ambrotor::closedloop::analysis::log_grid;
use ambrotor::erom::default_stations;
use ambrotor::fe::{dof, Dof, FeModel};
use ambrotor::input::RotorSpec;
use ambrotor::report::{write_csv, Figure, Panel, Series};
use anyhow::{bail, Context, Result};
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML).
    pub rotor: PathBuf,
    /// Spin speed, Hz (with --rpm: rpm; negative: the other spin direction).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub speed: f64,
    /// Take --speed in rpm.
    #[arg(long)]
    pub rpm: bool,
    /// Force input: STATION_x or STATION_y.
    #[arg(long)]
    pub input: String,
    /// Displacement output: STATION_x or STATION_y.
    #[arg(long = "output")]
    pub output_at: String,
    /// Lowest excitation frequency, Hz.
    #[arg(long, default_value_t = 1.0)]
    pub from: f64,
    /// Highest excitation frequency, Hz.
    #[arg(long, default_value_t = 1000.0)]
    pub to: f64,
    /// Number of (log-spaced) frequencies.
    #[arg(long, default_value_t = 1000)]
    pub points: usize,
    #[command(flatten)]
    pub output: Output,
}

/// The global DOF of `NAME_x` / `NAME_y`.
fn resolve(spec: &RotorSpec, model: &FeModel, name: &str) -> Result<usize> {
    let (station, d) = name
        .rsplit_once('_')
        .with_context(|| format!("\"{name}\": expected STATION_x or STATION_y"))?;
    let dir = match d {
        "x" => Dof::X,
        "y" => Dof::Y,
        _ => bail!("\"{name}\": the direction must be _x or _y"),
    };
    let mut known: Vec<(String, f64)> = Vec::new();
    known.extend(spec.ambs.iter().map(|a| (a.name.clone(), a.z)));
    known.extend(spec.sensors.iter().map(|s| (s.name.clone(), s.z)));
    known.extend(spec.disks.iter().map(|s| (s.name.clone(), s.z)));
    known.extend(spec.bearings.iter().map(|s| (s.name.clone(), s.z)));
    let st = spec
        .erom
        .stations
        .clone()
        .unwrap_or_else(|| default_stations(spec));
    if let Some(names) = &spec.erom.names {
        known.extend(names.iter().cloned().zip(st));
    }
    let Some((_, z)) = known.iter().find(|(n, _)| n == station) else {
        let names: Vec<&str> = known.iter().map(|k| k.0.as_str()).collect();
        bail!("no station named \"{station}\" (known: {names:?})");
    };
    let node = model
        .mesh
        .node_at(*z)
        .with_context(|| format!("station {station} at z = {z} m is not a node"))?;
    Ok(dof(node, dir))
}

pub fn run(args: &Args) -> Result<()> {
    anyhow::ensure!(args.speed.is_finite(), "--speed must be a finite number");
    anyhow::ensure!(
        args.from > 0.0 && args.to > args.from && args.to.is_finite() && args.points >= 2,
        "need 0 < --from < --to and --points ≥ 2"
    );
    let hz = log_grid(args.from, args.to, args.points);
    let n = hz.len();
    let speed_hz = if args.rpm {
        args.speed / 60.0
    } else {
        args.speed
    };
    let (spec, model) = load(&args.rotor)?;
    let (i, o) = (
        resolve(&spec, &model, &args.input)?,
        resolve(&spec, &model, &args.output_at)?,
    );
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let r = model.receptance(2.0 * std::f64::consts::PI * speed_hz, i, o, &w)?;
    let mag: Vec<f64> = r.values.iter().map(|v| v.norm()).collect();
    let phase = ambrotor::statespace::unwrapped_phase_deg(&r.values);
    let peak = mag.iter().enumerate().fold(
        (0, 0.0),
        |acc, (k, &m)| if m > acc.1 { (k, m) } else { acc },
    );
    let doc = json!({"rotor": spec.name, "speed_hz": speed_hz, "input": args.input, "output": args.output_at, "frequency_hz": hz, "magnitude_m_per_n": mag, "phase_deg": phase});
    let t = format!(
        "receptance {} → {} of {} at {} Hz spin (full FE model, {} supports): {} frequencies {}-{} Hz\nlargest |H| = {:.4e} m/N at {:.2} Hz\n",
        args.input,
        args.output_at,
        spec.name,
        speed_hz,
        spec.bearings.len(),
        n,
        hz[0],
        hz[n - 1],
        peak.1,
        hz[peak.0]
    );
    args.output.print("frf", &doc, &t)?;
    if let Some(dir) = args.output.dir()? {
        wrote(&files(args, &spec.name, (hz, mag, phase), dir)?);
    }
    Ok(())
}

/// `frf.csv` and the figure of magnitude and phase.
fn files(
    args: &Args,
    rotor: &str,
    (hz, mag, phase): (Vec<f64>, Vec<f64>, Vec<f64>),
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let p = dir.join("frf.csv");
    write_csv(
        &p,
        &["frequency_hz", "magnitude_m_per_n", "phase_deg"],
        &[hz.clone(), mag.clone(), phase.clone()],
    )?;
    let mut files = vec![p];
    files.extend(
        Figure::new(format!(
            "{}: {} → {} at {}",
            rotor,
            args.input,
            args.output_at,
            if args.rpm {
                format!("{} rpm spin", args.speed)
            } else {
                format!("{} Hz spin", args.speed)
            }
        ))
        .panel(
            Panel::new("", "|H| [m/N]")
                .log_x()
                .log_y()
                .series(Series::new("magnitude", hz.clone(), mag)),
        )
        .panel(
            Panel::new("frequency [Hz]", "phase [deg]")
                .log_x()
                .series(Series::new("phase", hz, phase)),
        )
        .size(1000, 800)
        .save(&dir.join("frf"))?,
    );
    Ok(files)
}
