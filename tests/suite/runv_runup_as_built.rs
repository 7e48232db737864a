//! The run-up's and `unbalance`'s stability verdicts are the design's: the loop as built around
//! the whole flexible rotor (`design.json` `whole_rotor`), not the design model the trajectory
//! is computed on.
//!
//! On both examples, the report's run-up (the design's controllers; the ramp sped up, which
//! changes no stability verdict) must give, per controller judged on the whole rotor (PID
//! alone, PID + LQG), exactly the design's unstable speeds inside the run's range (the run-up
//! reads the design's per-speed verdicts when its grid covers the run, so the ranges equal the
//! design's to its grid step), the design's largest spectral radius over those speeds, no
//! crossing "passed" where the design calls the loop unstable, and API 617 rows whose
//! `loop_unstable` is the design's at the crossing (its nearest grid speed, as the design's
//! own API 617 table reads it).

use ambrotor::closedloop::{LoopController, WholeRotor};
use ambrotor::sim::ControllerKind;
use ambrotor::study::{RunupOptions, RunupStudy, SimulationRequest, Study};
use std::path::Path;

fn example(name: &str) -> Study {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    Study::load(&path).unwrap()
}

/// The report's speed grid (`ambrotor report --speeds 0:400:81`).
fn report_speeds() -> Vec<f64> {
    (0..81).map(|i| 5.0 * i as f64).collect()
}

fn loop_of(kind: ControllerKind) -> LoopController {
    match kind {
        ControllerKind::Pid => LoopController::Pid,
        ControllerKind::Lq => LoopController::Lq,
        ControllerKind::Lqg => LoopController::Lqg,
    }
}

/// The design's unstable speeds of `c` inside `[lo, hi]`, and its largest `|z|` there.
fn design_unstable(w: &WholeRotor, c: LoopController, (lo, hi): (f64, f64)) -> (Vec<f64>, f64) {
    let v = if c == LoopController::Pid {
        &w.pid
    } else {
        &w.lqg
    };
    let inside = |s: &f64| (lo..=hi).contains(s);
    let unstable = v
        .unstable_speeds_hz
        .iter()
        .copied()
        .filter(inside)
        .collect();
    let largest = (w.speeds_hz.iter().zip(&v.worst))
        .filter(|(s, _)| inside(s))
        .map(|(_, z)| *z)
        .fold(0.0, f64::max);
    (unstable, largest)
}

/// The speeds of `w`'s grid inside the ranges `ranges`.
fn grid_in(w: &WholeRotor, ranges: &[(f64, f64)]) -> Vec<f64> {
    (w.speeds_hz.iter().copied())
        .filter(|s| ranges.iter().any(|(a, b)| (*a..=*b).contains(s)))
        .collect()
}

fn agrees_with_the_design(file: &str) -> usize {
    let study = example(file);
    let speeds = report_speeds();
    let opts = RunupOptions {
        controllers: vec![ControllerKind::Pid, ControllerKind::Lqg],
        rate_factor: 40.0,
        ..RunupOptions::default()
    };
    let r: RunupStudy = study.runup_of_design(&speeds, &opts, |_, _| {}).unwrap();
    let w = (study.design(&speeds).unwrap().analyses.whole_rotor.as_ref()).unwrap();
    let range = (r.start_hz.min(r.end_hz), r.start_hz.max(r.end_hz));
    assert_eq!(r.runs.len(), 2, "{file}: {:?}", r.failed);
    for run in &r.runs {
        let kind = run.summary.controller;
        let c = loop_of(kind);
        let (want, largest) = design_unstable(w, c, range);
        let v = &run.verdict;
        assert_eq!(grid_in(w, &v.unstable_hz), want, "{file} {kind:?}: {v:?}");
        // Each range starts and ends at an unstable speed of the design's grid.
        for (a, b) in &v.unstable_hz {
            assert!(
                want.contains(a) && want.contains(b),
                "{file} {kind:?}: {a}-{b}"
            );
        }
        assert_eq!(v.largest_spectral_radius, largest, "{file} {kind:?}");
        assert!(!v.passed || want.is_empty(), "{file} {kind:?}");
        assert!(v.words().contains("whole flexible rotor"), "{}", v.words());
        // The report's run-up runs without the file's unbalance rejection, and says so.
        let rejection = study.spec.controller.radial.unbalance_rejection.is_some();
        assert_eq!(v.rejection_left_out, rejection, "{file}");
        let says = v
            .words()
            .contains("without the rotor file's unbalance-rejection filter");
        assert_eq!(says, rejection, "{file}: {}", v.words());
        for p in &run.summary.passed_critical_speeds_hz {
            assert!(!w.unstable_near(c, *p), "{file} {kind:?}: passed {p} Hz");
        }
        for a in r.api617.iter().filter(|a| a.controller == kind) {
            let design = w.unstable_near(c, a.critical_speed_hz);
            assert_eq!(a.loop_unstable, design, "{file} {kind:?} {a:?}");
        }
    }
    rows_beyond_the_run_are_not_read(&r)
}

