//! The notch and low-pass remedies of PID + LQG (`closedloop/design/lqg_remedy.rs`): each
//! filter tried is written into the rotor file and PID + LQG designed again with it, judged on
//! the converged whole rotor with the file's chain, as the verdict is.

use crate::notch_remedy::{as_built, speeds};
use ambrotor::closedloop::LoopController;
use ambrotor::study::Study;

/// The flywheel with PID alone's checked notches (`reference/flywheel_notched.toml`): PID alone
/// is stable as built, PID + LQG drives its third elastic mode (plane mode 5) unstable. The
/// remedy searches both filters for PID + LQG on that mode, on the loop as built: no notch
/// set and no low-pass tried makes it stable (each trial's least damped pole still grows, or
/// with a low corner a mode it must keep), and the verdict says so in words, names the filters
/// as searched with the gains designed again, and no longer as "not tried".
#[test]
fn the_lqg_filters_are_searched_on_the_flywheel() {
    let study = Study::new(as_built("tests/suite/reference/flywheel_notched.toml"));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(w.pid.stable && !w.lqg.stable);
    let r = w
        .remedies
        .iter()
        .find(|r| r.controller == LoopController::Lqg)
        .expect("a remedy for PID + LQG");
    let notch = r.notch.as_ref().expect("notch filters tried for PID + LQG");
    let modes: Vec<usize> = notch.modes.iter().map(|m| m.mode).collect();
    assert!(modes.contains(&5), "{modes:?}");
    let low_pass = r.low_pass.as_ref().expect("low-passes tried for PID + LQG");
    let line = w.verdict_line(&w.lqg);
    eprintln!("{line}");
    match (&notch.checked, &low_pass.checked) {
        (None, None) => {
            let p = notch.closest.expect("the closest notch set's growing pole");
            assert!(p.damping_ratio < 0.0 && p.mode.is_some(), "{p:?}");
            assert!(line.contains("no notch filter on mode 5"), "{line}");
            assert!(line.contains("no low-pass between"), "{line}");
        }
        _ => assert!(line.contains("(checked"), "{line}"),
    }
    assert!(line.contains("designed again"), "{line}");
    assert!(!line.contains("a notch or low-pass at"), "{line}");
    assert_eq!(r.untried_filter(), None);
}

/// The flywheel (`reference/flywheel_spillover.toml`): PID + LQG drives plane modes 4 to 6
/// unstable. Its low-pass search's first trial, the corner PID alone's search checks (674.8 Hz,
/// Butterworth), with PID + LQG designed again on the law with it, is stable at every design
/// speed on the whole rotor, but keeps less than [`RIGID_DAMPING_KEPT`] of the rigid modes'
/// least damping ratio (found 0.356 against 0.472), so it is not named as checked.
#[test]
fn the_flywheels_lqg_is_stable_with_the_pids_low_pass_but_less_damped() {
    const RIGID_DAMPING_KEPT: f64 = 0.8;
    let study = Study::new(as_built("tests/suite/reference/flywheel_spillover.toml"));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(!w.lqg.stable);
    let r = w
        .remedies
        .iter()
        .find(|r| r.controller == LoopController::Lqg)
        .unwrap();
    let lp = r.low_pass.as_ref().expect("low-passes tried for PID + LQG");
    let first = &lp.trials[0];
    eprintln!("{first:?}, without it {}", lp.rigid_damping_ratio);
    assert!((first.low_pass.frequency_hz - 674.8).abs() < 0.05);
    assert!(first.worst.is_none(), "{first:?}");
    let rigid = first.rigid_damping_ratio.expect("stable at every speed");
    assert!(rigid > 0.0 && rigid < RIGID_DAMPING_KEPT * lp.rigid_damping_ratio);
    assert!(first.kept_mode_fails && lp.checked.is_none());
}

/// With that low-pass in the file (`reference/flywheel_low_pass.toml`), the design (its weight
/// and recovery searched again) calls PID + LQG stable on the whole rotor as built, and so does
/// the independent loop: the exported DSP controllers closed around the numpy FE rotor
/// (`reference/remedy_lqg_loop.py`, fixture `tests/fixtures/remedy_lqg_flywheel.json`), largest
/// |z| below 1 at every grid speed of the export (0-275 Hz). At each of them the least damped
/// pole of ambrotor's PID + LQG as the DSP runs it there equals the fixture's to 1 % in
/// frequency and 1e-3 in damping ratio (the tolerances for the whole-rotor loop).
#[test]
fn the_low_pass_makes_the_flywheels_lqg_stable_on_the_independent_loop() {
    use ambrotor::closedloop::modal_plant::ModalRotor;
    use ambrotor::closedloop::whole_rotor::grows;
    use ambrotor::closedloop::Designer;
    let fx: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/fixtures/remedy_lqg_flywheel.json").unwrap(),
    )
    .unwrap();
    let lqg = &fx["controllers"]["lqg"];
    let rows = lqg["per_speed"].as_array().unwrap();
    assert!(rows.iter().all(|r| r["radius"].as_f64().unwrap() < 1.0));
    let study = Study::new(as_built("tests/suite/reference/flywheel_low_pass.toml"));
    let d = study.design(&speeds()).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(w.lqg.stable, "{}", w.verdict_line(&w.lqg));
    let spec = &study.spec;
    let designer = Designer::of_synthesis(spec, study.erom().unwrap(), &d.synthesis).unwrap();
    let (weight, est) = (d.synthesis.weight.weight, d.synthesis.recovery.estimator);
    let rotor = ModalRotor::new(study.model(), w.plane_modes, spec.erom.damping_ratio).unwrap();
    let nyquist = 0.5 * fx["controllers"]["lqg"]["sample_rate_hz"].as_f64().unwrap();
    for row in rows {
        let s = row["speed_hz"].as_f64().unwrap();
        let ctrl = designer.lqg_loop_controller(s, weight, &est).unwrap();
        let poles = designer.poles_with(Some(&rotor), s, &ctrl).unwrap();
        assert!(!poles.iter().any(grows), "at {s} Hz");
        let ours = poles
            .iter()
            .filter(|p| p.frequency_hz > 0.0 && p.frequency_hz < nyquist)
            .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
            .unwrap();
        let theirs = &row["least_damped"];
        let (f, z) = (
            theirs["frequency_hz"].as_f64().unwrap(),
            theirs["damping_ratio"].as_f64().unwrap(),
        );
        eprintln!("at {s:.2} Hz: ours {ours:?}, reference {f} Hz, {z}");
        assert!((ours.frequency_hz / f - 1.0).abs() < 0.01, "at {s} Hz");
        assert!((ours.damping_ratio - z).abs() < 1e-3, "at {s} Hz");
    }
}
