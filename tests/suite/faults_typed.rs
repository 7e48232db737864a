//! The library's errors are typed: each bad request or input below is refused with the variant
//! that names what failed, its value and the limit (fields a front end can read, Python's
//! exception attributes among them), and with a message an engineer reads. The fields are
//! compared with the request that was made (exactly: they are that request's values) and the
//! sizes with their closed forms.

use crate::common::{model, shaft};
use ambrotor::closedloop::DesignError;
use ambrotor::control::{zoh_with_delays, Controller, ControllerError};
use ambrotor::input::limits::{simulation_steps, SimulationSizeError, MAX_SIMULATION_STEPS};
use ambrotor::input::{parse_rotor, ControllerLaw, RotorFileError};
use ambrotor::modal::{Campbell, ModalError, ModalOptions, PlaneModes};
use ambrotor::sim::{SignalChain, SimError};
use ambrotor::statespace::StateSpace;
use ambrotor::study::stability::StabilityOptions;
use ambrotor::study::{RunupOptions, Study, StudyError};
use faer::Mat;

const BEAM: &str = "shear = true\nrotary_inertia = true\ngyroscopic = true";

/// Speeds that do not increase, or are not finite, are refused as such by the Campbell diagram.
#[test]
fn campbell_speeds_are_refused_by_kind() {
    let m = model(&shaft(1.0, 0.05, 10, BEAM, ""));
    let opts = ModalOptions::default();
    let e = Campbell::compute(&m, &[0.0, 100.0, 50.0], &opts, None).unwrap_err();
    assert!(matches!(e, ModalError::SpeedsNotIncreasing), "{e:?}");
    assert!(e.to_string().contains("speeds must increase"), "{e}");
    let e = Campbell::compute(&m, &[0.0, f64::NAN], &opts, None).unwrap_err();
    assert!(matches!(e, ModalError::SpeedsNotFinite), "{e:?}");
    let e = Campbell::compute(&m, &[], &opts, None).unwrap_err();
    assert!(matches!(e, ModalError::SpeedsNotFinite), "{e:?}");
}

/// All the plane modes of a model just above the dense limit: refused with its DOF (2 per node
/// in a plane: 2 (2100 + 1) = 4202), the limit and the memory of the three dense matrices,
/// 3 × 8 n² bytes (the same expression, so equal to round-off); and more modes than the
/// partial solver's subspace holds (2 count + 8 vectors ≤ n/2) with the count and the DOF.
#[test]
fn modal_sizes_are_refused_with_the_size_and_the_limit() {
    let big = model(&shaft(1.0, 0.05, 2100, BEAM, ""));
    match PlaneModes::new(&big) {
        Err(
            e @ ModalError::TooLarge {
                dof,
                gigabytes,
                limit,
            },
        ) => {
            assert_eq!(dof, 4202);
            assert_eq!(limit, 4000);
            let closed = 24.0 * 4202.0f64.powi(2) / 1e9;
            assert!((gigabytes - closed).abs() <= 1e-12 * closed, "{gigabytes}");
            let msg = e.to_string();
            assert!(msg.contains("4202") && msg.contains("0.4 GB"), "{msg}");
            assert!(msg.contains("ask for the lowest modes"), "{msg}");
        }
        other => panic!("expected TooLarge, got {:?}", other.map(|p| p.len())),
    }
    let small = model(&shaft(1.0, 0.05, 10, BEAM, ""));
    match PlaneModes::lowest_partial(&small, 10) {
        Err(e @ ModalError::TooManyForPartial { count: 10, dof: 22 }) => {
            assert!(e.to_string().contains("10 modes of 22 DOF"), "{e}");
        }
        other => panic!(
            "expected TooManyForPartial, got {:?}",
            other.map(|p| p.len())
        ),
    }
}

