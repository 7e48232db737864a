//! `ambrotor simulate ROTOR.toml levitation|unbalance|runup|drop`: the nonlinear rotor on its
//! nonlinear AMBs under the digital controller, in the time domain (`ambrotor::sim`). JSON per
//! controller (touchdowns with their whirl, contact forces, friction energy, largest
//! displacement and current, saturation, current beyond the bias, peaks through the critical
//! speeds, critical speeds passed, the verdict in words); with `--out DIR` the run-up diagram,
//! orbits, the orbits in the backup clearance and the contact forces, currents against their
//! limit, speed against time, and CSV time histories.

mod figures;

use super::common::{note, study, wrote, Output};
use ambrotor::sim::passage::CriticalSource;
use ambrotor::sim::{ControllerKind, Scenario, Summary};
use ambrotor::study::{ControllerRun, SimulationRequest, SimulationStudy, Study};
use anyhow::{bail, Result};
use serde_json::json;
use std::path::PathBuf;

pub(crate) use figures::{contact_figure_pair, ContactTrace};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    Levitation,
    Unbalance,
    Runup,
    Drop,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]], [[sensor]]; optionally [[backup_bearing]],
    /// [[unbalance]], [runup].
    pub rotor: PathBuf,
    /// levitation (from the backup bearings), unbalance (constant --speed), runup ([runup]),
    /// drop (power loss at --speed, then a coast-down).
    pub scenario: Which,
    /// Speed of the unbalance run or of the drop, Hz.
    #[arg(long)]
    pub speed: Option<f64>,
    /// Coast-down deceleration after a drop, Hz/s (default: the [runup] rate).
    #[arg(long)]
    pub deceleration: Option<f64>,
    /// The controller to run (default: all three).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerKind>,
    /// Controller sample rate, Hz (default: `[controller.chain] sample_rate_hz`, else 10 kHz).
    #[arg(long, value_parser = super::common::sample_rate_flag)]
    pub sample_rate: Option<f64>,
    /// Duration, s (default: 0.5 levitation, 2 unbalance and drop, the ramp for a run-up).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Inner RK4 steps per controller sample, near the backup bearings too (default: from the
    /// fastest motion retained, `ω h ≤ 0.4`).
    #[arg(long)]
    pub substeps: Option<usize>,
    /// Keep every N-th controller sample in the CSV histories (the plots use every sample).
    #[arg(long, default_value_t = 10)]
    pub decimate: usize,
    /// Run the DSP with the rotor file's [controller.unbalance_rejection] (its notch filter).
    #[arg(long)]
    pub rejection: bool,
    #[command(flatten)]
    pub output: Output,
}

/// The controller asked for, or all three.
pub(super) fn kinds(c: Option<ControllerKind>) -> Vec<ControllerKind> {
    c.map_or(ControllerKind::ALL.to_vec(), |k| vec![k])
}

pub fn run(args: &Args) -> Result<()> {
    let s = study(&args.rotor)?;
    let req = request(&s, args)?;
    let bar = Bar::default();
    let r = s.simulate(&req, |kind, k, n| bar.at(kind, k, n))?;
    bar.finish();
    if let Some(n) = &r.default_unbalance {
        note(&format!("note: {n}"));
    }
    let doc = serde_json::to_value(&r)?;
    let t = text(args, &s, &r);
    args.output.print("simulate", &doc, &t)?;
    if let Some(dir) = args.output.dir()? {
        let every = args.decimate.max(1);
        wrote(&figures::outputs(&r, dir, args.scenario, every)?);
    }
    Ok(())
}

/// The progress bar of the run under way, one per controller.
#[derive(Default)]
struct Bar(std::cell::RefCell<Option<(ControllerKind, indicatif::ProgressBar)>>);

impl Bar {
    fn at(&self, kind: ControllerKind, k: usize, n: usize) {
        let mut cur = self.0.borrow_mut();
        if cur.as_ref().is_none_or(|(c, _)| *c != kind) {
            if let Some((_, b)) = cur.take() {
                b.finish_and_clear();
            }
            *cur = Some((kind, new_bar(kind)));
        }
        if let Some((_, b)) = cur.as_ref() {
            b.set_length(n as u64);
            b.set_position(k as u64);
        }
    }

