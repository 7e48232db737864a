//! PID + LQG, the realisable vibration controller: the Kalman filter with
//! loop-transfer recovery meets the targets of the full-state LQ on the example rotor, with and
//! without a signal chain; the Riccati equations of the regulator and of the filter hold; the
//! closed loop obeys the separation principle; it is stable over the design grid.

use ambrotor::closedloop::analysis::{log_grid, magnitude};
use ambrotor::closedloop::lqg::{
    choose_recovery, continuous_check, filter_problem, kalman_filter, plant_part, LqgCase,
    LqgTargets, RIGID_BAND_TOLERANCE_DB,
};
use ambrotor::closedloop::{
    design, design_lq, elastic_weights, lqg_closed, Augmented, AxisPath, Design,
};
use ambrotor::control::{amplifier, delay_pade, sensor, AxisChain};
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::fe::FeModel;
use ambrotor::input::RotorSpec;
use ambrotor::linalg::balance::balanced_eigenvalues;
use ambrotor::linalg::care::Care;
use ambrotor::plant::{rotor_plant, PlantKind};
use faer::{c64, Mat};
use std::f64::consts::PI;

/// The example, its design over the CLI's default grid (0-400 Hz, 41 speeds), its linear EROM
/// and the `(μ_r, ω_r)` of its elastic modes.
struct Example {
    spec: RotorSpec,
    d: Design,
    lin: LinearErom,
    modal: Vec<(f64, f64)>,
}

fn example() -> Example {
    let spec = crate::common::paper_example();
    let model = FeModel::new(&spec);
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let d = design(&spec, &model, &speeds).unwrap();
    let erom = Erom::identify_checked(&spec, &model).unwrap();
    let modal = erom
        .modes
        .iter()
        .map(|m| (m.modal_mass_kg, m.omega_rad_s))
        .collect();
    Example {
        lin: LinearErom::new(&erom),
        spec,
        d,
        modal,
    }
}

/// The augmented system of the design at `speed_hz`, the paper's paths with `chain` blocks
/// (sensor lag before the filter; Padé delay and amplifier lag after eq. 27).
fn augmented(
    spec: &RotorSpec,
    lin: &LinearErom,
    d: &Design,
    speed_hz: f64,
    chain: Option<&AxisChain>,
) -> Augmented {
    let plant = rotor_plant(lin, spec, 2.0 * PI * speed_hz, PlantKind::Amb).unwrap();
    let mut paths =
        AxisPath::paper_all(&d.synthesis.axes, &d.synthesis.filter, &d.synthesis.pids).unwrap();
    if let Some(c) = chain {
        for p in &mut paths {
            p.measurement.insert(0, sensor(c).unwrap());
            p.actuation = vec![delay_pade(c).unwrap(), amplifier(c).unwrap()];
        }
    }
    Augmented::from_paths(&plant, &d.synthesis.axes, &paths).unwrap()
}

/// Frobenius norm.
fn norm(m: &Mat<f64>) -> f64 {
    m.norm_l2()
}

/// Every LQG reduction at every critical speed ≥ 10 dB and every rigid-band change within
/// ±3 dB: the targets themselves (no tolerance beyond round-off of the responses, which are the
/// same numbers the table prints). Measured: smallest reduction 11.8 dB (130.5 Hz spin, 130.6 Hz
/// mode), rigid-band changes +2.3, +1.5, −1.0 dB, recovery current 10 A. The plain Kalman filter
/// (σ_i = 0, the first entry of the search) misses both (3.3 dB, +14 dB): the cause of the gap.
#[test]
fn lqg_meets_the_targets_on_the_example() {
    let d = example().d;
    assert!(d.synthesis.recovery.met, "{:?}", d.synthesis.recovery.unmet);
    assert_eq!(d.analyses.reductions.len(), 12);
    for r in &d.analyses.reductions {
        assert!(r.lqg_reduction_db >= 10.0, "{r:?}");
    }
    assert_eq!(
        d.analyses.lqg_rigid_change_db.len(),
        d.synthesis.critical_speeds_hz.len()
    );
    for c in &d.analyses.lqg_rigid_change_db {
        assert!(c.change_db.abs() <= RIGID_BAND_TOLERANCE_DB, "{c:?}");
    }
    let plain = &d.synthesis.recovery.search[0];
    assert_eq!(plain.recovery_current_a, 0.0);
    assert!(plain.worst_reduction_db < 10.0, "{plain:?}");
    assert!(plain.worst_rigid_band_change_db > 3.0, "{plain:?}");
    assert!(d.synthesis.recovery.estimator.recovery_current_a > 0.0);
    // Stable over the grid: closed-loop eigenvalues of plant + PID + LQG at every speed.
    assert_eq!(d.analyses.campbell_lqg.len(), 41);
    for p in &d.analyses.campbell_lqg {
        assert!(p.stable, "unstable at {} Hz: {}", p.speed_hz, p.max_real);
    }
}

