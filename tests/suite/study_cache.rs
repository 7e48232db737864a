//! The study computes each stage once per set of inputs (counted, not timed), shares its
//! results between threads, and a PID-only simulation designs no LQ gain or Kalman filter while
//! its PID is bit for bit the full design's.

use ambrotor::closedloop::design;
use ambrotor::modal::ModalOptions;
use ambrotor::sim::{ControlDesign, ControllerKind, SignalChain, Simulation};
use ambrotor::study::{Computations, Study};
use std::sync::Arc;

const EXAMPLE: &str = "examples/seed_rotor.toml";

fn summary_json(s: &Study, speeds: &[f64]) -> serde_json::Value {
    serde_json::to_value(s.design_summary(speeds).unwrap()).unwrap()
}

/// A second `design` over the same speeds computes nothing and returns the same design;
/// another grid is another design (not the first one returned), which reuses the critical
/// speeds' Campbell diagram when its top speed is the same. The study's design is the free
/// function's bit for bit (same stages, same inputs).
#[test]
fn a_design_is_computed_once_per_speed_grid() {
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    assert_eq!(s.computations(), Computations::default());
    let a_speeds = [0.0, 200.0, 400.0];
    let a = s.design(&a_speeds).unwrap() as *const _;
    let after_one = s.computations();
    assert_eq!(
        (after_one.design, after_one.campbell, after_one.erom),
        (1, 1, 1)
    );
    assert!(std::ptr::eq(a, s.design(&a_speeds).unwrap()));
    assert_eq!(
        s.computations(),
        after_one,
        "a second call computed something"
    );

    let b_speeds = [0.0, 100.0, 400.0];
    let b = s.design(&b_speeds).unwrap();
    assert!(!std::ptr::eq(a, b));
    assert_eq!(b.analyses.campbell_pid[1].speed_hz, 100.0);
    let after_two = s.computations();
    assert_eq!((after_two.design, after_two.campbell), (2, 1));
    assert_eq!(s.design_speeds_hz(), Some(&a_speeds[..]));

    // Every user of the critical speeds sees the same numbers: both designs and the free
    // function on the same rotor.
    let (spec, model) = (&s.spec, s.model());
    let free = design(spec, model, &a_speeds).unwrap();
    let study = s.design(&a_speeds).unwrap();
    assert_eq!(
        free.synthesis.critical_speeds_hz,
        study.synthesis.critical_speeds_hz
    );
    assert_eq!(
        b.synthesis.critical_speeds_hz,
        study.synthesis.critical_speeds_hz
    );
    assert_eq!(free.synthesis.gains, study.synthesis.gains);
    let free_json = serde_json::to_value(ambrotor::study::DesignSummary::new(&spec.name, &free));
    assert_eq!(free_json.unwrap(), summary_json(&s, &a_speeds));
    assert_eq!(s.computations().design, 2);
}

