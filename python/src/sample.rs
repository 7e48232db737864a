//! One sample of a Monte Carlo study: a rotor file's text with overrides applied
//! ([`crate::overrides`]), validated, and the asked analyses run on it, each figure a scalar
//! keyed as the study's table names its column (`stable_pid`, `s_max_lqg`, ...).
//!
//! - `stability`: the analog design model's closed-loop Campbell per controller over the speeds
//!   (not the verdict on the loop as built, which is `design --json`'s `unstable_speeds_hz`:
//!   `stable_*`: every eigenvalue of the loop in the left half-plane at every speed;
//!   `max_real_*`, 1/s; `min_damping_*`; `first_unstable_hz_*`). For the PID alone this is the
//!   design's first stage ([`Designer::new`], the gains tuned or given) and its loop per speed,
//!   without the LQ weight search and Kalman filter the full design adds: the same numbers as
//!   the full design's `campbell_pid`.
//! - `sensitivity`: ISO 14839-3 at the controller input, the worst of rest and the
//!   speeds the LQ is designed for (a loop unstable at a speed of the grid has no zone and fails `zone_ab_*`) (`s_max_*`, `iso_zone_*`, `zone_ab_*`: zone A or B, `gain_margin_db_*`,
//!   `phase_margin_deg_*`: the smallest over the axes) for PID and PID + LQG; for PID + LQ
//!   (ideal, full state measured: no controller input) the design's input-side peak
//!   (`s_max_lq`, `iso_zone_lq`, `zone_ab_lq`).
//! - `api617`: the unbalance response peaks per controller (`af_max_*`: the largest
//!   amplification factor; `api617_amplitude_m_*`: the largest peak amplitude;
//!   `api617_pass_*`: every peak's separation margin met and the loop stable, None without
//!   `[operating]`).
//! - `runup`: the nonlinear run-up per controller (`runup_peak_m_*`, `runup_peak_current_a_*`,
//!   `touchdown_*`, `current_saturated_*`, `runup_passed_criticals_*`, `ran_away_*`: the rotor
//!   left the AMB air gap, at `ran_away_at_hz_*`), at
//!   the file's sample rate; a file without `[[unbalance]]` runs with the CLI's default (ISO
//!   21940-11 G 2.5 at the heaviest disk, `runup_default_unbalance`).
//!
//! Anything but the PID alone's stability needs the full design (PID, LQ and LQG together); a
//! sample computes it only then (a PID run-up with the PID's stability designs no LQ or Kalman
//! filter), on the sample's [`Study`].

use crate::errors::{design_error, file_error, input_error, lib_error, study_error};
use crate::overrides::{apply, Scalar};
use ambrotor::closedloop::analysis::closed_loop_modes;
use ambrotor::closedloop::{ControllerVerdict, Design, Designer, SpeedPoint, UnbalancePeak};
use ambrotor::control::ControllerKind;
use ambrotor::standards::Zone;
use ambrotor::study::Study;
use pyo3::PyResult;

/// A figure of a sample: a cell of the study's table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Float(f64),
    Int(i64),
    Bool(bool),
    Str(String),
    None,
}

impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Cell {
        v.map_or(Cell::None, Cell::Float)
    }
}

/// The analyses and controllers a sample runs.
pub struct Request {
    pub analyses: Vec<String>,
    pub controllers: Vec<ControllerKind>,
    pub speeds_hz: Vec<f64>,
}

pub type Row = Vec<(String, Cell)>;

const ANALYSES: [&str; 4] = ["stability", "sensitivity", "api617", "runup"];

impl Request {
    pub fn check(&self) -> Result<(), String> {
        for a in &self.analyses {
            if !ANALYSES.contains(&a.as_str()) {
                return Err(format!("unknown analysis {a:?} ({})", ANALYSES.join(", ")));
            }
        }
        if self.speeds_hz.is_empty() || self.speeds_hz.iter().any(|s| !(s.is_finite() && *s >= 0.0))
        {
            return Err("speeds_hz: at least one speed, each finite and ≥ 0 Hz".into());
        }
        Ok(())
    }

