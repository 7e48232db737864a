//! Unbalance rejection in the run-up: the same run-up of the time simulation ([`crate::sim`]),
//! the same controller, once without and once with the generalized notch filter of
//! `[controller.unbalance_rejection]` ([`crate::sim::notch`]), and what the filter changes: the
//! 1× control current per AMB (`current_1x_a`), the 1× transmitted bearing force and the 1×
//! orbit at each sensor, against speed.
//!
//! The 1× amplitudes, the transmitted force `k_i I + k_s X` and the orbit are read from the
//! sampled histories over windows of [`WINDOW_REVS`] revolutions ([`SteadyOneX::windows`]).
//! The verdict asks, where the filter is fully active, a 1× current at least
//! [`TARGET_REDUCTION_DB`] below the run without it (in the windows where that run is a steady
//! 1× response, [`REFERENCE_RESIDUAL`]) and below the bias; of the run with the
//! filter, the largest displacement within [`GAP_FRACTION`] of the air gap and every closed-loop
//! critical speed of the ramp passed; and the loop with the filter stable at every analysed speed.

use super::steady::SteadyOneX;
use crate::fe::FeModel;
use crate::input::{RejectionMode, RotorSpec, UnbalanceRejection};
use crate::sim::notch::DspNotch;
use crate::sim::{ControllerKind, Controllers, Scenario, SignalChain, SimError, Simulation};
use serde::Serialize;

/// Revolutions per window of the 1× read-out.
pub const WINDOW_REVS: f64 = 8.0;
/// The reduction of the 1× current asked for where the filter is active, dB.
pub const TARGET_REDUCTION_DB: f64 = 20.0;
/// The largest fit residual of a window of the run without the filter for its 1× current to be
/// a reference: above it the run is not a steady synchronous response (it has left the linear
/// range, e.g.), and a ratio of 1× amplitudes against it measures nothing.
pub const REFERENCE_RESIDUAL: f64 = 0.25;
/// The largest displacement allowed, as a fraction of the smallest air gap (ISO 14839-2's zone
/// B/C boundary, 0.4 of the minimum clearance).
pub const GAP_FRACTION: f64 = 0.4;

/// One run's 1× read-out, per window.
#[derive(Clone, Debug, Serialize)]
pub struct OneXRun {
    pub rejection: bool,
    /// Window centres, Hz.
    pub speed_hz: Vec<f64>,
    /// Per AMB, the larger 1× current amplitude of its two axes, A.
    pub current_1x_a: Vec<Vec<f64>>,
    /// Per AMB, the larger 1× transmitted force amplitude of its two axes, N.
    pub force_1x_n: Vec<Vec<f64>>,
    /// Per sensor, the larger 1× displacement amplitude of x and y, m.
    pub orbit_1x_m: Vec<Vec<f64>>,
    /// Per window, the 1× fit's residual (largest over the sensor signals): small for a steady
    /// synchronous response ([`SteadyOneX::residual`]).
    pub residual: Vec<f64>,
    /// Largest radial displacement per sensor over the run, m.
    pub max_displacement_m: Vec<f64>,
    pub ran_away_at_hz: Option<f64>,
    /// The critical speeds the run passed (the simulation's verdict, [`crate::sim::Summary`]).
    pub passed_critical_speeds_hz: Vec<f64>,
    pub wall_time_s: f64,
}

