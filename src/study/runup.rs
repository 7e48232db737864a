//! The run-up of the time simulation ([`crate::sim`]) as a study result: the nonlinear rotor on
//! its nonlinear AMBs under the digital controllers (PID alone, PID + LQ, PID + LQG), the speed ramped
//! from the `[runup]` start to its end through every critical speed; per controller the
//! summary of `ambrotor simulate ROTOR runup` (every touchdown a row: time, speed, bearing,
//! peak force, duration, whirl; the verdict in words) and the amplitude envelope against speed
//! at each sensor (the largest radial displacement in each speed bin of `bin_hz`), the verdict
//! of each run in the report's words ([`RunupVerdict`]: passed / unstable as built at these
//! speeds / left the gap at X Hz / touched down at X Hz / needed more than the bias from X Hz)
//! and the API 617 separation check of the envelope's peaks near each forward critical speed
//! the run reached (the controller's closed-loop crossings, [`crate::sim::passage`])
//! ([`RunupSeparation`]; a run that left the air gap is not read, a crossing the run did not
//! traverse has no peak read, and a peak where the loop as built is unstable is marked so: its
//! amplification factor is that of a transient, not of a resonance a stable machine would show).
//!
//! The trajectory is the design model's (the EROM under the nonlinear AMBs); every stability
//! verdict (the unstable speeds, the critical speeds passed, the API 617 rows' loop) is the
//! loop as built around the whole flexible rotor, the design's ([`AsBuilt`]: its per-speed
//! verdicts when the design given covers the run's speeds, else computed at the run's
//! [`STABILITY_SPEEDS`]); PID + LQ, which feeds back the design model's full state, stays on
//! the design model's sampled loop. The controllers run without the rotor file's
//! `[controller.unbalance_rejection]` filter (the rejection study runs it, with and without):
//! each run's verdict says so.

mod as_built;
mod law;

pub use law::{law_name, law_of};

use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::sim::verdict::{summary_as_built, AsBuilt, JudgedOn, SpeedVerdict};
use crate::sim::{
    ControllerKind, Controllers, Scenario, SignalChain, SimError, Simulation, Summary,
};
use crate::standards::api617::{amplification_factors, separation, ResponsePeak, SeparationCheck};
use serde::Serialize;

/// Speeds at which the run-up's verdict checks the loop as built over the ramp when no design
/// covering the ramp gives its own ([`AsBuilt::over`]).
pub const STABILITY_SPEEDS: usize = 41;

/// How the run-up is made.
#[derive(Clone, Debug, PartialEq)]
pub struct RunupOptions {
    pub controllers: Vec<ControllerKind>,
    /// The controller's sample rate; `None`: the rotor file's `[controller.chain]`
    /// `sample_rate_hz` (10 kHz when absent).
    pub sample_rate_hz: Option<f64>,
    /// The ramp rate is the rotor file's `[runup] rate_hz_per_s` times this (1: as the file
    /// says; a report may run faster to stay short, and says so).
    pub rate_factor: f64,
    /// Width of the speed bins of the amplitude envelope, Hz.
    pub bin_hz: f64,
}

impl Default for RunupOptions {
    fn default() -> Self {
        RunupOptions {
            controllers: vec![ControllerKind::Pid, ControllerKind::Lq, ControllerKind::Lqg],
            sample_rate_hz: None,
            rate_factor: 1.0,
            bin_hz: 2.0,
        }
    }
}

/// One controller's run-up.
#[derive(Clone, Debug, Serialize)]
pub struct RunupRun {
    pub summary: Summary,
    /// Bin centres, Hz.
    pub envelope_speed_hz: Vec<f64>,
    /// Per sensor, the largest radial displacement in each bin, m.
    pub envelope_m: Vec<Vec<f64>>,
    pub wall_time_s: f64,
    pub verdict: RunupVerdict,
    /// The recorded samples' times (s), per backup bearing x then y of its station (m) and
    /// its normal contact force (N): the orbit and contact-force figures (not in the JSON; the
    /// touchdown rows of the summary say where, when and how hard).
    #[serde(skip)]
    pub contact_time_s: Vec<f64>,
    #[serde(skip)]
    pub backup_m: Vec<Vec<f64>>,
    #[serde(skip)]
    pub contact_n: Vec<Vec<f64>>,
}

