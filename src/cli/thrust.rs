//! `ambrotor thrust ROTOR.toml`: the thrust axis with its PD controller (paper §7, eq. 34):
//! natural frequency, damping, the frequency response (Fig. 14) and a step response (Fig. 15).

use super::common::{study, wrote, Output};
use ambrotor::closedloop::analysis::{log_grid, magnitude};
use ambrotor::closedloop::ThrustAxis;
use ambrotor::report::{write_csv, Figure, Panel, Series};
use ambrotor::study::Study;
use anyhow::{Context, Result};
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with a [thrust] table.
    pub rotor: PathBuf,
    /// Size of the force step of the time response, N.
    #[arg(long, default_value_t = 10.0)]
    pub step: f64,
    #[command(flatten)]
    pub output: Output,
}

pub fn run(args: &Args) -> Result<()> {
    let s = study(&args.rotor)?;
    anyhow::ensure!(
        s.spec.thrust.is_some(),
        "{}: no [thrust] table (current_gain, negative_stiffness, kp, kd)",
        args.rotor.display()
    );
    show(&s, args.step, &args.output)
}

/// The thrust axis of a study (which has a `[thrust]` table) under a force step of `step` N.
pub fn show(study: &Study, step: f64, output: &Output) -> Result<()> {
    anyhow::ensure!(step.is_finite(), "--step must be a finite number");
    let spec = &study.spec;
    let axis: ThrustAxis = study
        .thrust()
        .context("the rotor file has no [thrust] table")?;
    anyhow::ensure!(
        axis.stiffness() > 0.0,
        "the thrust loop is statically unstable: k_i k_p = {:.4e} N/m does not exceed k_s = {:.4e} N/m; raise kp",
        axis.current_gain * axis.kp,
        axis.negative_stiffness
    );
    let (wn, zeta) = (axis.natural_frequency(), axis.damping_ratio());
    let sys = axis.closed_loop()?;
    let hz = log_grid(1.0, 1000.0, 800);
    let mag = magnitude(&sys, 0, 0, &hz)?;
    // Ten periods of the natural frequency, 200 samples a period.
    let dt = 2.0 * PI / wn / 200.0;
    let r = axis.step_response(step, dt, 2000)?;
    let (time, z, i) = (r.time, r.z, r.current);
    let doc = json!({
        "rotor": spec.name,
        "axis": axis,
        "natural_frequency_hz": wn / (2.0 * PI),
        "damping_ratio": zeta,
        "static_compliance_m_per_n": 1.0 / axis.stiffness(),
        "frequency_hz": hz,
        "magnitude_m_per_n": mag,
        "step": {"force_n": step, "time_s": time, "z_m": z, "current_a": i},
    });
    let table = format!(
        "thrust axis of {}: m = {:.4} kg, k_i = {} N/A, k_s = {} N/m, PD k_p = {} A/m, k_d = {} A s/m\n\
         natural frequency {:.3} Hz, damping ratio {:.4}, static compliance {:.4e} m/N\n\
         step of {} N: final displacement {:.4e} m, peak {:.4e} m\n",
        spec.name,
        axis.mass,
        axis.current_gain,
        axis.negative_stiffness,
        axis.kp,
        axis.kd,
        wn / (2.0 * PI),
        zeta,
        1.0 / axis.stiffness(),
        step,
        step / axis.stiffness(),
        z.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    );
    output.print("thrust", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        wrote(&files(&spec.name, step, (hz, mag), (time, z, i), dir)?);
    }
    Ok(())
}

/// The response's and the step's CSV files and figures.
fn files(
    rotor: &str,
    step: f64,
    (hz, mag): (Vec<f64>, Vec<f64>),
    (time, z, i): (Vec<f64>, Vec<f64>, Vec<f64>),
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let p = dir.join("thrust_frf.csv");
    write_csv(
        &p,
        &["frequency_hz", "magnitude_m_per_n"],
        &[hz.clone(), mag.clone()],
    )?;
    files.push(p);
    let p = dir.join("thrust_step.csv");
    write_csv(
        &p,
        &["time_s", "z_m", "current_a"],
        &[time.clone(), z.clone(), i.clone()],
    )?;
    files.push(p);
    files.extend(
        Figure::new(format!("{}: thrust axis, PD (eq. 34)", rotor))
            .panel(
                Panel::new("frequency [Hz]", "|z / F_z| [m/N]")
                    .log_x()
                    .log_y()
                    .series(Series::new("PD", hz, mag)),
            )
            .save(&dir.join("thrust_frf"))?,
    );
    files.extend(
        Figure::new(format!("{}: thrust axis, {} N force step", rotor, step))
            .panel(Panel::new("", "z [µm]").series(Series::new(
                "displacement",
                time.clone(),
                z.iter().map(|v| 1e6 * v).collect(),
            )))
            .panel(
                Panel::new("time [s]", "control current [A]")
                    .series(Series::new("current", time, i)),
            )
            .size(1000, 800)
            .save(&dir.join("thrust_step"))?,
    );
    Ok(files)
}
