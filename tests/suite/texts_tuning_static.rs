//! The lead-lag gain tuning (`closedloop/tuning.rs`) of a rotor it cannot levitate says why: on
//! the 152 kg vertical flywheel of `docs/wip/rotors/newuser_flywheel.toml` (lead-lag, no integral
//! action, 1 A bias) the tuning toward its rigid-mode targets [25, 45] Hz ends with gains whose
//! static stiffness `k_i K(0)` is below the AMB's negative stiffness `k_s`: no equilibrium at rest
//! (two real positive poles). The error is a typed variant with the numbers; `k_i` and `k_s` are
//! checked against the closed forms of the file's AMB (`k_i = μ0 N² A cos α i0 / g0²`,
//! `k_s = k_i i0 / g0`) to 1e-12 (round-off of a few products).

use ambrotor::closedloop::{DesignError, TuningError};
use ambrotor::study::{Study, StudyError};

const FLYWHEEL: &str = "docs/wip/rotors/newuser_flywheel.toml";

#[test]
fn the_flywheel_tuning_says_it_is_statically_unstable_with_the_gain_that_would_hold_it() {
    let spec = crate::notch_remedy::as_built(FLYWHEEL);
    let err = match Study::new(spec).design(&[0.0, 100.0, 200.0]) {
        Ok(_) => panic!("the flywheel's tuning converged"),
        Err(e) => e,
    };
    let StudyError::Design(DesignError::Tuning(t)) = &err else {
        panic!("not a tuning error: {err}");
    };
    let TuningError::StaticallyUnstable {
        amb,
        ki_k0,
        ks,
        k0_needed,
        gains,
        ..
    } = t
    else {
        panic!("not the static condition: {t}");
    };
    // The file's AMBs (both alike): N = 250, A = 1.5e-3 m², g0 = 6e-4 m, i0 = 1 A, α = 22.5°.
    let mu0 = 4e-7 * std::f64::consts::PI;
    let ki = mu0 * 250.0f64.powi(2) * 1.5e-3 * 22.5f64.to_radians().cos() / 6e-4f64.powi(2);
    let ks_closed = ki * 1.0 / 6e-4;
    assert!(
        (ks - ks_closed).abs() < 1e-12 * ks_closed,
        "{ks} vs {ks_closed}"
    );
    assert!((k0_needed - ks_closed / ki).abs() < 1e-12 * k0_needed);
    assert!(*ki_k0 <= *ks, "{ki_k0} > {ks}");
    let g = gains[if amb == "LOW" { 0 } else { 1 }];
    assert!(
        (ki_k0 - ki * g).abs() < 1e-12 * ki_k0,
        "{ki_k0} vs {}",
        ki * g
    );
    let text = err.to_string();
    assert!(
        text.contains("statically unstable") && text.contains("K(0) > k_s / k_i"),
        "{text}"
    );
}