    fn finish(&self) {
        if let Some((_, b)) = self.0.borrow_mut().take() {
            b.finish_and_clear();
        }
    }
}

fn new_bar(kind: ControllerKind) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{:<4} {{bar:40}} {{pos}}/{{len}} samples {{elapsed}}",
            kind.name()
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// The simulation the flags ask for.
fn request(s: &Study, args: &Args) -> Result<SimulationRequest> {
    anyhow::ensure!(
        !args.rejection || s.spec.controller.radial.unbalance_rejection.is_some(),
        "--rejection: {} has no [controller.unbalance_rejection]",
        s.spec.name
    );
    if args.substeps == Some(0) {
        bail!("--substeps must be at least 1");
    }
    Ok(SimulationRequest {
        sample_rate_hz: args.sample_rate,
        duration_s: args.duration,
        substeps: args.substeps,
        rejection: args.rejection,
        ..SimulationRequest::new(scenario(args)?, kinds(args.controller))
    })
}

/// The scenario the flags ask for.
fn scenario(args: &Args) -> Result<Scenario> {
    Ok(match args.scenario {
        Which::Levitation => Scenario::Levitation,
        Which::Runup => Scenario::Runup,
        Which::Unbalance => match args.speed {
            Some(s) if s.is_finite() && s >= 0.0 => Scenario::Unbalance { speed_hz: s },
            _ => bail!("unbalance needs --speed HZ (a speed ≥ 0)"),
        },
        Which::Drop => match (args.speed, args.deceleration) {
            (_, Some(d)) if !(d.is_finite() && d > 0.0) => {
                bail!("--deceleration must be positive (Hz/s), got {d}")
            }
            (Some(s), d) if s.is_finite() && s >= 0.0 => Scenario::Drop {
                speed_hz: s,
                deceleration_hz_per_s: d,
            },
            _ => bail!("drop needs --speed HZ (a speed ≥ 0)"),
        },
    })
}

/// The table of the runs.
fn text(args: &Args, s: &Study, r: &SimulationStudy) -> String {
    let mut t = format!(
        "{} of {}: {} samples at {} Hz ({} RK4 steps of {:.2e} s each), {:.3} s\n{}\n",
        match args.scenario {
            Which::Levitation => "levitation",
            Which::Unbalance => "unbalance response",
            Which::Runup => "run-up",
            Which::Drop => "drop (power loss) and coast-down",
        },
        s.spec.name,
        r.runs.0.first().map_or(0, |r| r.result.steps),
        r.sample_rate_hz,
        r.runs.0.first().map_or(0, |r| r.result.substeps),
        r.runs.0.first().map_or(0.0, |r| r.result.inner_step_s),
        r.duration_s,
        super::common::loop_line(s, r.sample_rate_hz),
    );
    t += &format!(
        "rotor-only 1× crossings (the FE rotor without its AMBs: they set the run's end and the LQ \
         targets): {:.1?} Hz; the machine's critical speeds are each run's below\n",
        r.critical_speeds_hz
    );
    for run in &r.runs.0 {
        t += &run_lines(r, run);
    }
    t
}