/// A simulation longer than the step limit names both inputs, the steps they make (their
/// product) and the limit; a duration that is not positive is refused as such.
#[test]
fn simulation_size_is_typed() {
    match simulation_steps(1e9, 1e4) {
        Err(SimulationSizeError::TooManySteps {
            duration_s,
            sample_rate_hz,
            steps,
            limit,
        }) => {
            assert_eq!((duration_s, sample_rate_hz), (1e9, 1e4));
            assert_eq!(steps, 1e13);
            assert_eq!(limit, MAX_SIMULATION_STEPS);
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    assert_eq!(
        simulation_steps(-1.0, 1e4),
        Err(SimulationSizeError::Duration(-1.0))
    );
    let e = SimError::from(simulation_steps(0.0, 1e4).unwrap_err());
    assert!(
        e.to_string().contains("positive number of seconds, got 0"),
        "{e}"
    );
}

/// The example's signal chain with a negative delay on one axis, or no sample rate, is refused
/// naming the axis, the key and the value; a run-up at a ramp rate factor of zero names the
/// factor.
#[test]
fn chain_and_runup_values_are_refused_with_the_key() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed_rotor.toml");
    let spec = ambrotor::input::load(&path).unwrap();
    let mut chain = SignalChain::from_spec(&spec).unwrap();
    chain.axes[2].delay_s = -1e-6;
    match chain.check() {
        Err(
            e @ ControllerError::BadChainValue {
                axis: 2,
                key: "delay_s",
                value,
                ..
            },
        ) => {
            assert_eq!(value, -1e-6);
            let msg = e.to_string();
            assert!(msg.contains("axis 2: controller.chain.delay_s must be finite and ≥ 0"));
            assert!(msg.contains("-0.000001"), "{msg}");
        }
        other => panic!("expected BadChainValue, got {other:?}"),
    }
    let e = SignalChain::ideal(0.0).check().unwrap_err();
    assert!(
        matches!(e, ControllerError::SampleRate { value } if value == 0.0),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "the sample rate must be positive, got 0 Hz");

    let study = Study::new(spec);
    let opts = RunupOptions {
        rate_factor: 0.0,
        ..RunupOptions::default()
    };
    match study.runup(&opts, |_, _| {}) {
        Err(StudyError::Sim(SimError::BadValue { what, value, .. })) => {
            assert_eq!((what, value), ("the run-up's rate factor", 0.0));
        }
        other => panic!("expected BadValue, got {:?}", other.err()),
    }
}

/// A state-space law whose `b` is shorter than its order, a stack of no blocks, and fewer
/// input delays than inputs: each refused with the sizes.
#[test]
fn controller_shapes_are_refused_with_the_sizes() {
    let law = ControllerLaw::StateSpace {
        a: vec![vec![-1.0, 0.0], vec![0.0, -2.0]],
        b: vec![1.0],
        c: vec![1.0, 1.0],
        d: 0.0,
    };
    let pid = crate::common::paper_example().controller.pid;
    let e = Controller::new(&law, &pid, 1.0).unwrap_err();
    assert_eq!(e, ControllerError::StateSpaceShape { order: 2 });
    assert!(
        e.to_string().contains("a must be 2×2, b and c of 2 values"),
        "{e}"
    );
    let e = ambrotor::control::block_diagonal(&[]).unwrap_err();
    assert_eq!(e, ControllerError::NoBlocks);
    let sys = StateSpace::new(
        Mat::from_fn(1, 1, |_, _| -1.0),
        Mat::from_fn(1, 2, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 2),
        None,
    )
    .unwrap();
    let e = zoh_with_delays(&sys, 1e-4, &[0.0]).unwrap_err();
    assert_eq!(
        e,
        ControllerError::Delays {
            delays: 1,
            inputs: 2
        }
    );
}

/// The API 617 Level I analysis of a file without `[operating]` (the example) names the key it
/// needs, before any computation.
#[test]
fn level_one_analysis_names_the_missing_key() {
    let spec = parse_rotor(&crate::common::paper_example_text(), "seed_rotor.toml").unwrap();
    assert!(spec.operating.is_none());
    let study = Study::new(spec);
    match study.stability(&StabilityOptions::default()) {
        Err(StudyError::Design(e @ DesignError::Needs { .. })) => {
            assert_eq!(
                e.to_string(),
                "the Level I analysis needs [operating] max_speed_hz (the maximum continuous speed)"
            );
        }
        other => panic!("expected Needs, got {:?}", other.err()),
    }
    assert_eq!(study.computations().design, 0);
}

/// A per-AMB transfer law whose input gain overflows (numerator 1e300): the input stage reads
/// it (every key is valid), the control stage refuses it when the file is loaded, at the line
/// and column of its `kind` value and the override's table, as the input stage names a key.
#[test]
fn an_unrealisable_law_is_refused_by_the_control_stage_at_its_kind() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/compressor.toml");
    let transfer = "kind = \"transfer\"\nnumerator = [1e300, 1e300]\ndenominator = [1.0, 1e10]\n";
    let text = format!(
        "{}\n[controller.amb.AMB2]\n{transfer}",
        std::fs::read_to_string(path).unwrap()
    );
    let line = 1
        + text
            .lines()
            .position(|l| l == "[controller.amb.AMB2]")
            .unwrap()
        + 1;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("c.toml");
    std::fs::write(&file, &text).unwrap();
    assert!(ambrotor::input::load(&file).is_ok());
    match Study::load(&file).map(|_| ()) {
        Err(StudyError::Input(RotorFileError::Invalid {
            file: f,
            line: l,
            column,
            key,
            reason,
        })) => {
            assert_eq!(f, file.display().to_string());
            assert_eq!((l, column), (line, 8), "the value of `kind = ...`");
            assert_eq!(key, "controller.amb.AMB2");
            assert!(
                reason.starts_with("this law cannot be realised"),
                "{reason}"
            );
        }
        other => panic!("expected the law refused at its table, got {other:?}"),
    }
}
