//! `ambrotor thrust ROTOR.toml`: the thrust axis with its PD controller (paper §7, eq. 34):
//! natural frequency, damping, the frequency response (Fig. 14) and a step response (Fig. 15).

use super::common::{study, wrote, Output};
use ambrotor::report::{write_csv, Figure, Panel, Series};
use ambrotor::study::Study;
use anyhow::{Context, Result};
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
    let r = study
        .thrust_response(step)
        .context("the rotor file has no [thrust] table")??;
    let axis = &r.axis;
    let z = &r.step.z_m;
    let table = format!(
        "thrust axis of {}: m = {:.4} kg, k_i = {} N/A, k_s = {} N/m, PD k_p = {} A/m, k_d = {} A s/m\n\
         natural frequency {:.3} Hz, damping ratio {:.4}, static compliance {:.4e} m/N\n\
         step of {} N: final displacement {:.4e} m, peak {:.4e} m\n",
        r.rotor,
        axis.mass,
        axis.current_gain,
        axis.negative_stiffness,
        axis.kp,
        axis.kd,
        r.natural_frequency_hz,
        r.damping_ratio,
        r.static_compliance_m_per_n,
        step,
        step / axis.stiffness(),
        z.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    );
    output.print("thrust", &serde_json::to_value(&r)?, &table)?;
    if let Some(dir) = output.dir()? {
        let s = r.step;
        let curves = (r.frequency_hz, r.magnitude_m_per_n);
        wrote(&files(
            &r.rotor,
            step,
            curves,
            (s.time_s, s.z_m, s.current_a),
            dir,
        )?);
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