/// A run-up's verdict (the words of [`RunupVerdict::words`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunupVerdict {
    /// The speed ranges (Hz) over which the loop as built is unstable (at the speeds
    /// [`AsBuilt::over`] checks over the ramp), and its largest spectral radius there.
    pub unstable_hz: Vec<(f64, f64)>,
    pub largest_spectral_radius: f64,
    /// The loop those are judged on (the trajectory is the design model's).
    pub judged_on: JudgedOn,
    /// The rotor file's `[controller.unbalance_rejection]` filter is not in the run.
    pub rejection_left_out: bool,
    pub left_gap_at_hz: Option<f64>,
    pub first_touchdown_hz: Option<f64>,
    /// The lowest speed at which an AMB's control current exceeded its bias.
    pub beyond_bias_from_hz: Option<f64>,
    /// Every critical speed traversed was passed, with no touchdown, inside the air gap and the
    /// linear range, the loop stable at every speed checked.
    pub passed: bool,
}

impl RunupVerdict {
    fn new(s: &Summary, at: &[SpeedVerdict], traversed: &[f64]) -> Self {
        let mut unstable_hz: Vec<(f64, f64)> = Vec::new();
        for (k, v) in at.iter().enumerate() {
            if v.stable {
                continue;
            }
            match unstable_hz.last_mut() {
                Some(last) if k > 0 && !at[k - 1].stable => last.1 = v.speed_hz,
                _ => unstable_hz.push((v.speed_hz, v.speed_hz)),
            }
        }
        let beyond_bias_from_hz = s
            .current_beyond_bias
            .iter()
            .map(|b| b.from_hz)
            .reduce(f64::min);
        let first_touchdown_hz = s.touchdowns.iter().map(|t| t.speed_hz).reduce(f64::min);
        let left_gap_at_hz = s.ran_away_at_hz;
        let passed = unstable_hz.is_empty()
            && left_gap_at_hz.is_none()
            && s.diverged_at_s.is_none()
            && first_touchdown_hz.is_none()
            && beyond_bias_from_hz.is_none()
            && traversed
                .iter()
                .all(|c| s.passed_critical_speeds_hz.contains(c));
        Self {
            unstable_hz,
            largest_spectral_radius: at.iter().map(|v| v.spectral_radius).fold(0.0, f64::max),
            judged_on: at.first().map_or(JudgedOn::DesignModel, |v| v.judged_on),
            rejection_left_out: false,
            left_gap_at_hz,
            first_touchdown_hz,
            beyond_bias_from_hz,
            passed,
        }
    }

    /// The verdict in words: `passed`, or each way it failed; then the loop the stability is
    /// judged on, the trajectory being the design model's.
    pub fn words(&self) -> String {
        format!("{} ({})", self.outcome(), self.basis())
    }

    /// What the verdict is judged on, in words.
    pub fn basis(&self) -> String {
        let rejection = match self.rejection_left_out {
            true => "; run without the rotor file's unbalance-rejection filter",
            false => "",
        };
        format!(
            "trajectory: the design model under the nonlinear AMBs; stability: {}{rejection}",
            self.judged_on.words()
        )
    }

    /// `passed`, or each way the run failed.
    fn outcome(&self) -> String {
        if self.passed {
            return "passed".into();
        }
        let mut w = Vec::new();
        if !self.unstable_hz.is_empty() {
            let r: Vec<String> = self
                .unstable_hz
                .iter()
                .map(|(a, b)| format!("{a:.0}-{b:.0} Hz"))
                .collect();
            w.push(format!(
                "unstable as built at {} (largest |z| {:.4})",
                r.join(", "),
                self.largest_spectral_radius
            ));
        }
        if let Some(f) = self.left_gap_at_hz {
            w.push(format!("left the gap at {f:.1} Hz"));
        }
        if let Some(f) = self.first_touchdown_hz {
            w.push(format!("touched down at {f:.1} Hz"));
        }
        if let Some(f) = self.beyond_bias_from_hz {
            w.push(format!("needed more than the bias from {f:.0} Hz"));
        }
        if w.is_empty() {
            w.push("did not pass every critical speed it traversed".into());
        }
        w.join("; ")
    }
}

