//! `ambrotor design ROTOR.toml`: PID levitation and filtered LQ vibration control (paper §5-6):
//! gains, closed-loop rigid modes, stability over the speed range, peak reductions at the
//! critical speeds, sensitivity zones; `--out DIR` adds the figures of the paper (Fig. 4-6, 8,
//! 10-12) and the data.

use super::args::float_cells;
use super::common::{rows, spinner, wrote, Output};
mod acceptance;
pub mod equivalent;
mod speeds;
pub(crate) mod stability;
mod verdicts;
use verdicts::verdicts_text;
pub use verdicts::{unstable_as_built, zone_words};

use acceptance::acceptance_table;
use ambrotor::closedloop::analysis::log_grid;
use ambrotor::closedloop::{Design, LoopController, ResponseKind, SpeedPoint};
use ambrotor::control::LoopAsBuilt;
use ambrotor::report::{figures, format_table, write_csv, Cell, Figure, Style};
use ambrotor::study::stability::design_speeds_for;
use ambrotor::study::{ControllerBode, DesignSummary, EquivalentSets, Study};
use anyhow::Result;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]], [[sensor]] and optionally [controller] tables.
    pub rotor: PathBuf,
    /// Speed range of the closed-loop analysis START:STOP:COUNT, Hz [default: 0 to the larger of
    /// 400 Hz and 1.2 × `[operating] max_speed_hz`, every 10 Hz: 0:400:41 below 333 Hz]
    #[arg(long)]
    pub speeds: Option<String>,
    #[command(flatten)]
    pub as_built: LoopArg,
    #[command(flatten)]
    pub output: Output,
}

/// `--analog`: which loop the analyses are made on.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct LoopArg {
    /// Analyse the analog loop (no sampling) instead of the loop as built: the DSP at the rotor
    /// file's `[controller.chain] sample_rate_hz`, else at the default rate.
    #[arg(long)]
    pub analog: bool,
}

/// The study of a rotor file on the loop as built (or the analog loop with `analog`), its
/// warnings printed, and that loop.
pub fn study_as_built(path: &Path, analog: bool) -> Result<(Study, LoopAsBuilt)> {
    let s = Study::load_as_built(path, analog)?;
    let lab = s.loop_as_built().clone();
    for w in s.warnings() {
        super::common::note(&format!("warning: {}: {w}", path.display()));
    }
    Ok((s, lab))
}

pub fn run(args: &Args) -> Result<()> {
    let given = speeds::given(args.speeds.as_deref())?;
    let (study, lab) = study_as_built(&args.rotor, args.as_built.analog)?;
    let speeds = given.unwrap_or_else(|| design_speeds_for(&study.spec));
    show(&study, &speeds, &args.output, &lab)
}

/// The design of a study over `speeds` (Hz) on the loop `lab` (the study's): table or JSON,
/// and with `--out` the figures and data.
pub fn show(study: &Study, speeds: &[f64], output: &Output, lab: &LoopAsBuilt) -> Result<()> {
    let spec = &study.spec;
    let bar = spinner("control design");
    let d = study.design(speeds)?;
    bar.finish_and_clear();
    let doc = study.design_summary(speeds)?;
    let mut t = format!("control design of {}\n", spec.name);
    let loads = study.static_loads()?;
    for w in ambrotor::closedloop::gravity::words(&loads) {
        t += &format!("NOT A PROMISE: {w}\n");
    }
    t += &format!("{}\n", lab.line());
    t += &speeds::line(spec, speeds);
    t += &gains_text(study, d, &doc);
    t += &verdicts_text(d, &doc, speeds, spec);
    t += &reductions_text(d);
    t += &lqg_lines(d);
    t += &sensitivity_text(d);
    t += &acceptance_table(d, &loads, spec.operating.is_some());
    let eq = study.equivalent_bearings(speeds)?;
    t += &equivalent::text(eq);
    for n in &d.analyses.notes {
        t += &format!("note: {n}\n");
    }
    let json = serde_json::to_value(study.design_document(speeds)?)?;
    output.print("design", &json, &t)?;
    if let Some(dir) = output.dir()? {
        wrote(&design_files(d, &spec.name, dir, eq)?);
    }
    Ok(())
}

