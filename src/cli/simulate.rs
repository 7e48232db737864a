//! `ambrotor simulate ROTOR.toml levitation|unbalance|runup|drop`: the nonlinear rotor on its
//! nonlinear AMBs under the digital controller, in the time domain (`ambrotor::sim`). JSON per
//! controller (touchdowns with their whirl, contact forces, friction energy, largest
//! displacement and current, saturation, current beyond the bias, peaks through the critical
//! speeds, critical speeds passed, the verdict in words); with `--out DIR` the run-up diagram,
//! orbits, the orbits in the backup clearance and the contact forces, currents against their
//! limit, speed against time, and CSV time histories.

use super::common::{load, wrote, Output};
use ambrotor::input::{BackupBearing, RotorSpec};
use ambrotor::report::{write_csv, Figure, Panel, Series, Style, BLACK_INDEX};
use ambrotor::sim::{ControllerKind, RunOptions, RunResult, Scenario, SignalChain, Simulation};
use ambrotor::study::envelope;
use anyhow::{bail, Result};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    let (spec, model) = load(&args.rotor)?;
    let scenario = scenario(args)?;
    let mut chain = SignalChain::from_spec(&spec)?;
    if let Some(f) = args.sample_rate {
        chain = chain.with_sample_rate(f);
    }
    let mut sim =
        Simulation::for_controllers(&spec, &model, chain.clone(), &kinds(args.controller))?;
    let default_unbalance = if scenario == Scenario::Levitation {
        None
    } else {
        sim.with_default_unbalance(&spec, &model)?
    };
    if let Some(n) = &default_unbalance {
        super::common::note(&format!("note: {n}"));
    }
    let opt = options(&sim, scenario, args)?;
    let mut doc = serde_json::Map::new();
    doc.insert("default_unbalance".into(), json!(default_unbalance));
    let mut runs = Vec::new();
    for kind in kinds(args.controller) {
        let (v, r) = run_one(&mut sim, &spec, kind, &opt, args)?;
        doc.insert(kind.name().into(), v);
        doc.insert("steps".into(), json!(r.steps));
        doc.insert("inner_step_s".into(), json!(r.inner_step_s));
        doc.insert("substeps".into(), json!(r.substeps));
        doc.insert("substeps_contact".into(), json!(r.substeps_contact));
        runs.push((kind, r));
    }
    doc.insert("sample_rate_hz".into(), json!(chain.sample_rate_hz));
    doc.insert("chain".into(), serde_json::to_value(&chain)?);
    doc.insert("duration_s".into(), json!(opt.duration_s));
    doc.insert(
        "critical_speeds_hz".into(),
        json!(sim.design.critical_speeds_hz),
    );
    doc.insert("sensors".into(), json!(sim.sensors));
    doc.insert("ambs".into(), json!(sim.ambs));
    doc.insert("fastest_free_motion_hz".into(), json!(sim.fastest_hz.0));
    doc.insert("fastest_contact_motion_hz".into(), json!(sim.fastest_hz.1));
    let doc = serde_json::Value::Object(doc);
    let t = text(args, &spec.name, (&sim, &opt), &runs, &doc);
    args.output.print("simulate", &doc, &t)?;
    if let Some(dir) = args.output.dir()? {
        let files = outputs(&sim, &runs, dir, args.scenario, args.decimate.max(1))?;
        wrote(&files);
    }
    Ok(())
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

/// The scenario's run options with the flags' duration and substeps.
fn options(sim: &Simulation, scenario: Scenario, args: &Args) -> Result<RunOptions> {
    let mut opt: RunOptions = sim.options(scenario);
    if let Some(d) = args.duration {
        opt.duration_s = d;
    }
    opt.record_every = 1;
    if let Some(n) = args.substeps {
        if n == 0 {
            bail!("--substeps must be at least 1");
        }
        opt.substeps = Some(n);
    }
    Ok(opt)
}

