//! `ambrotor report ROTOR.toml --out DIR`: every analysis of the rotor in one command — info,
//! modes at rest, the Campbell diagram, the EROM, (with AMBs and sensors) the control design
//! and the run-up, the thrust axis — as tables on stdout (or one JSON document with `--json`)
//! and JSON, CSV, SVG and PNG files and `report.html` in DIR. Everything runs on one
//! [`Study`] of the rotor file, which keeps each result by its inputs; `computations.json`
//! counts the Campbell diagrams and control designs the run computed
//! ([`ambrotor::computations`]).

use super::args::{ModesArgs, RotorAt};
use super::campbell::parse_range;
use super::common::{progress, say, wrote, Output, Sink};
use super::{campbell, design, erom, info, modes, page, thrust};
use ambrotor::report::{figures, write_csv};
use ambrotor::study::{RunupOptions, RunupStudy, Study};
use anyhow::Result;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML).
    pub rotor: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Campbell speed range START:STOP:COUNT, Hz.
    #[arg(long, default_value = "0:400:81")]
    pub speeds: String,
    /// Oscillating modes in the modes table (forward and backward counted separately).
    #[arg(long, default_value_t = 8)]
    pub count: usize,
    /// Print one JSON document (every section under its name) instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Speed-up of the run-up's ramp over the rotor file's `[runup] rate_hz_per_s` (the
    /// report's run-up is shortened to keep the report quick; 1 = as the file says).
    #[arg(long, default_value_t = RUNUP_SPEEDUP)]
    pub runup_speedup: f64,
    /// Leave the run-up (time simulation) out.
    #[arg(long)]
    pub no_runup: bool,
    #[command(flatten)]
    pub as_built: design::LoopArg,
}

/// The report's default run-up speed-up (see [`Args::runup_speedup`]).
pub const RUNUP_SPEEDUP: f64 = 10.0;

pub fn run(args: &Args) -> Result<()> {
    let sink: Option<Sink> = args
        .json
        .then(|| Rc::new(RefCell::new(serde_json::Map::new())));
    let output = Output {
        json: args.json,
        out: Some(args.out.clone()),
        sink: sink.clone(),
    };
    let (study, lab) = design::study_as_built(&args.rotor, args.as_built.analog)?;
    let speeds = parse_range(&args.speeds, "--speeds")?;
    output.print("loop_as_built", &serde_json::to_value(&lab)?, &lab.line())?;
    let runup = analyses(&study, args, &output, &lab)?;
    let html = page::write(
        &args.rotor,
        (&study, &lab),
        &args.out,
        (&speeds, args.count),
        runup.as_ref(),
    )?;
    wrote(&[html]);
    let counts = ambrotor::computations::counts();
    output.print(
        "computations",
        &serde_json::to_value(counts)?,
        &format!(
            "computed in this report: {} Campbell diagrams, {} control designs ({} LQ weight choices, {} Kalman recovery searches)",
            counts.campbell, counts.design, counts.weight_search, counts.recovery_search
        ),
    )?;
    if let Some(sink) = sink {
        let doc = serde_json::Value::Object(sink.take());
        say(&serde_json::to_string_pretty(&doc)?);
    }
    Ok(())
}