/// The API 617 separation check of one run's envelope peak near one critical speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunupSeparation {
    pub controller: ControllerKind,
    pub sensor: String,
    pub critical_speed_hz: f64,
    /// The highest envelope peak within ±15 % of the critical speed (`null`: none there, no
    /// resonance to separate from).
    pub peak: Option<ResponsePeak>,
    pub check: Option<SeparationCheck>,
    /// The run traversed the critical speed (one it only came near has no peak read).
    pub traversed: bool,
    /// The loop as built is unstable at the critical speed ([`AsBuilt::at`]).
    pub loop_unstable: bool,
    /// The AMBs whose control current exceeded their bias in the run within ±15 % of the
    /// critical speed, each with the whole speed range where it did: there the peak is the
    /// response of a bearing outside its linear range.
    pub current_beyond_bias: Vec<crate::sim::BeyondBias>,
}

/// The run-ups of a rotor file.
#[derive(Clone, Debug, Serialize)]
pub struct RunupStudy {
    pub sample_rate_hz: f64,
    pub start_hz: f64,
    pub end_hz: f64,
    pub rate_hz_per_s: f64,
    /// The rotor file's rate, Hz/s (equal to `rate_hz_per_s` unless the run was sped up).
    pub file_rate_hz_per_s: f64,
    pub duration_s: f64,
    /// The design's LQ targets (the elastic 1× crossings of the FE rotor's own Campbell
    /// diagram); the speeds a run traverses are its controller's closed-loop crossings
    /// ([`RunupStudy::crossings_in_range`]). JSON key `lq_target_speeds_hz`.
    #[serde(rename = "lq_target_speeds_hz")]
    pub critical_speeds_hz: Vec<f64>,
    /// The rotor-only 1× crossings (the FE model on its `[[bearing]]` supports), only for a
    /// rotor that has such supports; empty for a free-free one (its crossings are no speeds of
    /// the machine).
    pub rotor_only_speeds_hz: Vec<f64>,
    pub sensors: Vec<String>,
    /// The AMBs (simulation order) and the air gap of each, m (None without a magnetic circuit).
    pub ambs: Vec<String>,
    pub amb_air_gaps_m: Vec<Option<f64>>,
    /// The unbalance the run used when the rotor file gives none (see [`RunupStudy::run_of`]).
    pub default_unbalance: Option<String>,
    /// The smallest AMB air gap, m (infinite when no AMB gives its magnetic circuit): a
    /// displacement beyond it would put the rotor on the pole faces (without backup bearings
    /// the model carries on: such a run has run away).
    pub air_gap_m: f64,
    pub runs: Vec<RunupRun>,
    /// The rotor file's backup bearings.
    pub backup_bearings: Vec<crate::input::BackupBearing>,
    /// The radial law of the rotor file ([`law_of`]).
    pub law: String,
    /// The short name of that law the controllers' labels use
    /// ([`crate::control::radial_law_name`]: `PID`, `transfer function`, ...).
    pub law_label: String,
    /// The API 617 separation checks of every run that stayed in the air gap.
    pub api617: Vec<RunupSeparation>,
    /// The controllers asked for that could not be designed or built, with the reason: the
    /// others still run.
    pub failed: Vec<RunupFailure>,
}

/// A controller of the run-up that could not be designed or built.
#[derive(Clone, Debug, Serialize)]
pub struct RunupFailure {
    pub controller: ControllerKind,
    pub reason: String,
}

impl RunupRun {
    /// The motion left the air gap or became non-finite (the simulation's verdict,
    /// [`Summary::ran_away_at_hz`]); its `passed_critical_speeds_hz` then stop below that speed.
    pub fn ran_away(&self) -> bool {
        self.summary.diverged_at_s.is_some() || self.summary.ran_away_at_hz.is_some()
    }
}