/// One controller's run, its summary as JSON (with the wall time and the 1× outputs).
fn run_one(
    sim: &mut Simulation,
    spec: &RotorSpec,
    kind: ControllerKind,
    opt: &RunOptions,
    args: &Args,
) -> Result<(serde_json::Value, RunResult)> {
    let mut ctrl = sim.controller(kind)?;
    if args.rejection {
        ctrl = super::rejection::with_rejection(sim, spec, ctrl)?;
    }
    let bar = indicatif::ProgressBar::new(1);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{:<4} {{bar:40}} {{pos}}/{{len}} samples {{elapsed}}",
            kind.name()
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let r = sim.run(&mut ctrl, opt, |k, n| {
        bar.set_length(n as u64);
        bar.set_position(k as u64);
    })?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let s = sim.summary(kind, opt, &r);
    let mut v = serde_json::to_value(&s)?;
    v["wall_time_s"] = json!(wall);
    super::rejection::one_x_outputs(sim, spec, opt, &r, &mut v, args.output.dir()?)?;
    Ok((v, r))
}

/// The table of the runs (from their JSON summaries).
fn text(
    args: &Args,
    rotor: &str,
    (sim, opt): (&Simulation, &RunOptions),
    runs: &Runs,
    doc: &serde_json::Value,
) -> String {
    let mut t = format!(
        "{} of {}: {} samples at {} Hz ({} RK4 steps of {:.2e} s each), {:.3} s\n",
        match args.scenario {
            Which::Levitation => "levitation",
            Which::Unbalance => "unbalance response",
            Which::Runup => "run-up",
            Which::Drop => "drop (power loss) and coast-down",
        },
        rotor,
        runs.first().map_or(0, |r| r.1.steps),
        // A simulation is made only on a sampled chain (its design refuses the analog loop).
        sim.chain.sample_rate_hz.unwrap_or(f64::NAN),
        runs.first().map_or(0, |r| r.1.substeps),
        runs.first().map_or(0.0, |r| r.1.inner_step_s),
        opt.duration_s
    );
    t += &format!(
        "critical speeds: {:.1?} Hz\n",
        sim.design.critical_speeds_hz
    );
    for (kind, _) in runs {
        t += &run_lines(sim, kind, &doc[kind.name()]);
    }
    t
}

/// The lines of one run in the table, from its JSON summary `s`.
fn run_lines(sim: &Simulation, kind: &ControllerKind, s: &serde_json::Value) -> String {
    let mut t = String::new();
    t += &format!(
    "{:<4} touchdown {:<5} saturated {:<5} max displacement {:.3e} m, max current {:.3} A, passed {} Hz, wall {:.2} s\n",
    kind.name(),
    s["touchdown"],
    s["current_saturated"],
    s["max_displacement_m"].as_array().map_or(0.0, |a| a.iter().filter_map(|v| v.as_f64()).fold(0.0, f64::max)),
    s["max_current_a"].as_array().map_or(0.0, |a| a.iter().filter_map(|v| v.as_f64()).fold(0.0, f64::max)),
    s["passed_critical_speeds_hz"],
    s["wall_time_s"].as_f64().unwrap_or(0.0),
);
    if let Some(t_d) = s["diverged_at_s"].as_f64() {
        t += &format!("     the motion ran away at t = {t_d:.4} s: run stopped there\n");
    } else if let Some(f) = s["ran_away_at_hz"].as_f64() {
        t += &format!(
        "     the rotor left the AMB air gap ({:.3e} m) at {f:.1} Hz: no critical speed above is passed, and the displacements beyond are not physical\n",
        sim.air_gap_m()
    );
    }
    if let Some(v) = s["verdict"].as_str() {
        t += &format!("     {v}\n");
    }
    t += &super::rejection::steady_line(s).unwrap_or_default();
    if let Some(d) = s.get("drop").filter(|d| !d.is_null()) {
        t += &format!(
        "     drop at {:.1} Hz: contact after {} s, peak contact force {} N, whirl {} at {} Hz (rolling without slip: {} Hz), friction energy {:.2} J, {:.1} Hz at the end\n",
        d["speed_hz"].as_f64().unwrap_or(f64::NAN),
        d["time_to_contact_s"],
        d["peak_contact_force_n"],
        d["whirl"],
        d["whirl_frequency_hz"],
        d["rolling_whirl_hz"],
        d["friction_energy_j"].as_f64().unwrap_or(f64::NAN),
        d["end_speed_hz"].as_f64().unwrap_or(f64::NAN),
    );
    }
    if let Some(l) = s.get("levitation").filter(|l| !l.is_null()) {
        // A rotor that never rose has no rise time (NaN in the run, null in the JSON).
        let rise = l["rise_time_s"].as_f64().filter(|r| r.is_finite()).map_or(
            "none (the rotor did not rise from 10 % to 90 % of its travel)".into(),
            |r| format!("{r:.4} s"),
        );
        t += &format!(
            "     rise time {rise}, overshoot {:.1} %, peak current {:.3} A\n",
            l["overshoot_percent"].as_f64().unwrap_or(f64::NAN),
            l["peak_current_a"].as_f64().unwrap_or(f64::NAN)
        );
    }
    t
}

