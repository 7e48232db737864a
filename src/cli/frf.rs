//! `ambrotor frf ROTOR.toml --speed HZ --input NAME --output NAME`: the receptance of the full FE
//! model (with its supports) from a force at one station to a displacement at another, as a Bode
//! plot and CSV. NAME is a station name (AMB, sensor, disk, bearing, EROM element) with `_x` or
//! `_y`, e.g. `B2_x`.

use super::args::RotorAt;
use super::common::{study, wrote, Output};
use ambrotor::closedloop::analysis::log_grid;
use ambrotor::report::number::format_significant;
use ambrotor::report::{write_csv, Figure, Panel, Series};
use anyhow::Result;
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub at: RotorAt,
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

pub fn run(args: &Args) -> Result<()> {
    let speed_hz = args.at.hz()?;
    anyhow::ensure!(
        args.from > 0.0 && args.to > args.from && args.to.is_finite() && args.points >= 2,
        "need 0 < --from < --to and --points ≥ 2"
    );
    let hz = log_grid(args.from, args.to, args.points);
    let n = hz.len();
    let study = study(&args.at.rotor)?;
    let spec = &study.spec;
    let r = study.receptance(speed_hz, &args.input, &args.output_at, &hz)?;
    let (mag, phase) = (r.magnitude_m_per_n, r.phase_deg);
    let peak = (r.peak_hz, r.peak_m_per_n);
    let doc = json!({"rotor": spec.name, "speed_hz": speed_hz, "input": args.input, "output": args.output_at, "frequency_hz": hz, "magnitude_m_per_n": mag, "phase_deg": phase});
    let t = format!(
        "receptance {} → {} of {} at {} Hz spin (full FE model, {} supports): {} frequencies {}-{} Hz\nlargest |H| = {:.4e} m/N at {:.2} Hz\n",
        args.input,
        args.output_at,
        spec.name,
        speed_hz,
        spec.bearings.len(),
        n,
        format_significant(hz[0], 6),
        format_significant(hz[n - 1], 6),
        peak.1,
        peak.0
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
            if args.at.rpm {
                format!("{} rpm spin", args.at.speed)
            } else {
                format!("{} Hz spin", args.at.speed)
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