/// The gains (tuned or given), the rigid modes at rest and the rotor's own critical speeds.
fn gains_text(study: &Study, d: &Design, doc: &DesignSummary) -> String {
    let spec = &study.spec;
    let mut t = String::new();
    if d.synthesis.gains.is_empty() {
        let kinds: Vec<String> = spec
            .ambs
            .iter()
            .map(|a| {
                let law = spec.controller.radial.for_amb(&a.name).law;
                format!("{} \"{}\"", a.name, kind_name(&law))
            })
            .collect();
        t += &format!(
            "controllers as given (no gain tuning): {}\n",
            kinds.join(", ")
        );
    } else {
        let grows: Vec<Vec<Cell>> = spec
            .ambs
            .iter()
            .zip(&d.synthesis.gains)
            .map(|(a, g)| vec![Cell::Text(a.name.clone()), Cell::Float(*g)])
            .collect();
        t += &format_table(
            &[
                "AMB",
                if d.synthesis.gains_tuned {
                    "PID gain [A/m] (tuned)"
                } else {
                    "PID gain [A/m]"
                },
            ],
            &grows,
        );
    }
    t += &match doc.rigid_targets_hz {
        Some(targets) => format!(
            "closed-loop rigid modes at rest: {:.2?} Hz (targets {targets:?})\n",
            d.analyses.rigid_modes_hz
        ),
        None => format!(
            "closed-loop rigid modes at rest: {:.2?} Hz (gains given, no tuning)\n",
            d.analyses.rigid_modes_hz
        ),
    };
    t += &format!(
        "speeds the LQ is designed for (1x crossings of the FE rotor's own Campbell; the machine's critical speeds are the closed-loop crossings below): {:.1?} Hz\n",
        d.synthesis.critical_speeds_hz
    );
    if !spec.bearings.is_empty() {
        t += &format!(
            "rotor-only critical speeds (Campbell of the FE model on its [[bearing]] supports): {:.1?} Hz\n",
            d.analyses.critical.rotor_only_hz
        );
    }
    t
}