    fn has(&self, analysis: &str) -> bool {
        self.analyses.iter().any(|a| a == analysis)
    }

    /// The full design is needed: for the sensitivity and API 617 verdicts, and for the
    /// stability of PID + LQ or PID + LQG (the PID alone's is the design's first stage).
    fn needs_full_design(&self) -> bool {
        self.has("sensitivity")
            || self.has("api617")
            || (self.has("stability") && self.controllers.iter().any(|&c| c != ControllerKind::Pid))
    }
}

/// Applies the overrides, validates the rotor and runs the request on it.
pub fn run(text: &str, file: &str, overrides: &[(String, Scalar)], req: &Request) -> PyResult<Row> {
    let text = apply(text, file, overrides).map_err(|e| input_error(e, "Override"))?;
    let spec = ambrotor::control::parse_rotor(&text, file).map_err(file_error)?;
    let study = Study::as_built(spec, false);
    let mut row = Row::new();
    if req.needs_full_design() {
        let d = study.design(&req.speeds_hz).map_err(study_error)?;
        design_figures(&mut row, d, req);
    } else if req.has("stability") {
        let points = pid_campbell(&study, &req.speeds_hz)?;
        stability(&mut row, "pid", &points);
    }
    if req.has("runup") {
        let runs = crate::simulate(&study, "runup", None, &req.controllers, None)?;
        row.push((
            "runup_default_unbalance".into(),
            Cell::Bool(runs.default_unbalance.is_some()),
        ));
        for run in &runs.runs.0 {
            let (c, s) = (run.kind(), &run.summary);
            let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            row.push((
                format!("runup_peak_m_{c}"),
                Cell::Float(max(&s.max_displacement_m)),
            ));
            row.push((
                format!("runup_peak_current_a_{c}"),
                Cell::Float(max(&s.max_current_a)),
            ));
            row.push((format!("touchdown_{c}"), Cell::Bool(s.touchdown)));
            row.push((
                format!("current_saturated_{c}"),
                Cell::Bool(s.current_saturated),
            ));
            row.push((
                format!("runup_passed_criticals_{c}"),
                Cell::Int(s.passed_critical_speeds_hz.len() as i64),
            ));
            row.push((format!("ran_away_at_hz_{c}"), s.ran_away_at_hz.into()));
            row.push((
                format!("ran_away_{c}"),
                Cell::Bool(s.ran_away_at_hz.is_some()),
            ));
        }
    }
    Ok(row)
}

/// The PID alone's closed-loop Campbell points: the design's first stage and its loop at each
/// speed, as the full design computes its `campbell_pid`.
pub fn pid_campbell(study: &Study, speeds_hz: &[f64]) -> PyResult<Vec<SpeedPoint>> {
    let spec = &study.spec;
    let erom = study.erom().map_err(study_error)?;
    let d = Designer::new(spec, erom, &spec.controller.design).map_err(lib_error)?;
    speeds_hz
        .iter()
        .map(|&s| {
            let a = d.augmented(s).map_err(lib_error)?;
            let (modes, max_real) = closed_loop_modes(&a.closed(None)).map_err(design_error)?;
            Ok(SpeedPoint {
                speed_hz: s,
                modes,
                max_real,
                stable: max_real < 0.0,
            })
        })
        .collect()
}

fn stability(row: &mut Row, c: &str, points: &[SpeedPoint]) {
    let max_real = points
        .iter()
        .map(|p| p.max_real)
        .fold(f64::NEG_INFINITY, f64::max);
    let min_damping = points
        .iter()
        .flat_map(|p| p.modes.iter().map(|m| m.damping_ratio))
        .fold(f64::INFINITY, f64::min);
    let first = points.iter().find(|p| !p.stable).map(|p| p.speed_hz);
    row.push((
        format!("stable_{c}"),
        Cell::Bool(points.iter().all(|p| p.stable)),
    ));
    row.push((format!("max_real_{c}"), Cell::Float(max_real)));
    row.push((
        format!("min_damping_{c}"),
        Some(min_damping).filter(|v| v.is_finite()).into(),
    ));
    row.push((format!("first_unstable_hz_{c}"), first.into()));
}