impl RunupStudy {
    /// The critical speeds of `run`'s controller inside the run's speed range (its closed-loop
    /// crossings with 1× on the loop as built when the run's controllers are a design's, with
    /// their whirl; the rotor-only crossings otherwise, [`Summary::critical_speeds_from`]).
    pub fn crossings_in_range<'a>(
        &self,
        run: &'a RunupRun,
    ) -> impl Iterator<Item = &'a crate::sim::passage::CriticalPassage> + 'a {
        let (lo, hi) = (
            self.start_hz.min(self.end_hz),
            self.start_hz.max(self.end_hz),
        );
        (run.summary.critical_speeds.iter()).filter(move |c| (lo..=hi).contains(&c.speed_hz))
    }

    /// The rotor-only crossings ([`RunupStudy::rotor_only_speeds_hz`]) inside the run's range.
    pub fn rotor_only_in_range(&self) -> impl Iterator<Item = f64> + '_ {
        let (lo, hi) = (
            self.start_hz.min(self.end_hz),
            self.start_hz.max(self.end_hz),
        );
        (self.rotor_only_speeds_hz.iter().copied()).filter(move |c| (lo..=hi).contains(c))
    }

    /// The run-ups of the controllers of `opts` under `controllers`: those of a design of the
    /// same rotor file made before on its EROM ([`Simulation::of_design`]), or designed for the
    /// run on the rotor's Campbell diagram ([`Simulation::with`]).
    pub fn run_of(
        spec: &RotorSpec,
        model: &FeModel,
        controllers: Controllers<'_>,
        opts: &RunupOptions,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<RunupStudy, SimError> {
        check_rate_factor(opts.rate_factor)?;
        let mut chain = SignalChain::from_spec(spec)?;
        if let Some(f) = opts.sample_rate_hz {
            chain = chain.with_sample_rate(f);
        }
        let sample_rate_hz = chain.dsp_rate_hz()?;
        let mut sim = Simulation::with(spec, model, chain, &opts.controllers, controllers)?;
        let default_unbalance = sim.with_default_unbalance(spec, model)?;
        let mut opt = sim.options(Scenario::Runup);
        let file_rate = opt.speed.rate_hz_per_s;
        opt.speed.rate_hz_per_s *= opts.rate_factor;
        opt.duration_s = opt.speed.ramp_time().max(0.1);
        if matches!(controllers, Controllers::Designed(_)) {
            // Controllers designed here: their crossings on the loop as built in the ramp's range.
            (sim.design).search_crossings(spec, model, &opts.controllers, &opt.speed)?;
        }
        let (a, b) = (opt.speed.start_hz, opt.speed.end_hz);
        let whole = match controllers {
            Controllers::OfDesign(_, d) => d.analyses.whole_rotor.as_ref(),
            Controllers::Designed(_) => None,
        };
        let judge = AsBuilt::choose(spec, model, &sim, whole, [a.min(b), a.max(b)])?;
        let total = opts.controllers.len();
        let mut runs = Vec::new();
        let mut failed = Vec::new();
        for (k, &kind) in opts.controllers.iter().enumerate() {
            let run = Self::one((&mut sim, &judge), kind, &opt, opts.bin_hz, |i, n| {
                progress(k * n + i, total * n)
            });
            match run {
                Ok(r) => runs.push(r),
                Err(e) => failed.push(RunupFailure {
                    controller: kind,
                    reason: e.to_string(),
                }),
            }
        }
        // The DSP runs the controllers without the file's unbalance rejection (module doc).
        let rejection_left_out = spec.controller.radial.unbalance_rejection.is_some();
        for r in &mut runs {
            r.verdict.rejection_left_out = rejection_left_out;
        }
        let api617 = runs
            .iter()
            .filter(|r| !r.ran_away())
            .flat_map(|r| separations(r, (&sim, &judge), spec))
            .collect();
        Ok(RunupStudy {
            sample_rate_hz,
            start_hz: opt.speed.start_hz,
            end_hz: opt.speed.end_hz,
            rate_hz_per_s: opt.speed.rate_hz_per_s,
            file_rate_hz_per_s: file_rate,
            duration_s: opt.duration_s,
            critical_speeds_hz: sim.design.critical_speeds_hz.clone(),
            rotor_only_speeds_hz: rotor_only(spec, &sim),
            sensors: sim.sensors.clone(),
            ambs: sim.ambs.clone(),
            amb_air_gaps_m: air_gaps(&sim),
            default_unbalance,
            air_gap_m: smallest_air_gap(spec),
            runs,
            backup_bearings: spec.sim.backup_bearings.clone(),
            law: law_of(spec).into(),
            law_label: crate::control::radial_law_name(spec).into(),
            api617,
            failed,
        })
    }

    /// One controller's run-up: the run, its summary, envelope and verdict. A controller that
    /// cannot be built is an error (listed under `failed`); so is a failed stability check.
    fn one(
        (sim, judge): (&mut Simulation, &AsBuilt),
        kind: ControllerKind,
        opt: &crate::sim::RunOptions,
        bin_hz: f64,
        progress: impl FnMut(usize, usize),
    ) -> Result<RunupRun, SimError> {
        let mut ctrl = sim.controller(kind)?;
        let n = STABILITY_SPEEDS;
        let (a, b) = (opt.speed.start_hz, opt.speed.end_hz);
        let grid: Vec<f64> = (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect();
        let at = judge.over(sim, kind, &grid)?;
        let start = std::time::Instant::now();
        let r = sim.run(&mut ctrl, opt, progress)?;
        let wall_time_s = start.elapsed().as_secs_f64();
        let (envelope_speed_hz, envelope_m) = envelope(&r.speed_hz, &r.amplitude_m, bin_hz);
        let summary = summary_as_built(sim, judge, kind, opt, &r);
        let traversed: Vec<f64> = (summary.critical_speeds.iter())
            .filter(|c| c.traversed)
            .map(|c| c.speed_hz)
            .collect();
        let h = r.history;
        Ok(RunupRun {
            verdict: RunupVerdict::new(&summary, &at, &traversed),
            contact_time_s: h.time_s,
            backup_m: h.backup_m,
            contact_n: h.contact_n,
            summary,
            envelope_speed_hz,
            envelope_m,
            wall_time_s,
        })
    }
}

/// The run-up's rate factor is finite and positive.
fn check_rate_factor(f: f64) -> Result<(), SimError> {
    if f.is_finite() && f > 0.0 {
        return Ok(());
    }
    Err(SimError::BadValue {
        what: "the run-up's rate factor",
        must: "finite and positive",
        value: f,
        unit: "",
    })
}

/// The smallest AMB air gap of `spec`, m (infinite when no AMB gives its magnetic circuit).
fn smallest_air_gap(spec: &RotorSpec) -> f64 {
    (spec.ambs.iter())
        .filter_map(|a| a.circuit.as_ref().map(|c| c.air_gap))
        .fold(f64::INFINITY, f64::min)
}

/// The rotor-only crossings of `sim` ([`RunupStudy::rotor_only_speeds_hz`]): the design's, or
/// for a simulation that designed its own controllers its FE rotor's crossings when the rotor
/// has supports.
fn rotor_only(spec: &RotorSpec, sim: &Simulation) -> Vec<f64> {
    match &sim.design.critical {
        Some(m) => m.rotor_only_hz.clone(),
        None if !spec.bearings.is_empty() => sim.design.critical_speeds_hz.clone(),
        None => Vec::new(),
    }
}

/// Each AMB's air gap in `sim`, m (None without a magnetic circuit).
fn air_gaps(sim: &Simulation) -> Vec<Option<f64>> {
    (0..sim.ambs.len())
        .map(|a| sim.rotor.actuators.get(2 * a).and_then(|x| x.circuit))
        .map(|c| c.map(|c| c.2))
        .collect()
}

/// The amplitude envelope of a run: the largest of each sensor's `amplitude` (per sample) in
/// each speed bin of `bin_hz`; returns the bin centres (Hz) and per sensor the envelope (m).
pub fn envelope(
    speed_hz: &[f64],
    amplitude: &[Vec<f64>],
    bin_hz: f64,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut speed: Vec<f64> = Vec::new();
    let mut env: Vec<Vec<f64>> = vec![Vec::new(); amplitude.len()];
    let mut bin = f64::NAN;
    for (k, s) in speed_hz.iter().enumerate() {
        let b = (s / bin_hz).floor();
        if b != bin {
            bin = b;
            speed.push((b + 0.5) * bin_hz);
            env.iter_mut().for_each(|e| e.push(0.0));
        }
        for (e, a) in env.iter_mut().zip(amplitude) {
            if let Some(last) = e.last_mut() {
                *last = last.max(a[k]);
            }
        }
    }
    (speed, env)
}

/// The API 617 checks of one run (module doc): per sensor and forward critical speed the run
/// reached (unbalance excites the forward ones; a rotor-only crossing has no whirl), the highest
/// envelope peak within ±15 % of it against the rotor file's `[operating]` range, read only
/// where the run traversed the crossing; the loop at it judged by `judge`.
fn separations(
    run: &RunupRun,
    (sim, judge): (&Simulation, &AsBuilt),
    spec: &RotorSpec,
) -> Vec<RunupSeparation> {
    let kind = run.summary.controller;
    let mut out = Vec::new();
    for (k, sensor) in sim.sensors.iter().enumerate() {
        let peaks = amplification_factors(&run.envelope_speed_hz, &run.envelope_m[k]);
        let forward = (run.summary.critical_speeds.iter())
            .filter(|c| c.whirl != Some(crate::modal::Whirl::Backward))
            .map(|c| (c.speed_hz, c.traversed));
        for (c, traversed) in forward {
            let peak = peaks
                .iter()
                .filter(|_| traversed)
                .filter(|p| (0.85 * c..=1.15 * c).contains(&p.speed_hz))
                .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
                .copied();
            let loop_unstable = judge.at(sim, kind, c).map_or(true, |v| !v.stable);
            out.push(RunupSeparation {
                controller: kind,
                sensor: sensor.clone(),
                critical_speed_hz: c,
                check: peak.map(|p| separation(&p, spec.operating.as_ref())),
                peak,
                traversed,
                loop_unstable,
                current_beyond_bias: (run.summary.current_beyond_bias.iter())
                    .filter(|b| b.from_hz <= 1.15 * c && b.to_hz >= 0.85 * c)
                    .cloned()
                    .collect(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(ran_away_at_hz: Option<f64>, diverged_at_s: Option<f64>) -> RunupRun {
        let summary = Summary {
            controller: ControllerKind::Pid,
            touchdown: false,
            touchdowns: vec![],
            max_displacement_m: vec![1e-6],
            max_current_a: vec![1.0],
            current_saturated: false,
            current_beyond_bias: vec![],
            peaks: vec![],
            passed_critical_speeds_hz: vec![],
            critical_speeds: vec![],
            critical_speeds_from: crate::sim::passage::CriticalSource::RotorOnly,
            levitation: None,
            diverged_at_s,
            ran_away_at_hz,
            left_gap: None,
            max_amb_displacement_m: vec![],
            static_point: None,
            backup_bearings: vec![],
            peak_contact_force_n: vec![],
            friction_energy_j: 0.0,
            max_penetration_m: vec![],
            backup_load: vec![],
            whirl: None,
            whirl_frequency_hz: None,
            drop: None,
            loop_at_speed: None,
            steady_state: vec![],
            held: None,
            verdict: String::new(),
        };
        RunupRun {
            verdict: RunupVerdict::new(&summary, &[], &[]),
            contact_time_s: vec![],
            backup_m: vec![],
            contact_n: vec![],
            summary,
            envelope_speed_hz: vec![],
            envelope_m: vec![],
            wall_time_s: 0.0,
        }
    }

    /// The report's "ran away" is the simulation's verdict: beyond the air gap, or non-finite.
    /// (Which critical speeds such a run passed is the simulation's too:
    /// `tests/suite/sim_runup_example.rs`.)
    #[test]
    fn a_run_beyond_the_air_gap_has_run_away() {
        assert!(run(Some(300.0), None).ran_away());
        assert!(run(None, Some(1.2)).ran_away());
        assert!(!run(None, None).ran_away());
    }
}