/// The peak reductions at the critical speeds and the rigid-band change with LQ.
fn reductions_text(d: &Design) -> String {
    let rrows: Vec<Vec<Cell>> = d
        .analyses
        .reductions
        .iter()
        .map(|r| {
            float_cells(&[
                r.critical_speed_hz,
                r.mode_hz,
                r.pid_peak,
                r.lq_peak,
                r.lqg_peak,
                r.reduction_db,
                r.lqg_reduction_db,
            ])
            .collect()
        })
        .collect();
    let [pid, lq, lqg] = LoopController::ALL.map(|c| c.label_with(d.synthesis.law));
    let mut t = format_table(
        &[
            "critical speed [Hz]",
            "mode [Hz]",
            &format!("{pid} peak [m/N]"),
            &format!("{lq} peak [m/N]"),
            &format!("{lqg} peak [m/N]"),
            "LQ reduction [dB]",
            "LQG reduction [dB]",
        ],
        &rrows,
    );
    if d.analyses
        .responses
        .iter()
        .any(|r| r.pid_design_model.is_some())
    {
        t += &format!("{pid} and {lqg} on the loop as built (delay exact, a sampled loop by its fundamental harmonic); {lq} (full state measured) on the design model (delay by Pade, hold by T/2), its reduction against {pid} on that model\n");
    }
    t += &format!(
        "rigid-mode response with LQ (peak over {:.0}-{:.0} Hz vs {}): {}\n",
        d.synthesis.rigid_band_hz[0],
        d.synthesis.rigid_band_hz[1],
        d.synthesis.law,
        d.analyses
            .rigid_change_db
            .iter()
            .map(|(s, v)| format!("{v:+.1} dB at {s:.0} Hz"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    t
}

/// The input-side sensitivity table of the full-state LQ loop.
fn sensitivity_text(d: &Design) -> String {
    let axes: Vec<&str> = d.synthesis.axes.iter().map(|a| a.name.as_str()).collect();
    let mut t = String::new();
    t += "\ninput-side sensitivity of the full-state LQ loop (peak |S| at the path input U, over rest and the speeds the LQ is designed for)\n";
    let srows: Vec<Vec<Cell>> = axes
        .iter()
        .enumerate()
        .map(|(i, a)| {
            vec![
                Cell::Text(a.to_string()),
                Cell::Float(d.analyses.sensitivity_pid[i]),
                Cell::Float(d.analyses.sensitivity_lq[i]),
                Cell::Text(zone_words(
                    d.analyses.zones()[i],
                    unstable_as_built(d, LoopController::Lq),
                )),
            ]
        })
        .collect();
    let lq = LoopController::Lq.label_with(d.synthesis.law);
    t += &format_table(
        &["axis", d.synthesis.law, &lq, &format!("zone ({lq})")],
        &srows,
    );
    t
}

/// The figures and data files of `--out`.
fn design_files(d: &Design, rotor: &str, dir: &Path, eq: &EquivalentSets) -> Result<Vec<PathBuf>> {
    let mut files = figures(d, rotor, dir, eq)?;
    let [a, b, q, r] = &d.synthesis.lq_problem;
    let p = dir.join("lq_problem.json");
    ambrotor::report::atomic::write_atomic(
        &p,
        &serde_json::to_vec(&LqProblem {
            a: rows(a.as_ref()),
            b: rows(b.as_ref()),
            q: rows(q.as_ref()),
            r: rows(r.as_ref()),
        })?,
    )?;
    files.push(p);
    let p = dir.join("loop_at_rest.json");
    let parts = &d.analyses.acceptance.loop_at_rest;
    let file = LoopAtRest {
        chains: parts.chains(),
        controller: SystemRows::of(&parts.controller),
        description: LOOP_AT_REST,
        plant: SystemRows::of(&parts.plant),
    };
    ambrotor::report::atomic::write_atomic(&p, &serde_json::to_vec(&file)?)?;
    files.push(p);
    Ok(files)
}

/// The PID + LQG lines of the table: rigid-band change and the Kalman filter's noise model.
fn lqg_lines(d: &Design) -> String {
    let r = &d.synthesis.recovery;
    let e = &r.estimator;
    let mut t = format!(
        "rigid-mode response with LQG (same band): {}\n",
        d.analyses
            .lqg_rigid_change_db
            .iter()
            .map(|c| format!("{:+.1} dB at {:.0} Hz", c.change_db, c.critical_speed_hz))
            .collect::<Vec<_>>()
            .join(", ")
    );
    t += &format!(
        "LQG Kalman filter: force noise {} N, sensor noise {:e} m, loop-transfer recovery current {:.3e} A, degree of stability {:.1} 1/s{}\n",
        e.force_noise_n,
        e.sensor_noise_m,
        e.recovery_current_a,
        e.min_decay_per_s,
        match (&r.unmet, d.analyses.whole_rotor.as_ref().map(|w| w.lqg.stable)) {
            (None, Some(false)) => " (LQG targets met at every critical speed on the design model; the loop as built is UNSTABLE, see above)".to_string(),
            (None, _) => " (LQG targets met at every critical speed)".to_string(),
            (Some(why), _) => format!(" ({why})"),
        }
    );
    t
}

/// What `loop_at_rest.json` holds.
const LOOP_AT_REST: &str = "PID loop at rest: axis plant (AMB currents in, axis sensors out), block-diagonal controller e -> i with i = -K e, signal chain per axis; S = (I + P K)^-1 at the controller input";

/// The PID loop at rest as written to `loop_at_rest.json` (fields in the file's order).
#[derive(serde::Serialize)]
struct LoopAtRest {
    chains: Vec<ambrotor::input::ChainSpec>,
    controller: SystemRows,
    description: &'static str,
    plant: SystemRows,
}

/// A state-space system's matrices by rows and its signal names.
#[derive(serde::Serialize)]
struct SystemRows {
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    d: Vec<Vec<f64>>,
    inputs: Vec<String>,
    outputs: Vec<String>,
}

impl SystemRows {
    fn of(m: &ambrotor::statespace::StateSpace) -> Self {
        Self {
            a: rows(m.a()),
            b: rows(m.b()),
            c: rows(m.c()),
            d: rows(m.d()),
            inputs: m.inputs().to_vec(),
            outputs: m.outputs().to_vec(),
        }
    }
}

/// The LQ problem `(A, B, Q, R)` as written to `lq_problem.json`.
#[derive(serde::Serialize)]
#[serde(rename_all = "UPPERCASE")]
struct LqProblem {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    q: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
}

fn kind_name(law: &ambrotor::input::ControllerLaw) -> &'static str {
    use ambrotor::input::ControllerLaw as L;
    match law {
        L::LeadLag => "leadlag",
        L::Pid { .. } => "pid",
        L::Transfer { .. } => "transfer",
        L::StateSpace { .. } => "statespace",
    }
}

/// The closed-loop Campbell curves of one controller: its label, every `(speed, mode
/// frequency)` pair and the least damping at each speed.
pub(crate) fn controller_modes<'a>(
    label: &'a str,
    points: &[SpeedPoint],
) -> figures::ControllerModes<'a> {
    figures::ControllerModes {
        label,
        points: points.iter().flat_map(SpeedPoint::frequencies).collect(),
        smallest_damping: points.iter().map(SpeedPoint::smallest_damping).collect(),
    }
}