/// `|S|max`, its zone and whether it is A or B; an unstable loop has no zone (its `|S|` says
/// nothing of the machine): `iso_zone` empty, `zone_ab` false.
fn zone_cells(row: &mut Row, c: &str, peak: f64, stable: bool) {
    let zone = Zone::of_peak(peak);
    row.push((format!("s_max_{c}"), Cell::Float(peak)));
    row.push((
        format!("iso_zone_{c}"),
        match stable {
            true => Cell::Str(zone.letter().to_string()),
            false => Cell::None,
        },
    ));
    row.push((
        format!("zone_ab_{c}"),
        Cell::Bool(stable && zone <= Zone::B),
    ));
}

/// The worst axis of a controller's verdict, and its smallest margins.
fn verdict(row: &mut Row, c: &str, v: &ControllerVerdict, stable: bool) {
    let axes: Vec<_> = v.axes.iter().flatten().collect();
    if axes.is_empty() {
        row.push((format!("s_max_{c}"), Cell::None));
        row.push((format!("zone_ab_{c}"), Cell::Bool(false)));
        return;
    }
    let peak = axes
        .iter()
        .map(|a| a.stability.sensitivity_peak)
        .fold(f64::NEG_INFINITY, f64::max);
    zone_cells(row, c, peak, stable);
    let min = |f: &dyn Fn(&&ambrotor::closedloop::AxisVerdict) -> Option<f64>| {
        axes.iter().filter_map(f).reduce(f64::min)
    };
    row.push((
        format!("gain_margin_db_{c}"),
        min(&|a| a.stability.gain_margin_db).into(),
    ));
    row.push((
        format!("phase_margin_deg_{c}"),
        min(&|a| a.stability.phase_margin_deg).into(),
    ));
}

/// An unstable loop passes no separation check.
fn api617(row: &mut Row, c: &str, peaks: &[UnbalancePeak], stable: bool) {
    let af = peaks
        .iter()
        .filter_map(|p| p.check.amplification_factor)
        .reduce(f64::max);
    let amp = peaks.iter().map(|p| p.amplitude_m).reduce(f64::max);
    let pass: Option<bool> = peaks
        .iter()
        .map(|p| p.check.pass)
        .collect::<Option<Vec<bool>>>()
        .map(|v| stable && v.iter().all(|&b| b));
    row.push((format!("af_max_{c}"), af.into()));
    row.push((format!("api617_amplitude_m_{c}"), amp.into()));
    row.push((
        format!("api617_pass_{c}"),
        pass.map_or(Cell::None, Cell::Bool),
    ));
}

fn design_figures(row: &mut Row, d: &Design, req: &Request) {
    for &kind in &req.controllers {
        let c = kind.name();
        let (points, peaks) = match kind {
            ControllerKind::Pid => (&d.analyses.campbell_pid, &d.analyses.acceptance.api617),
            ControllerKind::Lq => (&d.analyses.campbell_lq, &d.analyses.acceptance.api617_lq),
            ControllerKind::Lqg => (&d.analyses.campbell_lqg, &d.analyses.acceptance.api617_lqg),
        };
        let stable = points.iter().all(|p| p.stable);
        if req.has("stability") {
            stability(row, c, points);
        }
        if req.has("sensitivity") {
            match kind {
                ControllerKind::Pid => verdict(row, c, &d.analyses.acceptance.pid, stable),
                ControllerKind::Lqg => verdict(row, c, &d.analyses.acceptance.lqg, stable),
                ControllerKind::Lq => {
                    let peak = d
                        .analyses
                        .sensitivity_lq
                        .iter()
                        .copied()
                        .fold(f64::NEG_INFINITY, f64::max);
                    zone_cells(row, c, peak, stable)
                }
            }
        }
        if req.has("api617") {
            api617(row, c, peaks, stable);
        }
    }
    if req.has("api617") {
        row.push((
            "unbalance_g_mm".into(),
            d.analyses.acceptance.unbalance_g_mm.into(),
        ));
    }
}
