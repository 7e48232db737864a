//! The design's disturbance responses on the loop as built: with an ideal chain the
//! loop route equals the design model's state space; with a sampled loop PID + LQG is the DSP's
//! own difference equations, whose loop is the one the recovery judges, and the LQG targets hold
//! on that loop.

use crate::design_acceptance::{max_rel, seed_with};
use ambrotor::closedloop::analysis::{log_grid, magnitude};
use ambrotor::closedloop::lqg::Estimator;
use ambrotor::closedloop::{design, lqg_closed, Designer};
use ambrotor::control::sampled_plant;
use ambrotor::erom::Erom;
use ambrotor::fe::FeModel;
use ambrotor::input::RotorSpec;
use ambrotor::linalg::balance::balanced_eigenvalues;

const WEIGHT: f64 = 1e-3;

/// The designer of `spec` with its own options (stage 1: PID tuned).
fn designer(spec: &RotorSpec) -> Designer<'_> {
    let erom = Erom::identify_checked(spec, &FeModel::new(spec)).unwrap();
    Designer::new(spec, &erom, &spec.controller.design).unwrap()
}

/// A filter near the design's (σ_i = 10 A, α = 200 1/s) on the physical noise model.
fn estimator(d: &Designer) -> Estimator {
    Estimator {
        recovery_current_a: 10.0,
        min_decay_per_s: 200.0,
        ..d.plain_estimator()
    }
}

/// With an ideal chain the disturbance response of the loop as built
/// (`control::DisturbanceLoop`: the axis plant, the block-diagonal controller, `F_yd − F_yu K (I +
/// G K)⁻¹ F_md`) equals the closed-loop state space of the design model, for PID alone and for
/// PID + LQG (the DSP's controller `i = −K(s) y_m` against `lqg_closed`), at the second critical
/// speed over 1-1000 Hz. Two independent routes: measured 6.6e-13 relative (PID); tolerance
/// 1e-10, the conditioning of `I + G K` at the sharp elastic resonances (ζ ≈ 0.01 at 189 Hz).
#[test]
fn exact_responses_equal_the_design_model_with_an_ideal_chain() {
    let spec = seed_with("");
    let d = designer(&spec);
    assert!(d.chain_is_ideal());
    let est = estimator(&d);
    let hz = log_grid(1.0, 1000.0, 600);
    let s = 206.13;
    let a = d.augmented(s).unwrap();
    let pid_model = magnitude(&a.closed_system(None).unwrap(), 0, 0, &hz).unwrap();
    let pid_loop = d
        .exact_response(s, &d.pid_controller().unwrap(), &hz)
        .unwrap();
    let e = max_rel(&pid_loop, &pid_model);
    assert!(e < 1e-10, "PID: {e:e}");
    let (k, l) = d.scheduled(&a, WEIGHT, &est).unwrap();
    let lqg_model = magnitude(&lqg_closed(&a, &a, &k, &l).unwrap(), 0, 0, &hz).unwrap();
    let ctrl = d.lqg_loop_controller(s, WEIGHT, &est).unwrap();
    assert!(ctrl.is_continuous());
    let lqg_loop = d.exact_response(s, &ctrl, &hz).unwrap();
    let e = max_rel(&lqg_loop, &lqg_model);
    assert!(e < 1e-10, "PID + LQG: {e:e}");
    // The two controllers differ by far more than that: the check can fail.
    assert!(max_rel(&lqg_loop, &pid_loop) > 1.0);
}