/// An API 617 row of a crossing the run did not traverse (beyond its end) has no peak read
/// from the run; every row's `traversed` is its run's. Returns how many rows are beyond.
fn rows_beyond_the_run_are_not_read(r: &RunupStudy) -> usize {
    let mut beyond = 0;
    for a in &r.api617 {
        let run = (r.runs.iter())
            .find(|run| run.summary.controller == a.controller)
            .unwrap();
        let c = (run.summary.critical_speeds.iter())
            .find(|c| c.speed_hz == a.critical_speed_hz)
            .unwrap();
        assert_eq!(a.traversed, c.traversed, "{a:?}");
        if !a.traversed {
            assert!(a.peak.is_none() && a.check.is_none(), "{a:?}");
            beyond += 1;
        }
    }
    beyond
}

/// UFU: the design calls PID alone and PID + LQG unstable at every speed of 0-400 Hz.
#[test]
fn ufu_runup_stability_is_the_designs_whole_rotor() {
    // PID + LQG's forward crossing at 388 Hz lies beyond the run's 364 Hz end.
    assert!(agrees_with_the_design("ufu_amb_rig.toml") >= 1);
}

/// Seed: the design's PID alone is unstable from 15 Hz on its 5 Hz grid.
#[test]
fn seed_runup_stability_is_the_designs_whole_rotor() {
    agrees_with_the_design("seed_rotor.toml");
}

/// `simulate examples/seed_rotor.toml unbalance --speed 60` judges PID alone at 60 Hz on the
/// whole rotor: its verdict and spectral radius equal the design's at 60 Hz (a speed of the
/// design's grid; the simulation's own converged rotor, to 1e-9 in |z|: the same FE modes and
/// law, the convergence judged with the simulation's gain table), and the words say "at
/// 60.0 Hz", never "at rest".
#[test]
fn seed_unbalance_at_60_hz_is_judged_at_60_hz_on_the_whole_rotor() {
    let study = example("seed_rotor.toml");
    let scenario = ambrotor::sim::Scenario::Unbalance { speed_hz: 60.0 };
    let req = SimulationRequest {
        duration_s: Some(0.02),
        ..SimulationRequest::new(scenario, vec![ControllerKind::Pid])
    };
    let s = study.simulate(&req, |_, _, _| {}).unwrap();
    let run = &s.runs.0[0].summary;
    let speeds = report_speeds();
    let w = (study.design(&speeds).unwrap().analyses.whole_rotor.as_ref()).unwrap();
    let k = w.speeds_hz.iter().position(|&v| v == 60.0).unwrap();
    let l = run.loop_at_speed.as_ref().unwrap();
    assert_eq!(l.stable, !w.pid.unstable_speeds_hz.contains(&60.0), "{l:?}");
    let z = w.pid.worst[k];
    assert!(
        (l.spectral_radius - z).abs() <= 1e-9,
        "{} vs {z}",
        l.spectral_radius
    );
    let p = run.static_point.as_ref().unwrap();
    assert_eq!(p.spectral_radius, l.spectral_radius);
    assert!(!run.verdict.contains("at rest"), "{}", run.verdict);
    if !l.stable {
        assert!(run.verdict.contains("at 60.0 Hz"), "{}", run.verdict);
    }
}