/// Regulator and filter Riccati equations (the filter's of `A_p + α I`, α its degree of
/// stability), residuals recomputed here from X and P (not the solver's own figure): ‖AᵀX + XA − XBR⁻¹BᵀX + Q‖/‖Q‖ < 1e-12 and
/// ‖A P + P Aᵀ − P Cᵀ V⁻¹ C P + W‖/‖W‖ < 1e-10 (measured 2e-17 for the regulator; for the
/// filter, with its degree of stability α = 220 1/s and σ_i = 10 A, up to 1.8e-12 at rest, against
/// 1e-16 without α: the shifted equation is solved to ~1e4 ε of ‖W‖ while ‖A P‖ is 0.2 ‖W‖, so
/// this is the solver's accuracy, not cancellation; the bound leaves 50× for other platforms),
/// K = R⁻¹BᵀX and L = P Cᵀ V⁻¹ to 1e-10.
#[test]
fn riccati_residuals_of_regulator_and_filter() {
    let Example { spec, d, lin, .. } = example();
    let [a, b, q, r] = &d.synthesis.lq_problem;
    let x = Care::solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .unwrap()
        .x;
    let rinv = 1.0 / r[(0, 0)];
    let res = a.transpose() * &x + &x * a - &x * b * b.transpose() * &x * rinv + q;
    assert!(norm(&res) / norm(q) < 1e-12, "{}", norm(&res) / norm(q));
    let k = b.transpose() * &x * rinv;
    assert!(norm(&(&k - &d.synthesis.lq.k)) / norm(&k) < 1e-10);

    for s in [0.0, 208.059, 400.0] {
        let aug = augmented(&spec, &lin, &d, s, None);
        let est = d.synthesis.recovery.estimator;
        let kal = kalman_filter(&aug, &est).unwrap();
        let [ap, cp, w, v] = filter_problem(&aug, &est);
        // The filter's degree of stability α: the Riccati equation of A_p + α I.
        let alpha = est.min_decay_per_s;
        let ap = Mat::from_fn(ap.nrows(), ap.ncols(), |i, j| {
            ap[(i, j)] + if i == j { alpha } else { 0.0 }
        });
        let vinv = 1.0 / v[(0, 0)];
        let p = &kal.p;
        let res = &ap * p + p * ap.transpose() - p * cp.transpose() * &cp * p * vinv + &w;
        assert!(
            norm(&res) / norm(&w) < 1e-10,
            "{s} Hz: {}",
            norm(&res) / norm(&w)
        );
        let l = p * cp.transpose() * vinv;
        assert!(norm(&(&l - &kal.l)) / norm(&l) < 1e-10);
    }
}