fn figures(d: &Design, rotor: &str, dir: &Path, eq: &EquivalentSets) -> Result<Vec<PathBuf>> {
    let mut w = Vec::new();
    if let Some(whole) = &d.analyses.whole_rotor {
        w.extend(stability::write(whole, rotor, dir)?);
    }
    for r in &d.analyses.responses {
        w.extend(response_files(r, d.synthesis.law, rotor, dir, eq)?);
    }
    for (stem, fig) in loop_figures(d, rotor)? {
        w.extend(fig.save(&dir.join(stem))?);
    }
    Ok(w)
}

/// The equivalent bearings' responses at `speed_hz`: (key, label, |x/f| in m/N).
fn springs_at(eq: &EquivalentSets, speed_hz: f64) -> Vec<(&'static str, String, &[f64])> {
    equivalent::labelled(eq)
        .into_iter()
        .filter_map(|(key, label, fit)| {
            Some((
                key,
                label,
                fit.response(speed_hz)?.magnitude_m_per_n.as_slice(),
            ))
        })
        .collect()
}

/// The figure of one response, with the equivalent bearings' curves at its speed.
pub(crate) fn response_figure(
    r: &ambrotor::closedloop::Response,
    law: &str,
    rotor: &str,
    eq: &EquivalentSets,
) -> Figure {
    let [pid, lq, lqg] = LoopController::ALL.map(|c| c.label_with(law));
    let lq = if r.pid_design_model.is_some() {
        format!("{lq} (design model)")
    } else {
        lq
    };
    let mut curves = vec![(pid.as_str(), r.pid.as_slice(), Style::Line)];
    if r.kind == ResponseKind::CriticalSpeed {
        curves.push((lq.as_str(), r.lq.as_slice(), Style::Line));
        curves.push((lqg.as_str(), r.lqg.as_slice(), Style::Dashed));
    }
    let extra = springs_at(eq, r.speed_hz);
    for (_, label, h) in &extra {
        curves.push((label.as_str(), h, Style::Dashed));
    }
    figures::frequency_response(
        &format!("{rotor}: response at {:.0} Hz spin", r.speed_hz),
        &format!("|{} / {}| [m/N]", r.output, r.input),
        &r.frequency_hz,
        &curves,
    )
}

/// The file stem of a response's figure and CSV.
pub(crate) fn response_stem(r: &ambrotor::closedloop::Response) -> String {
    format!("frf_{:.0}hz", r.speed_hz)
}

