//! The Kalman filter's recovery search judged on the whole rotor as built
//! (`closedloop/design/recovery_whole.rs`: the rotor of the closed-loop crossings, at rest, at
//! the critical speeds and at the top of the speeds) against the design's whole-rotor verdict
//! (`closedloop/design/whole_rotor.rs`: the model converged in modes, every analysed speed).

use ambrotor::closedloop::Design;
use ambrotor::study::Study;
use std::path::Path;

/// The design of the example `path` over 0-400 Hz every 10 Hz (the verdicts' speeds).
fn design_of(path: &str) -> Design {
    let study = Study::load(Path::new(path)).unwrap();
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    study.design(&speeds).unwrap().clone()
}

/// The compressor with its LQ weight fixed at 1e5 (`[controller.lq] weight`; the search's own
/// choice once a 1036 Hz mode above the response grid was a target): no filter tried keeps
/// PID + LQG stable on the whole rotor as built (that LQ gain is not realisable through the
/// chain's delay and lags): the search keeps
/// the filter whose least damped growing pole is the least negatively damped of all it tried,
/// and that pole's damping at the top speed is the whole-rotor verdict's least damped pole
/// there, to 1e-3 relative (two reductions of one FE rotor, 12 and 28 plane modes: the
/// verdict's convergence tolerance).
#[test]
fn the_filter_kept_is_the_least_unstable_on_the_whole_rotor() {
    let text = std::fs::read_to_string("examples/compressor.toml").unwrap()
        + "\n[controller.lq]\nweight = 1e5\n";
    let spec = ambrotor::input::parse_rotor(&text, "compressor.toml").unwrap();
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let study = Study::new(spec);
    let d = study.design(&speeds).unwrap();
    let r = &d.synthesis.recovery;
    let kept = r
        .loop_check
        .whole_rotor
        .as_ref()
        .expect("judged on the whole rotor");
    assert_eq!(kept.speeds_hz.first(), Some(&0.0));
    assert_eq!(kept.speeds_hz.last(), Some(&400.0));
    assert!(!r.met && !r.loop_check.accepted(), "{:?}", r.unmet);
    assert!(r
        .unmet
        .as_ref()
        .unwrap()
        .contains("unstable on the whole rotor"));
    for t in &r.search {
        let w = t
            .loop_check
            .whole_rotor
            .as_ref()
            .expect("every candidate judged");
        assert_eq!(w.speeds_hz, kept.speeds_hz);
        assert!(!t.loop_check.accepted());
        assert!(
            t.loop_check.rejected_rank() <= r.loop_check.rejected_rank(),
            "σ_i {} α {}: {:?} beats the kept {:?}",
            t.recovery_current_a,
            t.min_decay_per_s,
            w.least_growing_damping,
            kept.least_growing_damping
        );
    }
    let v = d
        .analyses
        .whole_rotor
        .as_ref()
        .expect("whole-rotor verdicts");
    assert!(!v.lqg.stable);
    let p = v.lqg.least_damped.unwrap();
    assert_eq!(p.speed_hz, 400.0);
    let at_top = kept.least_growing_damping.last().unwrap().unwrap();
    assert!(
        (at_top - p.damping_ratio).abs() < 1e-3 * p.damping_ratio.abs(),
        "judge {at_top} vs verdict {}",
        p.damping_ratio
    );
}

/// On the example (the paper's rotor with its chain, sampled at 20 kHz) the filter the targets
/// pick is stable on the whole rotor too: the search keeps the filter it kept before it judged
/// the whole rotor (σ_i = 10^0.5 A at α = 2π · 35 1/s, the lowest rigid mode's angular
/// frequency), and the whole-rotor verdict over 0-400 Hz agrees.
#[test]
fn the_example_filter_is_stable_on_the_whole_rotor() {
    let d = design_of("examples/seed_rotor.toml");
    let r = &d.synthesis.recovery;
    assert!(r.met && r.loop_check.accepted(), "{:?}", r.unmet);
    assert!(r.loop_check.whole_rotor.as_ref().unwrap().stable);
    assert!((r.estimator.recovery_current_a - 10f64.sqrt()).abs() < 1e-9);
    let alpha = 2.0 * std::f64::consts::PI * 35.0;
    assert!((r.estimator.min_decay_per_s - alpha).abs() < 1e-3 * alpha);
    assert!(d.analyses.whole_rotor.as_ref().unwrap().lqg.stable);
}