/// The run-up with and without unbalance rejection (module doc).
#[derive(Clone, Debug, Serialize)]
pub struct RejectionStudy {
    pub controller: ControllerKind,
    pub mode: RejectionMode,
    pub gain_per_s: f64,
    pub on_above_hz: f64,
    pub off_bands_hz: Vec<[f64; 2]>,
    pub ambs: Vec<String>,
    pub sensors: Vec<String>,
    /// Per AMB, its bias current (None: not given by a magnetic circuit), A.
    pub bias_current_a: Vec<Option<f64>>,
    pub air_gap_m: f64,
    pub rate_hz_per_s: f64,
    /// The closed-loop critical speeds inside the ramp, Hz: the run with the filter must pass
    /// each of them.
    pub critical_speeds_hz: Vec<f64>,
    /// The filter's activity at each window of the runs.
    pub activity: Vec<f64>,
    /// The loop with the filter as the DSP closes it, every [`crate::sim::notch::ANALYSIS_STEP_HZ`]
    /// where active.
    pub analysis: Vec<crate::closedloop::rejection::RejectionPoint>,
    pub without: OneXRun,
    pub with: OneXRun,
    /// Where the filter is fully active: the smallest reduction of the 1× current, dB (over the
    /// windows where the run without it is a steady 1× response, [`REFERENCE_RESIDUAL`]).
    pub min_reduction_db: Option<f64>,
    /// Window speeds (Hz) where the filter is fully active but the run without it is not a
    /// steady 1× response: no reduction is judged there (the bias still is).
    pub unsteady_reference_hz: Vec<f64>,
    /// Where the filter is fully active: the largest 1× current over its AMB's bias.
    pub max_current_1x_over_bias: Option<f64>,
    /// Both runs' largest displacement over the air gap.
    pub max_displacement_over_gap: [f64; 2],
    /// The loop with the filter stable at every analysed speed.
    pub stable_with_filter: bool,
    pub met: bool,
    pub verdict: String,
}

fn read_out(sim: &Simulation, spec: &RotorSpec, r: &crate::sim::RunResult) -> (Vec<f64>, OneXRun) {
    let wins = SteadyOneX::windows(sim, spec, &r.history, WINDOW_REVS);
    let per = |f: fn(&SteadyOneX) -> &Vec<f64>, n: usize| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| wins.iter().map(|w| f(w)[i]).collect())
            .collect()
    };
    let run = OneXRun {
        rejection: false,
        speed_hz: wins.iter().map(|w| w.speed_hz).collect(),
        current_1x_a: per(|w| &w.current_1x_a, sim.ambs.len()),
        force_1x_n: per(|w| &w.force_1x_n, sim.ambs.len()),
        orbit_1x_m: per(|w| &w.orbit_1x_m, sim.sensors.len()),
        residual: wins.iter().map(|w| w.residual).collect(),
        max_displacement_m: r.max_displacement_m.clone(),
        ran_away_at_hz: None,
        passed_critical_speeds_hz: Vec::new(),
        wall_time_s: 0.0,
    };
    let activity = run
        .speed_hz
        .iter()
        .map(|&s| {
            spec.controller
                .radial
                .unbalance_rejection
                .as_ref()
                .map_or(0.0, |u| crate::control::notch::activity(u, s))
        })
        .collect();
    (activity, run)
}

/// The rotor file's unbalance rejection, and the rate factor checked.
fn file_rejection(spec: &RotorSpec, rate_factor: f64) -> Result<UnbalanceRejection, SimError> {
    if !(rate_factor.is_finite() && rate_factor > 0.0) {
        return Err(SimError::BadValue {
            what: "the run-up's rate factor",
            must: "finite and positive",
            value: rate_factor,
            unit: "",
        });
    }
    spec.controller
        .radial
        .unbalance_rejection
        .clone()
        .ok_or(SimError::NoRejection)
}

impl RejectionStudy {
    /// The slowest convergence rate of the filter's loop over the analysed speeds, 1/s (+∞
    /// when none was analysed).
    pub fn slowest_convergence_per_s(&self) -> f64 {
        let rates = self.analysis.iter().map(|p| p.convergence_rate_per_s);
        rates.fold(f64::INFINITY, f64::min)
    }

