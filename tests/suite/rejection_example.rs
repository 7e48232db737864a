//! The seed example's run-up (its `[runup]`: 0 to 1.15 × the highest critical speed at
//! 40 Hz/s, the example's own ramp, not shortened) with and without its
//! `[controller.unbalance_rejection]`, under PID + LQ and PID + LQG: the library's nonlinear
//! rotor on its nonlinear AMBs, the notch filter run by the DSP's own code.

use ambrotor::fe::FeModel;
use ambrotor::input::load;
use ambrotor::sim::design::ControlDesign;
use ambrotor::sim::{ControllerKind, Controllers};
use ambrotor::study::rejection::{RejectionStudy, GAP_FRACTION, TARGET_REDUCTION_DB};

/// With rejection the run-up passes every critical speed in its range, the rotor within
/// [`GAP_FRACTION`] of the air gap; where the filter is fully active the 1× current is at least
/// [`TARGET_REDUCTION_DB`] below the run without it, and over the whole run (off bands
/// included) the 1× current of each AMB stays below its bias; the loop with the filter is
/// stable at every analysed speed (every 2 Hz where active).
#[test]
fn seed_example_runup_with_rejection_meets_its_targets() {
    let spec = load("examples/seed_rotor.toml").expect("example");
    assert!(spec.controller.radial.unbalance_rejection.is_some());
    let model = FeModel::new(&spec);
    for kind in [ControllerKind::Lq, ControllerKind::Lqg] {
        let campbell = ControlDesign::rotor_campbell(&spec, &model).expect("campbell");
        let c = Controllers::Designed(&campbell);
        let r = RejectionStudy::run_of(&spec, &model, c, kind, 1.0, |_, _| {}).expect("study");
        let whole: f64 = r
            .with
            .current_1x_a
            .iter()
            .zip(&r.bias_current_a)
            .map(|(i, b)| i.iter().fold(0.0f64, |m, v| m.max(*v)) / b.expect("bias"))
            .fold(0.0, f64::max);
        eprintln!(
            "{kind:?}: min reduction {:?} dB, 1× current / bias where active {:?}, whole run {whole:.3}, gap {:?}, passed {:?} of {:?} Hz",
            r.min_reduction_db,
            r.max_current_1x_over_bias,
            r.max_displacement_over_gap,
            r.with.passed_critical_speeds_hz,
            r.critical_speeds_hz
        );
        assert!(!r.critical_speeds_hz.is_empty());
        for c in &r.critical_speeds_hz {
            assert!(
                r.with.passed_critical_speeds_hz.contains(c),
                "{kind:?}: {c} Hz not passed"
            );
        }
        assert!(r.max_displacement_over_gap[1] <= GAP_FRACTION);
        assert!(r.min_reduction_db.expect("active") >= TARGET_REDUCTION_DB);
        assert!(r.max_current_1x_over_bias.expect("bias") < 1.0);
        assert!(whole < 1.0, "{kind:?}: 1× current {whole} × the bias");
        assert!(r.stable_with_filter, "{kind:?}: {}", r.verdict);
        assert!(r.met, "{kind:?}: {}", r.verdict);
    }
}