type Runs = [(ControllerKind, RunResult)];

fn outputs(
    sim: &Simulation,
    runs: &Runs,
    dir: &Path,
    which: Which,
    every: usize,
) -> Result<Vec<PathBuf>> {
    let mut files = histories(sim, runs, dir, every)?;
    match which {
        Which::Runup => files.extend(runup_figures(sim, runs, dir)?),
        Which::Levitation => files.extend(levitation_figure(sim, runs, dir)?),
        Which::Unbalance => files.extend(unbalance_figure(sim, runs, dir)?),
        Which::Drop => {}
    }
    if !sim.rotor.backups.is_empty() {
        let traces: Vec<ContactTrace> = runs
            .iter()
            .map(|(kind, r)| ContactTrace {
                label: kind.name().to_uppercase(),
                time_s: &r.history.time_s,
                backup_m: &r.history.backup_m,
                contact_n: &r.history.contact_n,
            })
            .collect();
        let stems = ("backup_orbits", "contact_force");
        files.extend(contact_figures(&sim.rotor.backups, &traces, dir, stems)?);
    }
    files.extend(currents_figure(sim, runs, dir)?);
    if let Some((_, r)) = runs.first() {
        let h = &r.history.decimated(10);
        let fig = Figure::new("speed").panel(
            Panel::new("Time [s]", "Speed [Hz]")
                .series(Series::new("speed", h.time_s.clone(), h.speed_hz.clone()))
                .legend(false),
        );
        files.extend(fig.save(&dir.join("speed"))?);
    }
    Ok(files)
}

/// `history_<controller>.csv`: every `every`-th sample of each run.
fn histories(sim: &Simulation, runs: &Runs, dir: &Path, every: usize) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for (kind, r) in runs {
        let h = r.history.decimated(every);
        let mut headers = vec!["time_s".to_string(), "speed_hz".to_string()];
        let mut cols = vec![h.time_s.clone(), h.speed_hz.clone()];
        for (s, name) in sim.sensors.iter().enumerate() {
            for (d, dn) in ["x", "y"].iter().enumerate() {
                headers.push(format!("{name}_{dn}_m"));
                cols.push(h.sensor_m[2 * s + d].clone());
            }
        }
        for (a, name) in sim.ambs.iter().enumerate() {
            for (d, dn) in ["x", "y"].iter().enumerate() {
                headers.push(format!("i_{name}_{dn}_a"));
                cols.push(h.current_a[2 * a + d].clone());
            }
        }
        for (b, bb) in sim.rotor.backups.iter().enumerate() {
            headers.push(format!("contact_{}_n", bb.name));
            cols.push(h.contact_n[b].clone());
            for (d, dn) in ["x", "y"].iter().enumerate() {
                headers.push(format!("{}_{dn}_m", bb.name));
                cols.push(h.backup_m[2 * b + d].clone());
            }
        }
        let p = dir.join(format!("history_{}.csv", kind.name()));
        let hr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
        write_csv(&p, &hr, &cols)?;
        files.push(p);
    }
    Ok(files)
}

