//! `ambrotor thrust ROTOR.toml`: the thrust axis with its PD controller (paper §7, eq. 34) on the
//! loop as built (`--analog`: the analog PD): the loop in words first, the analog natural
//! frequency and damping, a vertical rotor's static point, the verdict, the frequency response
//! (Fig. 14) and a step response (Fig. 15).

use super::common::{wrote, Output};
use super::design::{study_as_built, LoopArg};
use ambrotor::report::{write_csv, Figure, Panel, Series};
use ambrotor::study::thrust::ThrustResponse;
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
    pub as_built: LoopArg,
    #[command(flatten)]
    pub output: Output,
}

pub fn run(args: &Args) -> Result<()> {
    let (s, _) = study_as_built(&args.rotor, args.as_built.analog)?;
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
    let table = text(&r, step);
    output.print("thrust", &serde_json::to_value(&r)?, &table)?;
    if let Some(dir) = output.dir()? {
        wrote(&files(&r, step, dir)?);
    }
    Ok(())
}

/// The thrust axis in words: the loop first, the verdict after the static point.
fn text(r: &ThrustResponse, step: f64) -> String {
    let axis = &r.axis;
    let mut t = format!(
        "{}\nthrust axis of {}: m = {:.4} kg, k_i = {} N/A, k_s = {} N/m, PD k_p = {} A/m, \
         k_d = {} A s/m\nanalog PD at the centre (eq. 34): natural frequency {:.3} Hz, damping \
         ratio {:.4}, static compliance {:.4e} m/N\n",
        r.loop_line,
        r.rotor,
        axis.mass,
        axis.current_gain,
        axis.negative_stiffness,
        axis.kp,
        axis.kd,
        r.natural_frequency_hz,
        r.damping_ratio,
        r.static_compliance_m_per_n,
    );
    if let Some(p) = &r.static_point {
        t += &format!("{}\n", p.line());
        for w in &p.warnings {
            t += &format!("warning: {w}\n");
        }
    }
    t += &format!(
        "{}\nstep of {} N: final displacement {:.4e} m, peak {:.4e} m\n",
        r.verdict,
        step,
        r.step_final_m(),
        r.step_peak_m()
    );
    t
}

/// The response's and the step's CSV files and figures.
fn files(r: &ThrustResponse, step: f64, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let p = dir.join("thrust_frf.csv");
    write_csv(
        &p,
        &["frequency_hz", "magnitude_m_per_n"],
        &[r.frequency_hz.clone(), r.magnitude_m_per_n.clone()],
    )?;
    files.push(p);
    let p = dir.join("thrust_step.csv");
    let s = &r.step;
    write_csv(
        &p,
        &["time_s", "z_m", "current_a"],
        &[s.time_s.clone(), s.z_m.clone(), s.current_a.clone()],
    )?;
    files.push(p);
    for (stem, fig) in figures(r, step) {
        files.extend(fig.save(&dir.join(stem))?);
    }
    Ok(files)
}

/// The thrust axis's figures by file stem: the frequency response (Fig. 14) and the response
/// to a force step of `step` N (Fig. 15).
pub(crate) fn figures(r: &ThrustResponse, step: f64) -> [(&'static str, Figure); 2] {
    let s = &r.step;
    let (law, label) = match &r.sampled {
        Some(d) => (
            format!("PD sampled at {} Hz", d.sample_rate_hz),
            "PD as built",
        ),
        None => ("analog PD (eq. 34)".to_string(), "PD"),
    };
    let frf = Figure::new(format!("{}: thrust axis, {law}", r.rotor)).panel(
        Panel::new("frequency [Hz]", "|z / F_z| [m/N]")
            .log_x()
            .log_y()
            .series(Series::new(
                label,
                r.frequency_hz.clone(),
                r.magnitude_m_per_n.clone(),
            )),
    );
    let time = Figure::new(format!(
        "{}: thrust axis, {law}, {step} N force step",
        r.rotor
    ))
    .panel(Panel::new("", "z [µm]").series(Series::new(
        "displacement",
        s.time_s.clone(),
        s.z_m.iter().map(|v| 1e6 * v).collect(),
    )))
    .panel(
        Panel::new("time [s]", "control current [A]").series(Series::new(
            "current",
            s.time_s.clone(),
            s.current_a.clone(),
        )),
    )
    .size(1000, 800);
    [("thrust_frf", frf), ("thrust_step", time)]
}