/// With `sample_rate_hz` PID + LQG is the DSP's difference equations (the law by Tustin, the
/// discrete Kalman predictor), and its loop with the ZOH-sampled plant
/// (`StateSpace::feedback` of `sampled_plant` and that controller) has the spectral radius of the
/// DSP's one-sample matrix that the recovery judges (`Designer::sampled_radius`: the same loop
/// assembled by `closedloop::sampled_loop::transition`), at rest and at 328.6 Hz: measured 4e-16
/// at rest; tolerance 1e-12 (two assemblies of one matrix, eigenvalues of a non-normal matrix).
#[test]
fn dsp_lqg_controller_closes_the_loop_the_recovery_judges() {
    let spec = seed_with("[controller.chain]\nsample_rate_hz = 10000.0");
    let d = designer(&spec);
    let lp = &d.chain;
    let t = lp.sample_time_s().unwrap();
    let est = estimator(&d);
    for s in [0.0, 328.6] {
        let case = d.sampled_case(s, WEIGHT, lp).unwrap();
        let rho_dsp = d.sampled_radius(&case, Some(&est), lp).unwrap();
        let parts = d.pid_loop_parts(s).unwrap();
        let g = sampled_plant(&parts.plant, &parts.chain, t).unwrap();
        let ctrl = d.lqg_loop_controller(s, WEIGHT, &est).unwrap();
        assert_eq!(ctrl.dt(), Some(t));
        let closed = g.feedback(&ctrl, -1.0).unwrap();
        let rho = balanced_eigenvalues(closed.a())
            .unwrap()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        assert!(
            (rho - rho_dsp).abs() < 1e-12,
            "{s} Hz: feedback {rho} vs DSP {rho_dsp}"
        );
        assert!(rho < 1.0, "{s} Hz: {rho}");
    }
}

/// The example's digital loop at 10 kHz (the paper's PID cannot take more of a chain: with a
/// 20 µs delay or a 5 kHz amplifier it no longer holds the 189 Hz mode at rest). The Kalman
/// filter's recovery judges every candidate on the whole rotor as built, so the PID + LQG it
/// keeps is stable on the whole flexible rotor sampled at 10 kHz (the candidate that met the
/// targets on the design model alone, σ_i = 31.6 A, is unstable there). Where that stable loop
/// meets the targets, every elastic peak at every critical speed is cut by ≥ 10 dB and the
/// rigid band changed by ≤ 3 dB (responses of PID alone and PID + LQG on the sampled loop,
/// fundamental harmonic; those of PID + LQ on the design model, labelled `pid_design_model`);
/// where it does not, the design says so and names the candidate that came closest.
#[test]
fn sampled_example_keeps_an_lqg_stable_on_the_whole_rotor() {
    let spec = seed_with("[controller.chain]\nsample_rate_hz = 10000.0");
    let model = FeModel::new(&spec);
    let d = design(&spec, &model, &[0.0, 200.0, 400.0]).unwrap();
    let whole = d.analyses.whole_rotor.as_ref().unwrap();
    assert!(whole.lqg.stable, "{:?}", whole.lqg.least_damped);
    assert_eq!(d.synthesis.critical_speeds_hz.len(), 3);
    for r in &d.analyses.reductions {
        assert_ne!(r.pid_peak, r.pid_design_model_peak);
    }
    if d.synthesis.recovery.met {
        assert!(d.synthesis.recovery.unmet.is_none());
        for r in &d.analyses.reductions {
            assert!(r.lqg_reduction_db >= 10.0, "{r:?}");
        }
        for c in &d.analyses.lqg_rigid_change_db {
            assert!(c.change_db.abs() <= 3.0, "{c:?}");
        }
    } else {
        let unmet = d.synthesis.recovery.unmet.as_deref().unwrap();
        assert!(unmet.contains("came closest"), "{unmet}");
        let worst = d
            .analyses
            .reductions
            .iter()
            .map(|r| r.lqg_reduction_db)
            .fold(f64::MAX, f64::min);
        assert!(
            worst < 10.0
                || d.analyses
                    .lqg_rigid_change_db
                    .iter()
                    .any(|c| c.change_db.abs() > 3.0)
        );
    }
    let crit: Vec<_> = d
        .analyses
        .responses
        .iter()
        .filter(|r| r.pid_design_model.is_some())
        .collect();
    assert_eq!(crit.len(), d.analyses.responses.len());
    // The sampling shows in PID alone's response (the half-sample hold near its 189 Hz mode).
    let r = &d.analyses.responses[0];
    let model_pid = r.pid_design_model.as_ref().unwrap();
    assert!(max_rel(&r.pid, model_pid) > 1e-3);
}
