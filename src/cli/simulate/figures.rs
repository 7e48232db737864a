//! The files of `ambrotor simulate --out DIR`: the time histories as CSV, the 1× read-out
//! along a ramp as CSV, and the figures (run-up amplitude and orbits through the critical
//! speeds, lift-off, orbits at constant speed, backup-bearing orbits and contact forces,
//! currents against their limit, speed against time), rendered from the study's runs.

use ambrotor::input::BackupBearing;
use ambrotor::report::number::format_significant;
use ambrotor::report::{write_csv, Figure, Panel, Series, Style, BLACK_INDEX};
use ambrotor::sim::Simulation;
use ambrotor::study::steady::SteadyOneX;
use ambrotor::study::{envelope, ControllerRun, SimulationStudy};
use anyhow::Result;
use std::path::{Path, PathBuf};

use super::Which;

type Runs = [ControllerRun];

/// Every file of `--out DIR` for the simulation `s` of scenario `which`; the CSV histories keep
/// every `every`-th sample.
pub fn outputs(
    s: &SimulationStudy,
    dir: &Path,
    which: Which,
    every: usize,
) -> Result<Vec<PathBuf>> {
    let (sim, runs) = (&s.simulation, s.runs.0.as_slice());
    let mut files = one_x_csv(sim, runs, dir)?;
    files.extend(histories(sim, runs, dir, every)?);
    match which {
        Which::Runup => files.extend(runup_figures(sim, runs, dir)?),
        Which::Levitation => files.extend(levitation_figure(sim, runs, s.options.offset, dir)?),
        Which::Unbalance => files.extend(unbalance_figure(sim, runs, dir)?),
        Which::Drop => {}
    }
    if !sim.rotor.backups.is_empty() {
        let traces: Vec<ContactTrace> = runs
            .iter()
            .map(|run| ContactTrace {
                label: run.kind().name().to_uppercase(),
                time_s: &run.result.history.time_s,
                backup_m: &run.result.history.backup_m,
                contact_n: &run.result.history.contact_n,
            })
            .collect();
        let stems = ("backup_orbits", "contact_force");
        files.extend(contact_figures(&sim.rotor.backups, &traces, dir, stems)?);
    }
    files.extend(currents_figure(sim, runs, dir)?);
    if let Some(r) = runs.first().map(|run| &run.result) {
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

/// `one_x_<controller>.csv` of each run along a ramp: the 1× read-out against speed.
fn one_x_csv(sim: &Simulation, runs: &Runs, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for run in runs {
        let Some(w) = &run.one_x else { continue };
        let mut headers = vec!["speed_hz".to_string(), "residual".to_string()];
        let mut cols = vec![
            w.iter().map(|x| x.speed_hz).collect::<Vec<_>>(),
            w.iter().map(|x| x.residual).collect(),
        ];
        let mut add = |name: String, f: &dyn Fn(&SteadyOneX) -> f64| {
            headers.push(name);
            cols.push(w.iter().map(f).collect());
        };
        for (a, amb) in sim.ambs.iter().enumerate() {
            add(format!("current_1x_a_{amb}"), &|x| x.current_1x_a[a]);
            add(format!("force_1x_n_{amb}"), &|x| x.force_1x_n[a]);
        }
        for (s, sensor) in sim.sensors.iter().enumerate() {
            add(format!("orbit_1x_m_{sensor}"), &|x| x.orbit_1x_m[s]);
        }
        let p = dir.join(format!("one_x_{}.csv", run.kind().name()));
        let h: Vec<&str> = headers.iter().map(String::as_str).collect();
        write_csv(&p, &h, &cols)?;
        files.push(p);
    }
    Ok(files)
}

/// `history_<controller>.csv`: every `every`-th sample of each run.
fn histories(sim: &Simulation, runs: &Runs, dir: &Path, every: usize) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for run in runs {
        let (kind, r) = (run.kind(), &run.result);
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
        for (i, run) in runs.iter().enumerate() {
            let (kind, r) = (run.kind(), &run.result);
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
        for (i, run) in runs.iter().enumerate() {
            let (kind, r) = (run.kind(), &run.result);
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

/// The axes along which the start offset `(x, y)` lies (index, name, offset in m): the nonzero
/// components, both when the rotor starts centred.
fn offset_axes(offset: (f64, f64)) -> Vec<(usize, &'static str, f64)> {
    let both = [(0, "x", offset.0), (1, "y", offset.1)];
    let along: Vec<_> = both.iter().copied().filter(|a| a.2 != 0.0).collect();
    if along.is_empty() {
        both.to_vec()
    } else {
        along
    }
}

/// The lift-off from the start offset `offset` (m): displacement at the sensors against time,
/// along each axis the offset has a component on (a horizontal rotor starts at the bottom, −y;
/// a vertical one leaning along x).
fn levitation_figure(
    sim: &Simulation,
    runs: &Runs,
    offset: (f64, f64),
    dir: &Path,
) -> Result<[PathBuf; 2]> {
    let clearance = sim
        .rotor
        .backups
        .iter()
        .map(|b| b.clearance)
        .reduce(f64::min);
    let axes = offset_axes(offset);
    let start: Vec<String> = axes
        .iter()
        .map(|(_, dn, v)| format!("{dn} = {} mm", format_significant(v * 1e3, 3)))
        .collect();
    let mut fig = Figure::new(format!(
        "lift-off: displacement at the sensors along the start offset ({})",
        start.join(", ")
    ));
    for (s, name) in sim.sensors.iter().enumerate() {
        for &(d, dn, _) in &axes {
            let mut panel = Panel::new("Time [s]", format!("{dn} at {name} [m]"));
            for (i, run) in runs.iter().enumerate() {
                let (kind, h) = (run.kind(), &run.result.history);
                let x = h.sensor_m[2 * s + d].clone();
                let label = kind.name().to_uppercase();
                panel = panel.series(Series::new(label, h.time_s.clone(), x).color(i));
            }
            if let Some(c) = clearance {
                // A run that ran away leaves the plot: the clearance bounds what matters.
                panel = panel.y_range(-2.0 * c, 2.0 * c);
            }
            fig = fig.panel(panel);
        }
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
        for (i, run) in runs.iter().enumerate() {
            let (kind, r) = (run.kind(), &run.result);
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
    for run in runs {
        let (kind, r) = (run.kind(), &run.result);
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
fn contact_figures(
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
