//! A rotor file without structural damping: its undamped elastic modes are decided by the
//! damping it leaves out, and the verdict says so. The supercritical shaft of
//! `reference/long_shaft.toml` (state-space PID on a 10 kHz DSP loop): undamped, its loop as
//! built leaves an elastic mode at ζ ≈ −0.0016; with `[erom] damping_ratio = 0.002` the same
//! loop is stable, its least damped pole at about 0.002 − 0.0016 (modal damping adds to the
//! loop's to first order; 2e-4 allows the second-order coupling of the loop with the damping).

use ambrotor::study::stability::design_speeds_hz;
use ambrotor::study::Study;

const SHAFT: &str = "tests/suite/reference/long_shaft.toml";

fn pid_on_rotor(text: &str) -> (bool, f64, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long_shaft.toml");
    std::fs::write(&path, text).unwrap();
    let study = Study::load(&path).unwrap();
    let design = study.design(&design_speeds_hz()).unwrap();
    let whole = design.analyses.whole_rotor.as_ref().unwrap();
    let least = whole.pid.least_damped.unwrap();
    (
        whole.pid.stable,
        least.damping_ratio,
        whole.verdict_line(&whole.pid),
    )
}

#[test]
fn an_undamped_rotor_is_told_the_damping_it_leaves_out() {
    let text = std::fs::read_to_string(SHAFT).unwrap();
    let (stable, zeta, words) = pid_on_rotor(&text);
    assert!(!stable, "{words}");
    assert!((-0.005..0.0).contains(&zeta), "{zeta}");
    assert!(words.contains("[erom] damping_ratio = 0"), "{words}");
    let damped = format!("{text}\n[erom]\ndamping_ratio = 0.002\n");
    let (stable_d, zeta_d, words_d) = pid_on_rotor(&damped);
    assert!(stable_d, "{words_d}");
    assert!(!words_d.contains("damping_ratio = 0)"), "{words_d}");
    assert!(
        (zeta_d - (0.002 + zeta)).abs() < 2e-4,
        "undamped {zeta}, damped {zeta_d}"
    );
}
