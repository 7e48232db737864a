//! PID + LQG's verdict at twice the file's DSP rate against the growth (or decay) rate of a
//! linear simulation of the same loop, on both examples (`asbuilt_loop.rs` holds PID alone at
//! both rates and PID + LQG at the file's rate; `lqg_verdict_rates.rs` PID + LQ): the DSP's
//! difference equations rebuilt at that rate (its Kalman predictor from the same noise model),
//! closed around the converged whole rotor (with the residual flexibility of the modes it
//! leaves out) with the chain and hold at that rate, stepped in time ([`simulated_growth`]).
//!
//! Tolerance 1 % of the rate, as in `asbuilt_loop.rs`: the windowed, renormalised log-norm of
//! the dominant mode carries a modulation under `1/(window · σ)`, far under 1 %; a wrong loop (a
//! sign, a missing gain, another rate) is off by far more.

use crate::asbuilt_loop::{at_rate, eigen_growth, simulated_growth};
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::Designer;
use ambrotor::control::LoopAsBuilt;
use ambrotor::study::Study;

const EXAMPLES: [&str; 2] = ["examples/seed_rotor.toml", "examples/ufu_amb_rig.toml"];

/// PID + LQG as the DSP runs it at twice the file's rate, at the top speed, on the converged
/// whole rotor: the simulated rate equals the eigenvalues' `ln|z|/T` to 1 %.
#[test]
fn lqg_at_twice_the_rate_equals_the_growth_of_a_linear_simulation() {
    for path in EXAMPLES {
        let mut spec = ambrotor::input::load(path).unwrap();
        LoopAsBuilt::apply(&mut spec, false);
        let study = Study::new(spec);
        let design = study.design(&[0.0, 200.0, 400.0]).unwrap();
        let w = design.analyses.whole_rotor.as_ref().unwrap();
        let rate = 2.0 / w.sample_time_s.expect("sampled as built");
        let zeta = study.spec.erom.damping_ratio;
        let rotor = ModalRotor::new(study.model(), w.plane_modes, zeta).unwrap();
        let spec = at_rate(path, rate);
        let d = Designer::new(&spec, study.erom().unwrap(), &spec.controller.design).unwrap();
        let (g, ts) = d.loop_plant_as_built(Some(&rotor), 400.0).unwrap();
        assert_eq!(ts, Some(1.0 / rate));
        let s = &design.synthesis;
        let k = d
            .lqg_loop_controller(400.0, s.lq.weight, &s.recovery.estimator)
            .unwrap();
        let sigma = eigen_growth(&d, &rotor, 400.0, &k);
        let sim = simulated_growth(&g, &k, 1.0 / rate, 8.0, 0.2);
        eprintln!("{path} PID+LQG at {rate} Hz: simulated {sim} 1/s, eigenvalues {sigma} 1/s");
        assert!(
            (sim - sigma).abs() <= 0.01 * sigma.abs(),
            "{path} PID+LQG at {rate} Hz: simulated {sim} 1/s vs verdict {sigma} 1/s"
        );
    }
}
