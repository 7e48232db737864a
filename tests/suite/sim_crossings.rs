//! The critical speeds a simulation on its own judges passage on: per controller the crossings
//! of its closed-loop Campbell diagram with 1× on the loop as built (forward and backward, on
//! the whole rotor), inside the run's speed range, the same crossings `ambrotor design` gives;
//! the free-free rotor's own crossings (131, 206, 329 Hz for the example, a rotor with no
//! supports) are no speeds of the machine. A constant-speed run traverses none.

use ambrotor::closedloop::whole_campbell::{MachineCritical, REFINE_TOLERANCE_HZ};
use ambrotor::sim::passage::CriticalSource;
use ambrotor::sim::{ControllerKind, Scenario};
use ambrotor::study::{SimulationRequest, Study};

fn seed() -> Study {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed_rotor.toml");
    Study::new(ambrotor::input::load(&path).unwrap())
}

/// A 0.01 s run of `scenario` under `kinds` (the set-up is the whole run's: the crossings are
/// searched over the scenario's speed range, not the speeds the short run reaches).
fn short(
    study: &Study,
    scenario: Scenario,
    kinds: &[ControllerKind],
) -> ambrotor::study::SimulationStudy {
    let mut req = SimulationRequest::new(scenario, kinds.to_vec());
    req.duration_s = Some(0.01);
    study.simulate(&req, |_, _, _| {}).unwrap()
}

/// `got` equals `want` crossing by crossing: the same whirl and plane mode, the speed within
/// the refinement's tolerance (both are refined on the same loop from the same bracket until
/// the pole's damped frequency equals the speed to [`REFINE_TOLERANCE_HZ`]; with a slope
/// `df/dΩ` below 1/2 at every crossing here that bounds the speed to twice as much).
fn same_crossings(got: &[MachineCritical], want: &[MachineCritical], what: &str) {
    let speeds = |v: &[MachineCritical]| v.iter().map(|c| c.speed_hz).collect::<Vec<_>>();
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: {:?} vs {:?}",
        speeds(got),
        speeds(want)
    );
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g.speed_hz - w.speed_hz).abs() <= 2.0 * REFINE_TOLERANCE_HZ,
            "{what}: {} vs {} Hz",
            g.speed_hz,
            w.speed_hz
        );
        assert_eq!(
            (g.whirl, g.mode),
            (w.whirl, w.mode),
            "{what} at {} Hz",
            w.speed_hz
        );
    }
}

/// The simulation's closed-loop crossings of `kind` and the design's (`ambrotor design`'s
/// default 0-400 Hz, 41 speeds) inside a short run-up's speed range, under `kind` alone.
fn simulated_and_designed(
    kind: ControllerKind,
) -> (ambrotor::study::SimulationStudy, Vec<MachineCritical>) {
    let study = seed();
    let s = short(&study, Scenario::Runup, &[kind]);
    let (lo, hi) = (s.options.speed.start_hz, s.options.speed.end_hz);
    let speeds: Vec<f64> = (0..41).map(|i| 10.0 * i as f64).collect();
    let d = &study.design(&speeds).unwrap().analyses.critical;
    let list = if kind == ControllerKind::Pid {
        &d.pid
    } else {
        &d.lqg
    };
    let want = (list.iter())
        .filter(|c| (lo..=hi).contains(&c.speed_hz))
        .copied()
        .collect();
    (s, want)
}

/// The crossings the simulation searched.
fn searched(s: &ambrotor::study::SimulationStudy) -> &ambrotor::closedloop::MachineCriticals {
    (s.simulation.design.critical.as_ref()).expect("no closed-loop crossings searched")
}

/// The example's run-up under PID alone, simulated on its own (it designs its controller
/// itself): its critical speeds are PID alone's closed-loop crossings of `ambrotor design`
/// (the default 0-400 Hz, 41 speeds) inside the run's 0-378 Hz, the seven of them (34.4 B,
/// 35.5 F, 79.7 B, 90.4 F, 162.7 B, 234.6 F, 336.0 B Hz), every one named closed-loop; no
/// rotor-only crossing is kept for this free-free rotor. On the rotor-only crossings the run
/// would judge 131, 206 and 329 Hz.
#[test]
fn a_simulation_on_its_own_judges_the_design_s_closed_loop_crossings() {
    let (s, want) = simulated_and_designed(ControllerKind::Pid);
    let m = searched(&s);
    assert_eq!(want.len(), 7, "{want:?}");
    same_crossings(&m.pid, &want, "PID alone");
    assert!(m.rotor_only_hz.is_empty(), "{:?}", m.rotor_only_hz);
    let (list, from) = ambrotor::sim::passage::critical_speeds(&s.simulation, ControllerKind::Pid);
    assert_eq!(from, CriticalSource::ClosedLoop);
    let got: Vec<f64> = list.iter().map(|c| c.0).collect();
    assert_eq!(got, want.iter().map(|c| c.speed_hz).collect::<Vec<_>>());
    assert!(list.iter().all(|c| c.1.is_some() && c.2.is_some()));
}

/// PID + LQG, simulated on its own: its crossings are those of the loop the DSP runs, the gain
/// table of the simulation's schedule (LQ gain and one-step predictor every 19.9 Hz, read
/// linearly between them) where `design` reads its own table (every 10 Hz): the same nine
/// crossings in 0-378 Hz, each of the same whirl and plane mode, at speeds within 0.05 Hz of
/// the design's (the 0.1 Hz the outputs print them to; the two tables' interpolation moves
/// them by up to 0.02 Hz here).
#[test]
fn pid_lqg_simulated_on_its_own_has_the_design_s_crossings_to_print_precision() {
    let (s, want) = simulated_and_designed(ControllerKind::Lqg);
    let m = searched(&s);
    assert!(m.pid.is_empty(), "PID alone was not asked for");
    assert_eq!(want.len(), 9);
    assert_eq!(m.lqg.len(), want.len(), "{:?}", m.lqg);
    for (g, w) in m.lqg.iter().zip(want) {
        assert!(
            (g.speed_hz - w.speed_hz).abs() <= 0.05,
            "{} vs {} Hz",
            g.speed_hz,
            w.speed_hz
        );
        assert_eq!((g.whirl, g.mode), (w.whirl, w.mode), "at {} Hz", w.speed_hz);
    }
}

/// A constant-speed run (unbalance at 350 Hz) traverses no critical speed: none is searched,
/// none is listed, none passed, and its source is still the closed loop (not the rotor-only
/// crossings it was judged on before).
#[test]
fn a_constant_speed_run_passes_no_critical_speed() {
    let study = seed();
    let s = short(
        &study,
        Scenario::Unbalance { speed_hz: 350.0 },
        &[ControllerKind::Pid],
    );
    let run = &s.runs.0[0].summary;
    assert!(run.passed_critical_speeds_hz.is_empty());
    assert!(run.critical_speeds.is_empty(), "{:?}", run.critical_speeds);
    assert_eq!(run.critical_speeds_from, CriticalSource::ClosedLoop);
}