/// Every section but the page: info, modes, Campbell, EROM, design and run-up, thrust; the
/// run-up, if it ran.
fn analyses(
    study: &Study,
    args: &Args,
    output: &Output,
    lab: &ambrotor::control::LoopAsBuilt,
) -> Result<Option<RunupStudy>> {
    let speeds = parse_range(&args.speeds, "--speeds")?;
    info::show(study, output)?;
    modes::show(
        study,
        &modes::Args {
            at: RotorAt::at_rest(args.rotor.clone()),
            count: args.count,
            model: ModesArgs::free_rotor(args.as_built),
            output: output.clone(),
        },
    )?;
    campbell::show(
        study,
        &campbell::Args {
            rotor: args.rotor.clone(),
            speeds: campbell_speeds(study, &speeds),
            rpm: false,
            // The design's critical-speed diagram has the default count (one diagram).
            count: ambrotor::modal::ModalOptions::default().count,
            model: ModesArgs::free_rotor(args.as_built),
            output: output.clone(),
        },
    )?;
    let spec = &study.spec;
    if spec.bearings.is_empty() || !spec.ambs.is_empty() {
        erom::show(study, output)?;
    }
    let mut runup = None;
    if !spec.ambs.is_empty() && !spec.sensors.is_empty() {
        // The design needs a controllable rotor (AMBs, sensors, a tunable PID): when it fails,
        // the report keeps what it has and says why.
        match design::show(study, &speeds, output, lab) {
            Err(e) => super::common::note(&format!("control design skipped: {e:#}")),
            Ok(()) if !args.no_runup => match show_runup(study, &speeds, args, output) {
                Ok(r) => runup = Some(r),
                Err(e) => super::common::note(&format!("run-up skipped: {e:#}")),
            },
            Ok(()) => {}
        }
    }
    if spec.thrust.is_some() {
        thrust::show(study, page::THRUST_STEP_N, output)?;
    }
    Ok(runup)
}

/// The Campbell section's speeds as `--speeds` reads them: the grid of the design's critical
/// speeds over `speeds` ([`ambrotor::closedloop::Designer::critical_speed_grid`], from 0 to
/// their top), so that the section, the page and the design read one diagram.
fn campbell_speeds(study: &Study, speeds: &[f64]) -> String {
    let grid =
        ambrotor::closedloop::Designer::critical_speed_grid(&study.spec.controller.design, speeds);
    let top = speeds.iter().copied().fold(0.0, f64::max);
    format!("0:{top}:{}", grid.len())
}

/// The run-up (PID and PID + LQ), its table, JSON, CSV and run-up diagram.
fn show_runup(study: &Study, speeds: &[f64], args: &Args, output: &Output) -> Result<RunupStudy> {
    let opts = RunupOptions {
        rate_factor: args.runup_speedup,
        ..RunupOptions::default()
    };
    let bar = progress(1, "run-up");
    let r = study.runup_of_design(speeds, &opts, |k, n| {
        bar.set_length(n as u64);
        bar.set_position(k as u64);
    })?;
    bar.finish_and_clear();
    let mut t = format!(
        "run-up of {}: {:.0} → {:.0} Hz at {:.0} Hz/s ({}× the rotor file's {:.0} Hz/s), {:.3} s at {} Hz\n",
        study.spec.name,
        r.start_hz,
        r.end_hz,
        r.rate_hz_per_s,
        args.runup_speedup,
        r.file_rate_hz_per_s,
        r.duration_s,
        r.sample_rate_hz
    );
    for run in &r.runs {
        let s = &run.summary;
        t += &format!(
            "{:<4} touchdown {:<5} saturated {:<5} largest displacement {:.3e} m{}, passed {:.1?} Hz\n",
            s.controller.name(),
            s.touchdown,
            s.current_saturated,
            s.largest_displacement_m(),
            if run.ran_away() {
                " (RAN AWAY: beyond the air gap)"
            } else {
                ""
            },
            s.passed_critical_speeds_hz
        );
    }
    for f in &r.failed {
        t += &format!(
            "{:<4} NOT RUN: the controller could not be designed: {}\n",
            f.controller.name(),
            f.reason
        );
    }
    output.print("runup", &serde_json::to_value(&r)?, &t)?;
    if let Some(dir) = output.dir()? {
        wrote(&runup_files(&r, &study.spec.name, dir)?);
    }
    Ok(r)
}

fn runup_files(r: &RunupStudy, rotor: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = figures::runup(r, rotor)
        .save(&dir.join("report_runup"))?
        .into();
    for run in &r.runs {
        let name = run.summary.controller.name();
        let p = dir.join(format!("report_runup_{name}.csv"));
        let mut headers = vec!["speed_hz".to_string()];
        headers.extend(r.sensors.iter().map(|s| format!("{s}_amplitude_m")));
        let h: Vec<&str> = headers.iter().map(String::as_str).collect();
        let mut cols = vec![run.envelope_speed_hz.clone()];
        cols.extend(run.envelope_m.iter().cloned());
        write_csv(&p, &h, &cols)?;
        files.push(p);
    }
    Ok(files)
}