/// The figure and CSV of one response (`frf_<speed>hz`), with the equivalent bearings' curves
/// at its speed.
fn response_files(
    r: &ambrotor::closedloop::Response,
    law: &str,
    rotor: &str,
    dir: &Path,
    eq: &EquivalentSets,
) -> Result<Vec<PathBuf>> {
    let stem = response_stem(r);
    let mut w: Vec<PathBuf> = response_figure(r, law, rotor, eq)
        .save(&dir.join(&stem))?
        .into();
    let extra = springs_at(eq, r.speed_hz);
    let mut head = vec!["frequency_hz", "pid_m_per_n", "lq_m_per_n", "lqg_m_per_n"];
    let mut cols = vec![
        r.frequency_hz.clone(),
        r.pid.clone(),
        r.lq.clone(),
        r.lqg.clone(),
    ];
    if let Some(p) = &r.pid_design_model {
        head.push("pid_design_model_m_per_n");
        cols.push(p.clone());
    }
    let keys: Vec<String> = extra
        .iter()
        .map(|(key, _, _)| format!("springs_{key}_m_per_n"))
        .collect();
    for ((_, _, h), key) in extra.iter().zip(&keys) {
        head.push(key);
        cols.push(h.to_vec());
    }
    write_csv(&dir.join(format!("{stem}.csv")), &head, &cols)?;
    w.push(dir.join(format!("{stem}.csv")));
    Ok(w)
}

/// The closed-loop Campbell diagram, both sensitivities and the controller's Bode plot, by file
/// stem.
pub(crate) fn loop_figures(d: &Design, rotor: &str) -> Result<Vec<(&'static str, Figure)>> {
    let mut w = Vec::new();
    let speeds: Vec<f64> = d.analyses.campbell_pid.iter().map(|p| p.speed_hz).collect();
    let [pid, lq, _] = LoopController::ALL.map(|c| c.label_with(d.synthesis.law));
    let campbell = figures::ClosedLoopCampbell {
        speeds_hz: &speeds,
        controllers: vec![
            controller_modes(&pid, &d.analyses.campbell_pid),
            controller_modes(&lq, &d.analyses.campbell_lq),
        ],
        f_max_hz: 600.0,
    };
    w.push((
        "closed_loop_campbell",
        figures::closed_loop_campbell(&format!("{rotor}: closed-loop Campbell diagram"), &campbell),
    ));
    let curves: Vec<(String, Vec<f64>)> = d
        .synthesis
        .axes
        .iter()
        .map(|a| a.name.clone())
        .zip(d.analyses.sensitivity_curves.iter().cloned())
        .collect();
    w.push((
        "sensitivity",
        figures::sensitivity(
            &format!("{rotor}: sensitivity of the input-side PID + LQ loop"),
            "|S| (PID + LQ, at rest)",
            &d.analyses.sensitivity_hz,
            &curves,
        ),
    ));
    let curves: Vec<(String, Vec<f64>)> = d
        .synthesis
        .axes
        .iter()
        .map(|a| a.name.clone())
        .zip(
            d.analyses
                .acceptance
                .pid_sensitivity_at_rest
                .iter()
                .cloned(),
        )
        .collect();
    w.push((
        "sensitivity_controller_input",
        figures::sensitivity(
            &format!("{rotor}: sensitivity at the controller input (ISO 14839-3)"),
            "|S| (PID with its signal chain, at rest)",
            &d.analyses.acceptance.sensitivity_hz,
            &curves,
        ),
    ));
    w.push(("controller_bode", controller_bode(d, rotor)?));
    Ok(w)
}

/// The Bode plot of the first axis's controller ([`ControllerBode`]).
fn controller_bode(d: &Design, rotor: &str) -> Result<Figure> {
    let b = ControllerBode::of(&d.synthesis, log_grid(0.1, 10_000.0, 600))?;
    let how = if b.as_given {
        "as given"
    } else {
        "filter and eq. 27"
    };
    Ok(figures::bode(
        &format!("{rotor}: controller of {} ({how})", b.axis),
        "gain [dB A/m]",
        &b.hz,
        &b.response,
    ))
}