/// A study is `Sync` and `Send`: threads share it and get one result per set of inputs.
#[test]
fn a_study_is_shared_between_threads() {
    fn shared<T: Sync + Send>(_: &T) {}
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    shared(&s);
    let opts = ModalOptions::default();
    let first = s.modes(0.0, &opts).unwrap();
    let got: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|_| scope.spawn(|| s.modes(0.0, &opts).unwrap()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(got.iter().all(|m| Arc::ptr_eq(m, &first)));
    assert_eq!(s.computations().modes, 1);
}

/// A PID-only design makes no LQ weight, LQ gain or Kalman filter (each listed as not asked
/// for), and its PID law, plant schedule, critical speeds and end speed are the full design's,
/// bit for bit; its simulation builds the PID controller and refuses the others.
#[test]
fn a_pid_run_designs_no_lq_or_kalman_filter() {
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    let (spec, model) = (&s.spec, s.model());
    let chain = SignalChain::from_spec(spec).unwrap();
    let both = [ControllerKind::Lq, ControllerKind::Lqg];
    let campbell = s.rotor_campbell().unwrap();
    let full =
        ControlDesign::with_controllers(spec, model, &campbell, None, 20.0, &chain, &both).unwrap();
    let pid =
        ControlDesign::with_controllers(spec, model, &campbell, None, 20.0, &chain, &[]).unwrap();
    for kind in [ControllerKind::Lq, ControllerKind::Lqg] {
        let f = pid.check(kind).unwrap_err();
        assert_eq!(f.stage, "not asked for", "{f}");
        assert!(full.check(kind).is_ok(), "the full design failed {kind:?}");
    }
    assert!(pid.lq_weight.is_nan());
    assert!(pid.recovery.search.is_empty());
    assert_eq!(pid.critical_speeds_hz, full.critical_speeds_hz);
    assert_eq!(pid.end_hz, full.end_hz);
    assert_eq!(pid.a_c, full.a_c);
    assert_eq!(pid.b_c, full.b_c);
    assert_eq!(pid.c_c, full.c_c);
    assert_eq!(pid.d_c, full.d_c);
    assert_eq!(pid.schedule.len(), full.schedule.len());
    for (p, f) in pid.schedule.iter().zip(&full.schedule) {
        assert_eq!(
            (p.speed_hz, &p.a_p, &p.b_i, &p.c_p),
            (f.speed_hz, &f.a_p, &f.b_i, &f.c_p)
        );
    }
    let sim = Simulation::for_controllers(spec, model, chain, &[ControllerKind::Pid]).unwrap();
    assert!(sim.controller(ControllerKind::Pid).is_ok());
    assert!(sim.controller(ControllerKind::Lqg).is_err());
}

/// A lead-lag tuning that finds no rigid modes at the targets says which gains it ended with
/// and where the loop's poles were then, or that they could not be computed (rigid-mode
/// targets far above what the lead-lag reaches: 2000 and 2100 Hz on the example).
#[test]
fn a_failed_tuning_names_its_last_gains_and_the_poles() {
    let text = std::fs::read_to_string(EXAMPLE).unwrap().replace(
        "[controller.pid]\n",
        "[controller.pid]\nrigid_targets_hz = [2000.0, 2100.0]\n",
    );
    let spec = ambrotor::input::parse_rotor(&text, "targets.toml").unwrap();
    let model = ambrotor::fe::FeModel::new(&spec);
    let erom = ambrotor::erom::Erom::identify_checked(&spec, &model).unwrap();
    let err = ambrotor::closedloop::Designer::new(&spec, &erom, &spec.controller.design)
        .err()
        .expect("the tuning reached 2000 Hz")
        .to_string();
    assert!(
        err.contains("with the gains [") && err.contains("A/m"),
        "{err}"
    );
    assert!(err.contains("poles at rest: "), "{err}");
    assert!(err.contains("controller.pid"), "no way out named: {err}");
}

/// `modes --amb` and `campbell --amb` close the loop with the design's controllers: the study's
/// one synthesis (no design's analyses, no synthesis of their own), so that the controller
/// they recommend and the LQ weight and Kalman filter they close the loop with are those of
/// `ambrotor design`; the design computed afterwards reuses that synthesis (counted once).
#[test]
fn the_loop_on_the_ambs_takes_the_designs_synthesis() {
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    let speeds = ambrotor::study::design_grid_covering(100.0);
    assert_eq!(speeds, ambrotor::study::stability::design_speeds_hz());
    let amb = s.amb_campbell(&[100.0], None, false).unwrap();
    let c = s.computations();
    assert_eq!((c.synthesis, c.design), (1, 0), "{c:?}");
    let d = s.design(&speeds).unwrap();
    assert_eq!(s.computations().synthesis, 1);
    let recommended = ambrotor::closedloop::VibrationDesign::of_synthesis(&d.synthesis).recommended;
    assert_eq!(amb.campbell.controller, recommended);
    // PID alone asked of a fresh study takes only the tuning: no synthesis.
    let fresh = Study::load(EXAMPLE.as_ref()).unwrap();
    let pid = ambrotor::closedloop::LoopController::Pid;
    let p = fresh.amb_campbell(&[100.0], Some(pid), false).unwrap();
    assert_eq!(fresh.computations().synthesis, 0);
    assert_eq!(p.campbell.controller, pid);
    // Its loop is the design's PID loop: the same poles on the whole rotor, bit for bit.
    let with_design = s.amb_campbell(&[100.0], Some(pid), false).unwrap();
    assert_eq!(
        p.campbell.points[0].max_real,
        with_design.campbell.points[0].max_real
    );
}