/// Separation principle: the eigenvalues of plant + PID + LQG are those of the LQ loop
/// `A − B_U (C + K)` and of the filter `A_p − L C_p`, each matched to its nearest (greedy) within
/// 1e-10 of the largest |λ| (measured 3e-15 to 8e-15; eigenvalues of a 48-state non-normal
/// matrix move by up to their condition number times ε, hence the margin).
#[test]
fn separation_principle() {
    let Example {
        spec,
        d,
        lin,
        modal,
    } = example();
    for s in [0.0, 130.468, 328.273] {
        let aug = augmented(&spec, &lin, &d, s, None);
        let w = elastic_weights(&aug, &modal).unwrap();
        let k = design_lq(
            &aug,
            &w,
            d.synthesis.lq.weight,
            spec.controller.lq.input_weight,
        )
        .unwrap()
        .k;
        let kal = kalman_filter(&aug, &d.synthesis.recovery.estimator).unwrap();
        let cl = lqg_closed(&aug, &aug, &k, &kal.l).unwrap();
        let mut got = balanced_eigenvalues(cl.a()).unwrap();
        let (ap, cp, _) = plant_part(&aug);
        let mut want = balanced_eigenvalues(aug.closed(Some(&k)).as_ref()).unwrap();
        want.extend(balanced_eigenvalues((&ap - &kal.l * &cp).as_ref()).unwrap());
        assert_eq!(got.len(), want.len());
        let scale = want.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for l in &want {
            let (i, e) = got
                .iter()
                .enumerate()
                .map(|(i, g)| (i, (g - l).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            worst = worst.max(e / scale);
            got.swap_remove(i);
        }
        assert!(worst < 1e-10, "{s} Hz: {worst:e}");
    }
}

/// With a signal chain in the loop (amplifier 3 kHz, sensor 10 kHz, 30 µs delay by its 2nd-order
/// Padé approximant, the PID gains and LQ weight of the ideal design) the recovery search still
/// meets both targets at every critical speed (measured: smallest reduction 10.5 dB, rigid-band
/// changes +2.0, +0.7, −1.8 dB), and PID + LQG is stable over 0-400 Hz. PID alone is not: its
/// elastic forward modes have 0.3-0.7 % damping without a chain (`design` Campbell), and this
/// chain's phase lag makes them grow (Re λ up to +14 1/s at 130.5 Hz spin); its responses here
/// are the formal `C (jωI − A)⁻¹ B`, the reference of the reductions as in `design`. (With a slower chain, 2 kHz /
/// 5 kHz / 50 µs, the full-state LQ itself, the limit of the recovery, cuts the 130.6 Hz peak at
/// 130.5 Hz spin by only 9.6 dB at this weight and raises the rigid band by 5 dB at the weight
/// that cuts it by 12.6 dB: there the LQ weights, not the estimator, are the limit.)
#[test]
fn lqg_meets_the_targets_with_a_signal_chain() {
    let Example {
        spec,
        d,
        lin,
        modal,
    } = example();
    let chain = AxisChain {
        amplifier_bandwidth_hz: Some(3000.0),
        sensor_bandwidth_hz: Some(10000.0),
        delay_s: 30e-6,
        pade_order: 2,
    };
    let hz = log_grid(1.0, 1000.0, 2000);
    let f1 = modal[0].1 / (2.0 * PI);
    let mut data = Vec::new();
    for &s in &d.synthesis.critical_speeds_hz {
        let aug = augmented(&spec, &lin, &d, s, Some(&chain));
        let w = elastic_weights(&aug, &modal).unwrap();
        let k = design_lq(
            &aug,
            &w,
            d.synthesis.lq.weight,
            spec.controller.lq.input_weight,
        )
        .unwrap()
        .k;
        let pid = magnitude(&aug.closed_system(None).unwrap(), 0, 0, &hz).unwrap();
        let modes: Vec<f64> = lin
            .frequencies(2.0 * PI * s)
            .unwrap()
            .iter()
            .map(|p| p.0)
            .filter(|&f| f > 0.5 * f1)
            .collect();
        data.push((s, aug, k, modes, pid));
    }
    let cases: Vec<LqgCase> = data
        .iter()
        .map(|(s, aug, k, modes, pid)| LqgCase {
            speed_hz: *s,
            augmented: aug,
            k,
            modes_hz: modes,
            pid,
        })
        .collect();
    let targets = LqgTargets {
        reduction_db: 10.0,
        rigid_band_db: RIGID_BAND_TOLERANCE_DB,
        peak_band: d.synthesis.options.peak_band,
        rigid_band_hz: d.synthesis.rigid_band_hz,
    };
    let base = d.synthesis.recovery.estimator;
    let choice = choose_recovery(&cases, base, &targets, &hz, &|e| {
        continuous_check(&cases, e)
    })
    .unwrap();
    assert!(choice.loop_check.stable, "{:?}", choice.loop_check);
    assert!(choice.met, "{:?} {:?}", choice.unmet, choice.figures);
    for f in &choice.figures {
        assert!(f.reduction_db.iter().all(|&r| r >= 10.0), "{f:?}");
        assert!(f.rigid_band_change_db.abs() <= 3.0, "{f:?}");
    }
    // Stable over the design grid, the gain and the filter scheduled at each speed.
    for i in 0..=40 {
        let s = 10.0 * i as f64;
        let aug = augmented(&spec, &lin, &d, s, Some(&chain));
        let w = elastic_weights(&aug, &modal).unwrap();
        let k = design_lq(
            &aug,
            &w,
            d.synthesis.lq.weight,
            spec.controller.lq.input_weight,
        )
        .unwrap()
        .k;
        let kal = kalman_filter(&aug, &choice.estimator).unwrap();
        let cl = lqg_closed(&aug, &aug, &k, &kal.l).unwrap();
        let ev: Vec<c64> = balanced_eigenvalues(cl.a()).unwrap();
        let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        assert!(max_re < 0.0, "{s} Hz: max Re {max_re:e}");
    }
}

/// The example's digital loop as the simulation runs it (10 kHz default, ideal chain, the law
/// by ZOH): the recovery is judged on that sampled-data loop against the same loop with the
/// full-state LQ (`closedloop::loop_check`) and, as the design judges it, on the whole rotor
/// as built (`recovery_whole.rs`): every filter that meets the targets there (σ_i ≥ 31.6 A)
/// destabilises a mode of the whole rotor at 10 kHz, so the filter kept is the stable one
/// closest to the targets, and the test asserts that (the targets' figures when they are met). The simulation's controller is the design's (its
/// LQ and Kalman gains at every grid speed are the design's for the chosen noise model, bit for
/// bit: the same function on the same model); the sampled loop the simulation checks
/// (`sim::stability`, its own state order) has the design's spectral radius at rest (1e-9: two
/// assemblies of one matrix) and is stable at every grid speed.
#[test]
fn lqg_filter_is_judged_on_the_sampled_loop_the_simulation_runs() {
    use ambrotor::closedloop::loop_check::DECAY_TOLERANCE;
    use ambrotor::sim::stability::spectral_radii;
    use ambrotor::sim::{ControllerKind, Simulation};
    let spec = crate::common::paper_example();
    let model = FeModel::new(&spec);
    let chain = ambrotor::sim::SignalChain::from_spec(&spec).unwrap();
    let sim = Simulation::new(&spec, &model, chain).unwrap();
    let d = &sim.design;
    let r = &d.recovery;
    let check = &r.loop_check;
    assert_eq!(check.loop_model, "sampled");
    let t = 1e-4;
    assert_eq!(check.sample_time_s, Some(t));
    for c in &r.search {
        eprintln!(
            "σ_i = {:e} A: smallest cut {:.2} dB, rigid {:.2} dB, decay {:?} (full state {:?})",
            c.recovery_current_a,
            c.worst_reduction_db,
            c.worst_rigid_band_change_db,
            c.loop_check.decay_per_s,
            c.loop_check.full_state_decay_per_s
        );
        // Every candidate kept or rejected by its own verdict: stable, and its slowest decay
        // within the tolerance of the full-state loop's.
        let lc = &c.loop_check;
        let full = lc
            .full_state_decay_per_s
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let worst = lc.decay_per_s.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(
            lc.stable,
            worst > 0.0 && worst >= (1.0 - DECAY_TOLERANCE) * full
        );
    }
    // The simulation's filter is the design's, whose recovery is judged on the whole rotor as
    // built too: the filter kept is accepted there (stable on the whole rotor).
    eprintln!(
        "kept σ_i {} A, α {}: {:?}",
        r.estimator.recovery_current_a, r.estimator.min_decay_per_s, r.unmet
    );
    assert!(check.accepted(), "{:?}", check.whole_rotor);
    assert!(check.whole_rotor.as_ref().is_some_and(|w| w.stable));
    assert!(check.stable);
    // The filter is far faster than the loop's slowest mode (a 1 Hz real pole of the sensor
    // filter, 6.46-6.55 1/s), so by the separation principle the sampled PID + LQG loop decays
    // as PID + LQ does (measured: equal to 1e-9 relative; 1e-6 asked: the eigenvalue round-off
    // of two 60-state transition matrices).
    for (g, f) in check.decay_per_s.iter().zip(&check.full_state_decay_per_s) {
        assert!((g / f - 1.0).abs() < 1e-6, "{g} vs {f}");
        assert!(*f > 6.4 && *f < 6.6, "{f}");
    }
    if r.met {
        for f in &r.figures {
            assert!(f.reduction_db.iter().all(|x| *x >= 10.0), "{f:?}");
            assert!(
                f.rigid_band_change_db.abs() <= RIGID_BAND_TOLERANCE_DB,
                "{f:?}"
            );
        }
    } else {
        // Unmet: every candidate that meets the targets on the loop as built was rejected on
        // the whole rotor (it destabilises a mode there), and the message names the closest.
        let meets = |c: &ambrotor::closedloop::lqg::RecoveryTried| {
            c.worst_reduction_db >= 10.0
                && c.worst_rigid_band_change_db.abs() <= RIGID_BAND_TOLERANCE_DB
        };
        assert!(r.search.iter().any(meets), "no candidate meets the targets");
        for c in r.search.iter().filter(|c| meets(c)) {
            let w = c
                .loop_check
                .whole_rotor
                .as_ref()
                .expect("judged on the whole rotor");
            assert!(
                !w.stable,
                "σ_i {} A α {}",
                c.recovery_current_a, c.min_decay_per_s
            );
        }
        assert!(r.unmet.as_ref().unwrap().contains("came closest"));
    }
    let rho: Vec<f64> = check.decay_per_s.iter().map(|x| (-x * t).exp()).collect();
    let erom = Erom::identify_checked(&spec, &model).unwrap();
    let designer =
        ambrotor::closedloop::Designer::new(&spec, &erom, &spec.controller.design).unwrap();
    for p in &d.schedule {
        let aug = designer.dsp_augmented(p.speed_hz).unwrap();
        // The simulation's filter is the DARE's: the same gain, and the DARE solved (residual
        // within 1e-10 relative, the solver's tested accuracy) with a Schur-stable predictor.
        let kal = ambrotor::closedloop::lqg::discrete_kalman_filter(&aug, &r.estimator, t).unwrap();
        assert_eq!(norm(&(&kal.l - &p.l)), 0.0, "{} Hz", p.speed_hz);
        assert!(
            kal.residual <= 1e-10,
            "{} Hz: {:e}",
            p.speed_hz,
            kal.residual
        );
        assert!(kal.spectral_radius < 1.0, "{} Hz", p.speed_hz);
        // Its LQ gain is the DSP's discrete LQ on the same sampled loop, bit for bit.
        let k = designer.dsp_gain_on(&aug, d.lq_weight, &d.chain).unwrap();
        assert_eq!(norm(&(&k - &p.k)), 0.0, "{} Hz", p.speed_hz);
    }
    let ctrl = sim.controller(ControllerKind::Lqg).unwrap();
    let grid: Vec<f64> = d.schedule.iter().map(|p| p.speed_hz).collect();
    let radii = spectral_radii(d, &ctrl, &grid).unwrap();
    eprintln!("sim ρ over the grid {radii:?}");
    assert!(
        (radii[0] - rho[0]).abs() < 1e-9,
        "{} vs {}",
        radii[0],
        rho[0]
    );
    assert!(radii.iter().all(|p| *p < 1.0), "{radii:?}");
    // The exported controller is the simulation's: its observer tables are the predictor
    // Φ − L_d C_p of the discrete filter at every grid speed (to 1e-14 of the largest entry: serde_json's default
    // parser is not correctly rounded, an ulp or so).
    let json: serde_json::Value =
        serde_json::from_str(&ambrotor::export::to_json(&ctrl).unwrap()).unwrap();
    let phi_o = json["phi_o"].as_array().unwrap();
    for (j, p) in d.schedule.iter().enumerate() {
        let (phi, _) =
            ambrotor::closedloop::lqg::predictor_observer(&p.a_p, &p.b_i, &p.c_p, &p.l, t).unwrap();
        let row = phi_o[j].as_array().unwrap();
        let n = phi.nrows();
        let scale = (0..n * n)
            .map(|i| phi[(i / n, i % n)].abs())
            .fold(0.0, f64::max);
        let err = (0..n * n)
            .map(|i| (row[i].as_f64().unwrap() - phi[(i / n, i % n)]).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-14 * scale, "{j}: {err:e} of {scale:e}");
    }
}

/// The filter's prescribed degree of stability α (Anderson & Moore §3.5), continuous and
/// discrete, on the example at its three critical speeds and at rest, for α = 0, 50 and 220 1/s
/// and two recovery currents: every pole of `A_p − L C_p` has `Re λ ≤ −α` and every eigenvalue
/// of the predictor `Φ − L_d C_p` has `|z| ≤ e^{−αT}` (T = 100 µs), to 1e-9 relative (the
/// eigenvalue round-off of a 16-state matrix is ~1e-12 of its norm; the bound is met with
/// equality for the poles the Riccati shift leaves on `−α`); with α = 0 both filters are the
/// plain Kalman filters of the same noise model (identical gains). With α > 0 the largest
/// pole real part moves left of −α: the bound is active, not slack (asserted for α = 220).
#[test]
fn kalman_filter_has_its_degree_of_stability() {
    use ambrotor::closedloop::lqg::{discrete_kalman_filter, Estimator};
    let Example { spec, d, lin, .. } = example();
    let t = 1e-4;
    for s in [0.0, 131.13, 206.13, 328.65] {
        let aug = augmented(&spec, &lin, &d, s, None);
        let (ap, cp, _) = plant_part(&aug);
        for si in [1.0, 10.0] {
            let plain = Estimator {
                force_noise_n: 1.0,
                sensor_noise_m: 1e-6,
                recovery_current_a: si,
                min_decay_per_s: 0.0,
            };
            let mut slowest_plain = 0.0;
            for alpha in [0.0, 50.0, 220.0] {
                let est = Estimator {
                    min_decay_per_s: alpha,
                    ..plain
                };
                let kal = kalman_filter(&aug, &est).unwrap();
                let ev = balanced_eigenvalues((&ap - &kal.l * &cp).as_ref()).unwrap();
                let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
                assert!(
                    max_re <= -alpha * (1.0 - 1e-9),
                    "{s} Hz σ_i {si} α {alpha}: max Re {max_re}"
                );
                if alpha == 0.0 {
                    slowest_plain = -max_re;
                }
                if alpha == 220.0 {
                    assert!(slowest_plain < 220.0, "{slowest_plain}");
                }
                let dk = discrete_kalman_filter(&aug, &est, t).unwrap();
                let rho = balanced_eigenvalues(dk.phi_o.as_ref())
                    .unwrap()
                    .iter()
                    .map(|z| z.norm())
                    .fold(0.0, f64::max);
                let bound = (-alpha * t).exp();
                assert!(
                    rho <= bound * (1.0 + 1e-9),
                    "{s} Hz σ_i {si} α {alpha}: ρ {rho} > {bound}"
                );
                assert!(
                    (dk.spectral_radius - rho).abs() <= 1e-9,
                    "{} {rho}",
                    dk.spectral_radius
                );
            }
        }
    }
}

/// What the degree of stability buys on the example (the design over 0-400 Hz): PID + LQG at the
/// controller input is in ISO 14839-3 zone A on every axis (measured |S| ≤ 1.71; 14.2 and zone D
/// with the filter poles on the plant's lightly damped transmission zeros, no α), every
/// closed-loop PID + LQG mode that crosses 1× is damped at ζ ≥ 0.2 (measured ≥ 0.224; 0.017 at
/// 99 Hz with α = 6.45 1/s, where the nonlinear run-up ran away at 101 Hz), and no API 617
/// unbalance peak of PID + LQG has an amplification factor ≥ 2.5 (measured ≤ 1.43; 22.4 with
/// α = 6.45 1/s).
#[test]
fn lqg_with_its_degree_of_stability_is_zone_a_and_well_damped() {
    use ambrotor::standards::Zone;
    let Example { d, .. } = example();
    let acc = &d.analyses.acceptance;
    for v in acc.lqg.axes.iter() {
        let v = v.as_ref().expect("an LQG verdict per axis");
        assert_eq!(v.stability.zone, Zone::A, "{v:?}");
        assert!(v.stability.sensitivity_peak < 3.0, "{v:?}");
    }
    for c in &acc.closed_loop_critical_speeds[2] {
        assert!(c.damping_ratio >= 0.2, "{c:?}");
    }
    assert!(!acc.api617_lqg.is_empty());
    for p in &acc.api617_lqg {
        if let Some(af) = p.check.amplification_factor {
            assert!(af < 2.5, "{p:?}");
        }
    }
}
