//! The run-up of the time simulation ([`crate::sim`]) as a study result: the nonlinear rotor on
//! its nonlinear AMBs under the digital controllers (PID alone and PID + LQ), the speed ramped
//! from the `[runup]` start to its end through every critical speed; per controller the
//! summary of `ambrotor simulate ROTOR runup` (every touchdown a row: time, speed, bearing,
//! peak force, duration, whirl; the verdict in words) and the amplitude envelope against speed
//! at each sensor (the largest radial displacement in each speed bin of `bin_hz`).

use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::sim::{ControllerKind, Scenario, SignalChain, SimError, Simulation, Summary};
use serde::Serialize;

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
            controllers: vec![ControllerKind::Pid, ControllerKind::Lq],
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
    pub critical_speeds_hz: Vec<f64>,
    pub sensors: Vec<String>,
    /// The unbalance the run used when the rotor file gives none (see [`RunupStudy::run`]).
    pub default_unbalance: Option<String>,
    /// The smallest AMB air gap, m (infinite when no AMB gives its magnetic circuit): a
    /// displacement beyond it would put the rotor on the pole faces (without backup bearings
    /// the model carries on: such a run has run away).
    pub air_gap_m: f64,
    pub runs: Vec<RunupRun>,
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
    pub fn run(
        spec: &RotorSpec,
        model: &FeModel,
        opts: &RunupOptions,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<RunupStudy, SimError> {
        if !(opts.rate_factor.is_finite() && opts.rate_factor > 0.0) {
            return Err(SimError::Invalid(format!(
                "the run-up's rate factor must be finite and positive, got {}",
                opts.rate_factor
            )));
        }
        let mut chain = SignalChain::from_spec(spec)?;
        if let Some(f) = opts.sample_rate_hz {
            chain = chain.with_sample_rate(f);
        }
        let sample_rate_hz = chain.sample_rate_hz;
        let mut sim = Simulation::for_controllers(spec, model, chain, &opts.controllers)?;
        let default_unbalance = sim.with_default_unbalance(spec, model)?;
        let mut opt = sim.options(Scenario::Runup);
        let file_rate = opt.speed.rate_hz_per_s;
        opt.speed.rate_hz_per_s *= opts.rate_factor;
        opt.duration_s = opt.speed.ramp_time().max(0.1);
        let n_sensors = sim.sensors.len();
        let total = opts.controllers.len();
        let mut runs = Vec::new();
        let mut failed = Vec::new();
        for (k, &kind) in opts.controllers.iter().enumerate() {
            let mut ctrl = match sim.controller(kind) {
                Ok(c) => c,
                Err(e) => {
                    failed.push(RunupFailure {
                        controller: kind,
                        reason: e.to_string(),
                    });
                    continue;
                }
            };
            let start = std::time::Instant::now();
            let r = sim.run(&mut ctrl, &opt, |i, n| progress(k * n + i, total * n))?;
            let wall_time_s = start.elapsed().as_secs_f64();
            let mut speed: Vec<f64> = Vec::new();
            let mut env: Vec<Vec<f64>> = vec![Vec::new(); n_sensors];
            let mut bin = f64::NAN;
            for (k, s) in r.speed_hz.iter().enumerate() {
                let b = (s / opts.bin_hz).floor();
                if b != bin {
                    bin = b;
                    speed.push((b + 0.5) * opts.bin_hz);
                    env.iter_mut().for_each(|e| e.push(0.0));
                }
                for (e, a) in env.iter_mut().zip(&r.amplitude_m) {
                    if let Some(last) = e.last_mut() {
                        *last = last.max(a[k]);
                    }
                }
            }
            runs.push(RunupRun {
                summary: sim.summary(kind, &opt, &r),
                envelope_speed_hz: speed,
                envelope_m: env,
                wall_time_s,
            });
        }
        Ok(RunupStudy {
            sample_rate_hz,
            start_hz: opt.speed.start_hz,
            end_hz: opt.speed.end_hz,
            rate_hz_per_s: opt.speed.rate_hz_per_s,
            file_rate_hz_per_s: file_rate,
            duration_s: opt.duration_s,
            critical_speeds_hz: sim.design.critical_speeds_hz.clone(),
            sensors: sim.sensors.clone(),
            default_unbalance,
            air_gap_m: spec
                .ambs
                .iter()
                .filter_map(|a| a.circuit.as_ref().map(|c| c.air_gap))
                .fold(f64::INFINITY, f64::min),
            runs,
            failed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(ran_away_at_hz: Option<f64>, diverged_at_s: Option<f64>) -> RunupRun {
        RunupRun {
            summary: Summary {
                controller: ControllerKind::Pid,
                touchdown: false,
                touchdowns: vec![],
                max_displacement_m: vec![1e-6],
                max_current_a: vec![1.0],
                current_saturated: false,
                current_beyond_bias: vec![],
                peaks: vec![],
                passed_critical_speeds_hz: vec![],
                levitation: None,
                diverged_at_s,
                ran_away_at_hz,
                backup_bearings: vec![],
                peak_contact_force_n: vec![],
                friction_energy_j: 0.0,
                max_penetration_m: vec![],
                whirl: None,
                whirl_frequency_hz: None,
                drop: None,
                steady_state: vec![],
                verdict: String::new(),
            },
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