/// The run-up's amplitude envelopes and its orbits through the critical speeds.
fn runup_figures(sim: &Simulation, runs: &Runs, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let crit = &sim.design.critical_speeds_hz;
    let mut fig = Figure::new(format!(
        "run-up: radial amplitude at the sensors, {} Hz control",
        sim.chain.dsp_rate_hz()?
    ));
    for (s, name) in sim.sensors.iter().enumerate() {
        // Log scale: a run that ran away and one that stayed within microns, side by side.
        let mut panel = Panel::new("Speed [Hz]", format!("amplitude at {name} [m]")).log_y();
        let mut top = 0.0f64;
        for (i, (kind, r)) in runs.iter().enumerate() {
            let (x, mut env) = envelope(&r.speed_hz, &r.amplitude_m, 1.0);
            let y = env.swap_remove(s);
            top = x.iter().copied().fold(top, f64::max);
            panel = panel.series(Series::new(kind.name().to_uppercase(), x, y).color(i));
        }
        if let Some(c) = sim
            .rotor
            .backups
            .iter()
            .map(|b| b.clearance)
            .reduce(f64::min)
        {
            panel = panel.series(
                Series::new("backup clearance", vec![0.0, top], vec![c, c])
                    .style(Style::Dashed)
                    .color(BLACK_INDEX),
            );
        }
        for c in crit {
            panel = panel.vline(*c, format!("{c:.0} Hz"));
        }
        fig = fig.panel(panel);
    }
    files.extend(fig.save(&dir.join("runup_amplitude"))?);
    let mut fig = Figure::new(format!(
        "orbits at {} through the critical speeds (±1 Hz)",
        sim.sensors[0]
    ));
    fig = fig.columns(crit.len().clamp(1, 3));
    for c in crit {
        let mut panel = Panel::new("x [m]", "y [m]").equal_scale();
        for (i, (kind, r)) in runs.iter().enumerate() {
            let h = &r.history;
            let sel: Vec<usize> = (0..h.len())
                .filter(|&k| (h.speed_hz[k] - c).abs() <= 1.0)
                .collect();
            let x = sel.iter().map(|&k| h.sensor_m[0][k]).collect();
            let y = sel.iter().map(|&k| h.sensor_m[1][k]).collect();
            panel = panel.series(
                Series::new(format!("{} at {c:.0} Hz", kind.name().to_uppercase()), x, y).color(i),
            );
        }
        fig = fig.panel(panel);
    }
    if !crit.is_empty() {
        files.extend(fig.square_cells().save(&dir.join("runup_orbits"))?);
    }
    Ok(files)
}

/// The lift-off: displacement at the sensors against time.
fn levitation_figure(sim: &Simulation, runs: &Runs, dir: &Path) -> Result<[PathBuf; 2]> {
    let clearance = sim
        .rotor
        .backups
        .iter()
        .map(|b| b.clearance)
        .reduce(f64::min);
    let mut fig = Figure::new("lift-off: displacement at the sensors along the start offset");
    for (s, name) in sim.sensors.iter().enumerate() {
        let mut panel = Panel::new("Time [s]", format!("x at {name} [m]"));
        for (i, (kind, r)) in runs.iter().enumerate() {
            let h = &r.history;
            let x = h.sensor_m[2 * s].clone();
            panel =
                panel.series(Series::new(kind.name().to_uppercase(), h.time_s.clone(), x).color(i));
        }
        if let Some(c) = clearance {
            // A run that ran away leaves the plot: the clearance bounds what matters.
            panel = panel.y_range(-2.0 * c, 2.0 * c);
        }
        fig = fig.panel(panel);
    }
    Ok(fig.save(&dir.join("levitation"))?)
}

/// The orbits at the sensors over the last 0.1 s of a constant-speed run.
fn unbalance_figure(sim: &Simulation, runs: &Runs, dir: &Path) -> Result<[PathBuf; 2]> {
    let mut fig =
        Figure::new("orbits at the sensors (last 0.1 s)").columns(sim.sensors.len().clamp(1, 3));
    for (s, name) in sim.sensors.iter().enumerate() {
        let mut panel =
            Panel::new(format!("x at {name} [m]"), format!("y at {name} [m]")).equal_scale();
        for (i, (kind, r)) in runs.iter().enumerate() {
            let h = &r.history;
            let t_end = h.time_s.last().copied().unwrap_or(0.0);
            let sel: Vec<usize> = (0..h.len())
                .filter(|&k| h.time_s[k] >= t_end - 0.1)
                .collect();
            let x = sel.iter().map(|&k| h.sensor_m[2 * s][k]).collect();
            let y = sel.iter().map(|&k| h.sensor_m[2 * s + 1][k]).collect();
            panel = panel.series(Series::new(kind.name().to_uppercase(), x, y).color(i));
        }
        fig = fig.panel(panel);
    }
    Ok(fig.square_cells().save(&dir.join("unbalance_orbits"))?)
}