    /// The run-up of `kind` with and without the rotor file's unbalance rejection, the ramp at
    /// the file's rate times `rate_factor`, the controller that of a design of the same rotor
    /// file made before on its EROM or designed for the run on the rotor's Campbell diagram
    /// (`controllers`, [`Simulation::with`]).
    pub fn run_of(
        spec: &RotorSpec,
        model: &FeModel,
        controllers: Controllers<'_>,
        kind: ControllerKind,
        rate_factor: f64,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<RejectionStudy, SimError> {
        let rej = file_rejection(spec, rate_factor)?;
        let chain = SignalChain::from_spec(spec)?;
        let mut sim = Simulation::with(spec, model, chain, &[kind], controllers)?;
        sim.with_default_unbalance(spec, model)?;
        let mut opt = sim.options(Scenario::Runup);
        opt.speed.rate_hz_per_s *= rate_factor;
        opt.duration_s = opt.speed.ramp_time().max(0.1);
        opt.record_every = 1;
        let plain = sim.controller(kind)?;
        let notch = DspNotch::new(&sim.design, &plain, &rej, opt.speed.end_hz)?;
        let analysis = notch.analysis.clone();
        let gain = notch.gain_per_s;
        let mut runs = Vec::new();
        let mut crit = Vec::new();
        for (k, mut ctrl) in [plain.clone(), plain.with_notch(notch)]
            .into_iter()
            .enumerate()
        {
            let start = std::time::Instant::now();
            let r = sim.run(&mut ctrl, &opt, |i, n| progress(k * n + i, 2 * n))?;
            let summary = sim.summary(kind, &opt, &r);
            let (activity, mut run) = read_out(&sim, spec, &r);
            run.rejection = k == 1;
            run.ran_away_at_hz = summary.ran_away_at_hz;
            run.passed_critical_speeds_hz = summary.passed_critical_speeds_hz;
            // The critical speeds of the ramp: the crossings the run with the filter traversed.
            crit = (summary.critical_speeds.iter())
                .filter(|c| c.traversed)
                .map(|c| c.speed_hz)
                .collect();
            run.wall_time_s = start.elapsed().as_secs_f64();
            runs.push((activity, run));
        }
        let (with_act, with) = runs.pop().expect("two runs");
        let (_, without) = runs.pop().expect("two runs");
        let bias: Vec<Option<f64>> = spec
            .ambs
            .iter()
            .map(|a| a.circuit.as_ref().map(|c| c.bias_current))
            .collect();
        let mut study = RejectionStudy {
            controller: kind,
            mode: rej.mode,
            gain_per_s: gain,
            on_above_hz: rej.on_above_hz,
            off_bands_hz: rej.off_bands_hz.clone(),
            ambs: sim.ambs.clone(),
            sensors: sim.sensors.clone(),
            bias_current_a: bias,
            air_gap_m: sim.air_gap_m(),
            rate_hz_per_s: opt.speed.rate_hz_per_s,
            critical_speeds_hz: crit,
            activity: with_act,
            stable_with_filter: analysis.iter().all(|p| p.stable),
            analysis,
            without,
            with,
            min_reduction_db: None,
            unsteady_reference_hz: Vec::new(),
            max_current_1x_over_bias: None,
            max_displacement_over_gap: [0.0; 2],
            met: false,
            verdict: String::new(),
        };
        study.judge();
        Ok(study)
    }

    /// Where the filter is fully active (`active` windows): the smallest reduction of the 1×
    /// current over the windows with a steady reference, and the largest 1× current over the
    /// bias; the windows without a steady reference into `unsteady_reference_hz`.
    fn one_x_figures(&mut self, active: &[usize]) -> (Option<f64>, Option<f64>) {
        let mut red: Option<f64> = None;
        let mut over: Option<f64> = None;
        self.unsteady_reference_hz.clear();
        for &k in active {
            let reference = self.without.residual[k] <= REFERENCE_RESIDUAL;
            if !reference {
                self.unsteady_reference_hz.push(self.with.speed_hz[k]);
            }
            for a in 0..self.ambs.len() {
                let (w0, w1) = (
                    self.without.current_1x_a[a][k],
                    self.with.current_1x_a[a][k],
                );
                if reference {
                    let db = 20.0 * (w0 / w1.max(f64::MIN_POSITIVE)).log10();
                    red = Some(red.map_or(db, |r| r.min(db)));
                }
                if let Some(b) = self.bias_current_a[a] {
                    over = Some(over.map_or(w1 / b, |o: f64| o.max(w1 / b)));
                }
            }
        }
        (red, over)
    }

    /// The verdict's note on the windows without a steady reference.
    fn unsteady_note(&self) -> String {
        match (
            self.unsteady_reference_hz.first(),
            self.unsteady_reference_hz.last(),
        ) {
            (Some(lo), Some(hi)) => format!(
                " (no reduction judged in {} windows at {lo:.0}-{hi:.0} Hz, where the run without the filter is no steady 1× response, fit residual above {REFERENCE_RESIDUAL})",
                self.unsteady_reference_hz.len()
            ),
            _ => String::new(),
        }
    }

    /// The figures of the verdict and the verdict in words (module doc).
    fn judge(&mut self) {
        let n = self.with.speed_hz.len().min(self.without.speed_hz.len());
        let active: Vec<usize> = (0..n).filter(|&k| self.activity[k] >= 1.0).collect();
        let (red, over) = self.one_x_figures(&active);
        let gap =
            |r: &OneXRun| r.max_displacement_m.iter().copied().fold(0.0, f64::max) / self.air_gap_m;
        self.max_displacement_over_gap = [gap(&self.without), gap(&self.with)];
        self.min_reduction_db = red;
        self.max_current_1x_over_bias = over;
        let mut fails = Vec::new();
        if active.is_empty() {
            fails.push("the filter is never fully active in the run-up".to_string());
        } else if red.is_none() {
            fails.push(
                "the run without the filter is nowhere a steady 1× response to compare with".into(),
            );
        }
        if let Some(r) = red.filter(|r| *r < TARGET_REDUCTION_DB) {
            fails.push(format!(
                "the 1× current falls by only {r:.1} dB where the filter is active (asked: {TARGET_REDUCTION_DB} dB)"
            ));
        }
        if let Some(o) = over.filter(|o| *o >= 1.0) {
            fails.push(format!(
                "the 1× current reaches {o:.2} × the bias where the filter is active"
            ));
        }
        if self.max_displacement_over_gap[1] > GAP_FRACTION {
            fails.push(format!(
                "with the filter the rotor reaches {:.2} of the air gap (allowed: {GAP_FRACTION})",
                self.max_displacement_over_gap[1]
            ));
        }
        let missed: Vec<String> = self
            .critical_speeds_hz
            .iter()
            .filter(|c| !self.with.passed_critical_speeds_hz.contains(c))
            .map(|c| format!("{c:.1}"))
            .collect();
        if !missed.is_empty() {
            fails.push(format!(
                "with the filter the run-up does not pass the critical speed(s) {} Hz",
                missed.join(", ")
            ));
        }
        if !self.stable_with_filter {
            let bad: Vec<String> = self
                .analysis
                .iter()
                .filter(|p| !p.stable)
                .map(|p| format!("{:.0}", p.speed_hz))
                .collect();
            fails.push(format!(
                "the loop with the filter is unstable at {} Hz",
                bad.join(", ")
            ));
        }
        self.met = fails.is_empty();
        let unsteady = self.unsteady_note();
        self.verdict = if self.met {
            format!(
                "met: the run-up passes every critical speed ({:.1?} Hz); where active the 1× current falls by at \
                 least {:.1} dB and stays below {:.3} × the bias; the rotor stays within {:.4} of the air gap",
                self.critical_speeds_hz,
                red.unwrap_or(f64::NAN),
                over.unwrap_or(0.0),
                self.max_displacement_over_gap[1]
            ) + &unsteady
        } else {
            format!("not met: {}{unsteady}", fails.join("; "))
        };
    }
}