/// The lines of one run in the table.
fn run_lines(r: &SimulationStudy, run: &ControllerRun) -> String {
    let s = &run.summary;
    let mut t = format!(
        "{:<4} touchdown {:<5} saturated {:<5} max displacement {:.3e} m, max current {:.3} A, \
         passed {} Hz, wall {:.2} s\n",
        run.kind().name(),
        s.touchdown,
        s.current_saturated,
        s.largest_displacement_m(),
        s.largest_current_a(),
        json!(s.passed_critical_speeds_hz),
        run.wall_time_s,
    );
    t += &crossing_line(s);
    if let Some(t_d) = s.diverged_at_s {
        t += &format!("     the motion ran away at t = {t_d:.4} s: run stopped there\n");
    } else if let Some(f) = s.ran_away_at_hz {
        t += &format!(
            "     the rotor left the AMB air gap ({:.3e} m) at {f:.1} Hz: no critical speed above \
             is passed, and the displacements beyond are not physical\n",
            r.simulation.air_gap_m()
        );
    }
    let outcome = match s.held {
        Some(true) => "OK: ",
        Some(false) => "FAILED: ",
        None => "",
    };
    t += &format!("     {outcome}{}\n", s.verdict);
    if let Some(Some(f)) = &run.steady_1x {
        t += &steady_line(f);
    }
    if let Some(d) = &s.drop {
        t += &format!(
            "     drop at {:.1} Hz: contact after {} s, peak contact force {} N, whirl {} at {} Hz \
             (rolling without slip: {} Hz), friction energy {:.2} J, {:.1} Hz at the end\n",
            d.speed_hz,
            json!(d.time_to_contact_s),
            json!(d.peak_contact_force_n),
            json!(d.whirl),
            json!(d.whirl_frequency_hz),
            json!(d.rolling_whirl_hz),
            d.friction_energy_j,
            d.end_speed_hz,
        );
    }
    if let Some(l) = &s.levitation {
        // A rotor that never rose has no rise time (NaN in the run).
        let rise = Some(l.rise_time_s).filter(|r| r.is_finite()).map_or(
            "none (the rotor did not rise from 10 % to 90 % of its travel)".into(),
            |r| format!("{r:.4} s"),
        );
        t += &format!(
            "     rise time {rise}, overshoot {:.1} %, peak current {:.3} A\n",
            l.overshoot_percent, l.peak_current_a
        );
    }
    t
}

/// The line of the steady 1× fit at the end of a constant-speed run.
fn steady_line(f: &ambrotor::study::steady::SteadyOneX) -> String {
    use ambrotor::study::steady::{STEADY_CHANGE, STEADY_RESIDUAL};
    let list = |v: &[f64], unit: &str, scale: f64| -> String {
        let items: Vec<String> = v
            .iter()
            .map(|v| format!("{:.4}{unit}", v * scale))
            .collect();
        items.join(", ")
    };
    let what = if f.steady {
        "steady 1×"
    } else {
        "NOT STEADY (a transient, a sub-harmonic or a limit cycle remains: the amplitudes are no \
         steady state) — 1× fit"
    };
    format!(
        "     {what} over the last {:.0} revolutions at {:.2} Hz ({}): amplitude [{}], phase \
         [{}]; 1× current per AMB [{}] A; fit residual {:.2e}, change between halves {:.2e} \
         (steady: at most {STEADY_RESIDUAL} and {STEADY_CHANGE})\n",
        f.revolutions,
        f.speed_hz,
        f.signals.join(", "),
        list(&f.sensor_amplitude_m, " µm", 1e6),
        list(&f.sensor_phase_deg, "°", 1.0),
        list(&f.current_1x_a, "", 1.0),
        f.residual,
        f.change,
    )
}

/// The critical speeds a run reached, each with its whirl and whether it was passed.
fn crossing_line(s: &Summary) -> String {
    let from = match s.critical_speeds_from {
        CriticalSource::ClosedLoop => "closed-loop 1× crossings of the loop as built",
        CriticalSource::RotorOnly => "rotor-only 1× crossings",
        CriticalSource::NotSearched => {
            return "     critical speeds: not judged (PID + LQ is ideal: its crossings are the \
                    design model's, `ambrotor design`)\n"
                .into()
        }
    };
    let each: Vec<String> = (s.critical_speeds.iter())
        .map(|c| {
            let w = super::common::whirl_mark(c.whirl);
            let how = match (c.traversed, c.passed) {
                (_, true) => "passed",
                (true, false) => "not passed",
                (false, _) => "not reached",
            };
            format!("{:.1}{w} {how}", c.speed_hz)
        })
        .collect();
    if each.is_empty() {
        return String::new();
    }
    format!("     critical speeds ({from}): {}\n", each.join(", "))
}
