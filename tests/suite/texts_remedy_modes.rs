//! The remedy names the mode the loop drives unstable by its shape (`loop_poles.rs`: the plane
//! mode carrying most of the pole's kinetic energy), and offers a notch or low-pass only for an
//! elastic mode it can reach. On the vertical flywheel of `docs/wip/rotors/newuser_flywheel_pid.toml`
//! (PID, sampled at 20 kHz by Tustin) the pole growing at 210-400 Hz is a backward conical whirl at
//! about 7 Hz: the rotor's rigid motion on its bearings, far below its 2nd elastic free-free mode
//! (431 Hz). Weighted by its potential energy `ω_r² |η_r|²` the trace of that elastic mode in its
//! eigenvector (431/7.3 ≈ 59 times its frequency) named the pole "2nd elastic", and a notch was
//! searched at 7 Hz.

use crate::notch_remedy::{as_built, speeds};
use ambrotor::closedloop::LoopController;
use ambrotor::study::Study;

const FLYWHEEL_PID: &str = "docs/wip/rotors/newuser_flywheel_pid.toml";

/// The worst growing pole of PID alone (at most 20 Hz, far below the 431 Hz elastic mode) is named
/// a rigid mode, no notch is searched at it (no elastic mode grows above the rigid ones), and the
/// remedy says what would help a rigid mode: gain and phase lead at its frequency.
#[test]
fn the_flywheels_unstable_whirl_is_named_rigid_and_no_notch_is_offered() {
    let design = Study::new(as_built(FLYWHEEL_PID));
    let whole = &design.design(&speeds()).unwrap().analyses.whole_rotor;
    let w = whole.as_ref().expect("the whole-rotor verdicts");
    let p = w.pid.least_damped.unwrap();
    assert!(!w.pid.stable && p.growth_per_s > 0.0, "{p:?}");
    assert!(
        p.frequency_hz < 20.0 && p.mode.is_some_and(|m| m <= w.rigid_modes),
        "{p:?}"
    );
    let pid = w
        .remedies
        .iter()
        .position(|r| r.controller == LoopController::Pid);
    let r = &w.remedies[pid.expect("a remedy for PID alone")];
    let rigid = r.rigid.as_ref().expect("a growing rigid mode");
    assert!(rigid.mode <= w.rigid_modes && rigid.frequency_hz < 20.0);
    if let Some(n) = &r.notch {
        assert!(n.modes.iter().all(|m| m.band_hz[0] > 20.0), "{n:?}");
    }
    let line = w.verdict_line(&w.pid);
    assert!(!line.contains("elastic, 431"), "{line}");
    assert!(
        line.contains("rigid mode") && line.contains("phase lead"),
        "{line}"
    );
    assert!(!line.contains("no notch filter on mode"), "{line}");
}
