//! The simulation runs a study's design ([`ControlDesign::of_design`]): the controllers it
//! builds from the design's PID gains, LQ weight and noise model equal the ones it would design
//! itself (same law, same gains to round-off), it computes no design and no Campbell diagram
//! of its own, and its critical speeds are the design's closed-loop crossings per controller,
//! of which a constant-speed run traverses none.

use ambrotor::sim::passage::CriticalSource;
use ambrotor::sim::{ControlDesign, ControllerKind, Scenario, SignalChain, Simulation};
use ambrotor::study::Study;
use faer::Mat;

const EXAMPLE: &str = "examples/seed_rotor.toml";

/// The report's speeds (`--speeds 0:400:81`).
fn report_speeds() -> Vec<f64> {
    (0..81).map(|i| 400.0 * i as f64 / 80.0).collect()
}

/// `‖a − b‖_F / ‖b‖_F` (0 when both are zero).
fn relative(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let d = (a - b).norm_l2();
    let n = b.norm_l2();
    if n == 0.0 {
        d
    } else {
        d / n
    }
}

/// The design's controllers as the DSP runs them equal the simulation's own design of them:
/// the same DSP law bit for bit (the same PID gains), the same LQ weight (a power of ten
/// chosen at the same critical speeds) and Kalman noise model (the design judged its recovery
/// on the file's sampled loop, which is the simulation's), and the schedule's LQ and Kalman
/// gains within 1e-9 relative. The two critical-speed diagrams are on different grids (the
/// design's top speed, the simulation's 1.05 × the highest retained mode), so the crossings
/// differ by round-off of the refinement (measured 9e-12 relative), and so do the end speed
/// and the schedule's speeds; 1e-9 leaves that a margin of 100 and still fails a gain of
/// another weight, filter or sample rate by orders of magnitude.
#[test]
fn the_designs_controllers_are_the_simulations_own() {
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    let speeds = report_speeds();
    let d = s.design(&speeds).unwrap();
    let (spec, model) = (&s.spec, s.model());
    let chain = SignalChain::from_spec(spec).unwrap();
    let kinds = [ControllerKind::Lq, ControllerKind::Lqg];
    let erom = s.erom().unwrap();
    let of = ControlDesign::of_design(spec, erom, d, None, 20.0, &chain, &kinds).unwrap();
    let campbell = s.rotor_campbell().unwrap();
    let own = ControlDesign::with_controllers(spec, model, &campbell, None, 20.0, &chain, &kinds)
        .unwrap();
    assert!(of.failures.is_empty(), "{:?}", of.failures);
    assert_eq!(of.a_c, own.a_c);
    assert_eq!((&of.b_c, &of.c_c, &of.d_c), (&own.b_c, &own.c_c, &own.d_c));
    assert_eq!(of.lq_weight, own.lq_weight);
    assert_eq!(of.lq_weight, d.synthesis.weight.weight);
    assert_eq!(of.recovery.estimator, own.recovery.estimator);
    assert_eq!(of.recovery.estimator, d.synthesis.recovery.estimator);
    assert_eq!(of.critical_speeds_hz.len(), own.critical_speeds_hz.len());
    for (a, b) in of.critical_speeds_hz.iter().zip(&own.critical_speeds_hz) {
        assert!((a / b - 1.0).abs() < 1e-10, "{a} against {b}");
    }
    assert!((of.end_hz / own.end_hz - 1.0).abs() < 1e-10);
    assert_eq!(of.schedule.len(), own.schedule.len());
    for (p, q) in of.schedule.iter().zip(&own.schedule) {
        assert!(relative(&p.k, &q.k) < 1e-9, "K at {} Hz", p.speed_hz);
        assert!(relative(&p.l, &q.l) < 1e-9, "L at {} Hz", p.speed_hz);
        assert!(relative(&p.a_p, &q.a_p) < 1e-9, "A_p at {} Hz", p.speed_hz);
    }
    let machine = of.critical.as_ref().expect("the design's crossings");
    assert_eq!(machine.pid, d.analyses.critical.pid);
    assert!(own.critical.is_none());
}

/// A constant-speed run under the design's controllers reaches the closed-loop crossings
/// around its speed and traverses none, so it passes none; a PID run builds no LQ or Kalman
/// gain from the design.
#[test]
fn a_constant_speed_run_of_the_design_passes_no_crossing() {
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    let d = s.design(&report_speeds()).unwrap();
    let (spec, model) = (&s.spec, s.model());
    let chain = SignalChain::from_spec(spec).unwrap();
    let kinds = [ControllerKind::Pid];
    let mut sim =
        Simulation::of_design(spec, model, (s.erom().unwrap(), d), chain, &kinds).unwrap();
    assert!(sim.controller(ControllerKind::Lqg).is_err());
    assert!(sim.design.lq_weight.is_nan());
    // 162.66 Hz is PID alone's backward crossing of the third plane mode: 160 Hz is in its band.
    let mut opt = sim.options(Scenario::Unbalance { speed_hz: 160.0 });
    opt.duration_s = 0.05;
    let mut ctrl = sim.controller(ControllerKind::Pid).unwrap();
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).unwrap();
    let summary = sim.summary(ControllerKind::Pid, &opt, &r);
    assert_eq!(summary.critical_speeds_from, CriticalSource::ClosedLoop);
    assert!(!summary.critical_speeds.is_empty(), "{summary:?}");
    for c in &summary.critical_speeds {
        assert!(!c.traversed && !c.passed && c.not_passed.is_none(), "{c:?}");
        assert!(
            d.analyses
                .critical
                .pid
                .iter()
                .any(|m| m.speed_hz == c.speed_hz),
            "{} Hz is none of the design's PID crossings",
            c.speed_hz
        );
    }
    assert!(summary.passed_critical_speeds_hz.is_empty());
}