/// The current commands of every run against the amplifier's limit.
fn currents_figure(sim: &Simulation, runs: &Runs, dir: &Path) -> Result<[PathBuf; 2]> {
    let mut fig = Figure::new("current commands against the amplifier limit");
    for (kind, r) in runs {
        let h = &r.history.decimated(10);
        let mut panel = Panel::new(
            "Time [s]",
            format!("{} current [A]", kind.name().to_uppercase()),
        );
        for (a, name) in sim.ambs.iter().enumerate() {
            for (d, dn) in ["x", "y"].iter().enumerate() {
                let y = h.current_a[2 * a + d].clone();
                panel = panel.series(
                    Series::new(format!("{name} {dn}"), h.time_s.clone(), y).color(2 * a + d),
                );
            }
        }
        if let Some(l) = sim.rotor.actuators.first().and_then(|a| a.current_limit) {
            let t = vec![0.0, h.time_s.last().copied().unwrap_or(0.0)];
            panel = panel
                .series(
                    Series::new("limit", t.clone(), vec![l, l])
                        .style(Style::Dashed)
                        .color(BLACK_INDEX),
                )
                .series(
                    Series::new("", t, vec![-l, -l])
                        .style(Style::Dashed)
                        .color(BLACK_INDEX),
                );
        }
        fig = fig.panel(panel);
    }
    Ok(fig.save(&dir.join("currents"))?)
}

/// One run's backup-station history for the contact figures: a label, the times (s), per
/// bearing x then y (m) and per bearing the normal contact force (N).
pub(crate) struct ContactTrace<'a> {
    pub label: String,
    pub time_s: &'a [f64],
    pub backup_m: &'a [Vec<f64>],
    pub contact_n: &'a [Vec<f64>],
}

/// The orbit of every backup station inside its clearance circle (`DIR/{orbits}.svg/.png`) and
/// the contact forces against time (`DIR/{forces}.svg/.png`), one series per trace.
pub(crate) fn contact_figures(
    backups: &[BackupBearing],
    traces: &[ContactTrace],
    dir: &Path,
    (orbits, forces): (&str, &str),
) -> Result<Vec<PathBuf>> {
    let [o, f] = contact_figure_pair(backups, traces);
    let mut files = Vec::new();
    files.extend(o.save(&dir.join(orbits))?);
    files.extend(f.save(&dir.join(forces))?);
    Ok(files)
}

/// The two figures of [`contact_figures`]: the orbits in their clearance circles and the
/// contact forces against time.
pub(crate) fn contact_figure_pair(
    backups: &[BackupBearing],
    traces: &[ContactTrace],
) -> [Figure; 2] {
    let mut fig = Figure::new("orbits of the backup stations in their clearance")
        .columns(backups.len().clamp(1, 3));
    for (b, bb) in backups.iter().enumerate() {
        let c = bb.clearance;
        let (cx, cy): (Vec<f64>, Vec<f64>) = (0..=360)
            .map(|k| {
                let a = (k as f64).to_radians();
                (c * a.cos(), c * a.sin())
            })
            .unzip();
        let mut panel = Panel::new(
            format!("x at {} [m]", bb.name),
            format!("y at {} [m]", bb.name),
        )
        .x_range(-1.3 * c, 1.3 * c)
        .y_range(-1.3 * c, 1.3 * c)
        .equal_scale();
        for (i, t) in traces.iter().enumerate() {
            panel = panel.series(
                Series::new(
                    t.label.clone(),
                    t.backup_m[2 * b].clone(),
                    t.backup_m[2 * b + 1].clone(),
                )
                .color(i),
            );
        }
        panel = panel.series(
            Series::new("clearance", cx, cy)
                .style(Style::Dashed)
                .color(BLACK_INDEX),
        );
        fig = fig.panel(panel);
    }
    let orbit_figure = fig.square_cells();
    let mut fig = Figure::new("contact force on the backup bearings");
    for t in traces {
        let mut panel = Panel::new("Time [s]", format!("{} contact force [N]", t.label));
        for (b, bb) in backups.iter().enumerate() {
            panel = panel.series(
                Series::new(bb.name.clone(), t.time_s.to_vec(), t.contact_n[b].clone()).color(b),
            );
        }
        fig = fig.panel(panel);
    }
    [orbit_figure, fig]
}
