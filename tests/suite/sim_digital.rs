//! The digital loop: stability of the linearised sampled loop (discrete closed-loop eigenvalues),
//! the sampled plant with the signal chain, the `[controller.chain]` keys in the simulation and
//! the JSON of a run-up.

use ambrotor::closedloop::rejection::sampled_part;
use ambrotor::closedloop::sampled_loop::SampledPlant;
use ambrotor::fe::FeModel;
use ambrotor::input::{parse_rotor, RotorSpec};
use ambrotor::sim::stability::spectral_radii;
use ambrotor::sim::{
    AxisChain, ControllerKind, DigitalController, Discretisation, SignalChain, Simulation,
};
use ambrotor::statespace::StateSpace;
use faer::Mat;
use std::sync::OnceLock;

/// The sampled plant of `ẋ = A x + B i`, `y = C x` with the chain's elements at `t` (the
/// library's one sampled plant, its plant states located).
fn sampled_plant(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    chain: &SignalChain,
    t: f64,
) -> Result<SampledPlant, ambrotor::closedloop::DesignError> {
    let n = b.ncols();
    let part = StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(n, n), None)?;
    sampled_part(&part, chain, t)
}

fn seed_text() -> String {
    // The example without its DSP chain: these tests set the chain themselves.
    let base = crate::common::paper_example_text();
    let tables = std::fs::read_to_string("tests/data/sim_tables.toml").expect("tables");
    format!("{base}\n{tables}")
}

fn seed() -> &'static (RotorSpec, Simulation) {
    static S: OnceLock<(RotorSpec, Simulation)> = OnceLock::new();
    S.get_or_init(|| {
        let spec = parse_rotor(&seed_text(), "seed+sim.toml").expect("valid");
        let model = FeModel::new(&spec);
        // The law by zero-order hold, as these tests' figures are stated (the file's rule,
        // Tustin by default, is the other one the DSP can run).
        let chain =
            SignalChain::default().with_discretisation(ambrotor::input::Discretisation::Zoh);
        let sim = Simulation::new(&spec, &model, chain).expect("simulation");
        (spec, sim)
    })
}

/// The linearised sampled loop at 10 kHz (plant by exact zero-order hold, the controller's own
/// difference equations): with PID + LQ and PID + LQG every eigenvalue is inside the unit
/// circle at every speed from rest to the top of the schedule in 10 Hz steps (measured
/// ρ ≤ 0.99937, the slow lead-lag poles); PID alone is not: the first elastic mode (188 Hz at
/// rest, damping ratio 1.25 % in the continuous loop with the non-collocated sensors) loses its
/// damping to the sampling's lag (measured |z| = 1.00093 at rest), and at 40 kHz it is stable
/// at rest (measured ρ = 0.99984). The tolerance is the exact bound 1: these are the facts the
/// run-up shows (`ambrotor simulate ... runup`).
#[test]
fn sampled_loop_is_stable_with_lq_and_lqg_and_not_with_pid_alone_at_10_khz() {
    let (_, sim) = seed();
    let top = sim.design.end_hz;
    let speeds: Vec<f64> = (0..)
        .map(|i| 10.0 * i as f64)
        .take_while(|&s| s <= top)
        .collect();
    for kind in [ControllerKind::Lq, ControllerKind::Lqg] {
        let c = sim.controller(kind).expect("controller");
        let r = spectral_radii(&sim.design, &c, &speeds).expect("radii");
        for (s, rho) in speeds.iter().zip(&r) {
            assert!(*rho < 1.0, "{kind:?} at {s} Hz: ρ = {rho}");
        }
    }
    let pid = sim.controller(ControllerKind::Pid).expect("pid");
    let r = spectral_radii(&sim.design, &pid, &[0.0]).expect("radii");
    assert!(r[0] > 1.0, "PID alone at 10 kHz, at rest: ρ = {}", r[0]);
    let fast = DigitalController::new(
        &sim.design,
        ControllerKind::Pid,
        &SignalChain::ideal(40_000.0),
        Discretisation::Zoh,
    )
    .expect("pid 40 kHz");
    let r = spectral_radii(&sim.design, &fast, &[0.0]).expect("radii");
    assert!(r[0] < 1.0, "PID alone at 40 kHz, at rest: ρ = {}", r[0]);
}

/// A mass on a spring with a damper (50 Hz, ζ 0.05), 2 axes (independent copies): `(A, B, C)`,
/// the force in and the displacement out of each axis, and the natural frequency `ω` (rad/s).
fn two_springs() -> (Mat<f64>, Mat<f64>, Mat<f64>, f64) {
    let (w, z) = (2.0 * std::f64::consts::PI * 50.0, 0.05);
    let mut a = Mat::<f64>::zeros(4, 4);
    for k in 0..2 {
        a[(2 * k, 2 * k + 1)] = 1.0;
        a[(2 * k + 1, 2 * k)] = -w * w;
        a[(2 * k + 1, 2 * k + 1)] = -2.0 * z * w;
    }
    let b = Mat::from_fn(4, 2, |i, k| f64::from(i == 2 * k + 1));
    let c = Mat::from_fn(2, 4, |k, j| f64::from(j == 2 * k));
    (a, b, c, w)
}

/// A 10 kHz chain with a 2 kHz amplifier and a 5 kHz sensor on both axes, no delay.
fn lag_chain() -> SignalChain {
    SignalChain {
        axes: vec![
            AxisChain {
                amplifier_bandwidth_hz: Some(2000.0),
                sensor_bandwidth_hz: Some(5000.0),
                ..AxisChain::default()
            };
            2
        ],
        ..SignalChain::ideal(1e4)
    }
}

/// The sampled plant of an ideal chain is the plain zero-order hold of the plant (exactly: the
/// same exponential); a one-sample delay adds one register per axis, `x[k+1] = Φ x + Γ v`,
/// `v[k+1] = u[k]` (entries to 1e-14 of the largest); an amplifier lag adds a state whose
/// steady gain is 1 (the DC gain of the sampled plant is the plant's, to 1e-9 relative).
#[test]
fn sampled_plant_with_the_chain_is_the_hold_of_the_continuous_one() {
    let (a, b, c, w) = two_springs();
    let t = 1e-4;
    let ideal = sampled_plant(&a, &b, &c, &SignalChain::ideal(1e4), t).expect("sampled");
    let zoh = StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(2, 2), None)
        .expect("ss")
        .c2d_zoh(t)
        .expect("zoh");
    let close = |x: faer::MatRef<'_, f64>, y: faer::MatRef<'_, f64>| {
        let big = (0..y.nrows())
            .flat_map(|i| (0..y.ncols()).map(move |j| (i, j)))
            .fold(0.0f64, |m, (i, j)| m.max(y[(i, j)].abs()));
        for i in 0..y.nrows() {
            for j in 0..y.ncols() {
                assert!((x[(i, j)] - y[(i, j)]).abs() <= 1e-14 * big, "({i}, {j})");
            }
        }
    };
    close(ideal.phi.as_ref(), zoh.a());
    close(ideal.gamma.as_ref(), zoh.b());
    let delayed = SignalChain {
        axes: vec![
            AxisChain {
                delay_s: t,
                ..AxisChain::default()
            };
            2
        ],
        ..SignalChain::ideal(1e4)
    };
    let d = sampled_plant(&a, &b, &c, &delayed, t).expect("delayed");
    assert_eq!(d.phi.nrows(), 6);
    close(d.phi.as_ref().submatrix(0, 0, 4, 4), zoh.a());
    close(d.phi.as_ref().submatrix(0, 4, 4, 2), zoh.b());
    for k in 0..2 {
        assert_eq!(d.gamma[(4 + k, k)], 1.0);
        assert!((0..4).all(|i| d.gamma[(i, k)] == 0.0));
    }
    let lag = lag_chain();
    let l = sampled_plant(&a, &b, &c, &lag, t).expect("lag");
    assert_eq!(l.phi.nrows(), 8);
    // DC gain C (I − Φ)⁻¹ Γ of the sampled plant = the plant's 1/ω².
    let n = l.phi.nrows();
    let ima = Mat::<f64>::identity(n, n) - &l.phi;
    let x = ambrotor::linalg::dense::solve_nonsingular(ima.as_ref(), l.gamma.as_ref())
        .expect("nonsingular");
    let g = &l.c * &x;
    assert!(
        (g[(0, 0)] * w * w - 1.0).abs() < 1e-9,
        "{}",
        g[(0, 0)] * w * w
    );
    assert!(g[(0, 1)].abs() < 1e-12);
}

/// The sampled plant with amplifier and sensor lags is the zero-order hold of the continuous
/// plant augmented by hand, `[A  B 0; 0 −ω_a 0; ω_s C 0 −ω_s]` with `B_u = [0; ω_a; 0]` and
/// `C_m = [0 0 1]` (the chain as the simulation integrates it), compared by its Markov
/// parameters `C Φ^k Γ` (k = 0..40, independent of the realisation and of the order of the
/// states): to 1e-12 of the largest (both are one matrix exponential of the same system, up to
/// a permutation and scaling of the lag states: round-off).
#[test]
fn sampled_plant_with_lags_has_the_markov_parameters_of_the_augmented_hold() {
    let (a, b, c, _) = two_springs();
    let (wa, ws) = (
        2.0 * std::f64::consts::PI * 2000.0,
        2.0 * std::f64::consts::PI * 5000.0,
    );
    let t = 1e-4;
    let lag = lag_chain();
    let got = sampled_plant(&a, &b, &c, &lag, t).expect("lag");
    // By hand: plant 0..4, amplifiers 4..6, sensors 6..8.
    let mut aa = Mat::<f64>::zeros(8, 8);
    let mut bb = Mat::<f64>::zeros(8, 2);
    let mut cc = Mat::<f64>::zeros(2, 8);
    for i in 0..4 {
        for j in 0..4 {
            aa[(i, j)] = a[(i, j)];
        }
    }
    for k in 0..2 {
        let (amp, sen) = (4 + k, 6 + k);
        aa[(amp, amp)] = -wa;
        bb[(amp, k)] = wa;
        for i in 0..4 {
            aa[(i, amp)] = b[(i, k)];
            aa[(sen, i)] = ws * c[(k, i)];
        }
        aa[(sen, sen)] = -ws;
        cc[(k, sen)] = 1.0;
    }
    let hand = StateSpace::new(aa, bb, cc, Mat::zeros(2, 2), None)
        .expect("ss")
        .c2d_zoh(t)
        .expect("zoh");
    let markov =
        |phi: faer::MatRef<'_, f64>, gamma: faer::MatRef<'_, f64>, cm: faer::MatRef<'_, f64>| {
            let mut x = gamma.to_owned();
            (0..=40)
                .map(|_| {
                    let m = cm * &x;
                    x = phi * &x;
                    m
                })
                .collect::<Vec<_>>()
        };
    let (g, h) = (
        markov(got.phi.as_ref(), got.gamma.as_ref(), got.c.as_ref()),
        markov(hand.a(), hand.b(), hand.c()),
    );
    let big = h
        .iter()
        .flat_map(|m| (0..2).flat_map(move |i| (0..2).map(move |j| m[(i, j)].abs())))
        .fold(0.0f64, f64::max);
    let worst = g
        .iter()
        .zip(&h)
        .flat_map(|(x, y)| {
            (0..2).flat_map(move |i| (0..2).map(move |j| (x[(i, j)] - y[(i, j)]).abs()))
        })
        .fold(0.0f64, f64::max);
    eprintln!(
        "largest Markov parameter difference: {:.3e} of {:.3e}",
        worst, big
    );
    assert!(worst <= 1e-12 * big, "{worst} of {big}");
    assert_eq!(got.plant_states.len(), 4);
}

/// `[controller.chain]` reaches the simulation: the sample rate of the file replaces the 10 kHz
/// default, the lags and delay are those of the file, and the JSON states them; a run-up's JSON
/// has every key of the run-up output (a 0.05 s run: the keys, not the verdict).
#[test]
fn chain_keys_reach_the_simulation_and_the_runup_json_has_its_keys() {
    // A fast chain: the seed PID has only about 5° of phase lead at its 188 Hz bending mode at
    // rest, and the tuning (now on the loop as built) refuses a PID that the chain makes
    // unstable there (3 kHz amplifier, 8 kHz sensor and 50 µs already take 10°).
    let text = format!(
        "{}\n[controller.chain]\nsample_rate_hz = 40000.0\namplifier_bandwidth_hz = 20000.0\n\
         sensor_bandwidth_hz = 40000.0\ndelay_s = 5.0e-6\n",
        seed_text()
    );
    let spec = parse_rotor(&text, "chain.toml").expect("valid");
    let chain = SignalChain::from_spec(&spec).expect("chain");
    assert_eq!(chain.sample_rate_hz, Some(40_000.0));
    assert_eq!(chain.axes.len(), 4);
    assert!(chain.axes.iter().all(|a| *a
        == AxisChain {
            amplifier_bandwidth_hz: Some(20000.0),
            sensor_bandwidth_hz: Some(40000.0),
            delay_s: 5.0e-6,
            pade_order: 2,
        }));
    let (seed_spec, _) = seed();
    assert_eq!(
        SignalChain::from_spec(seed_spec)
            .expect("chain")
            .sample_rate_hz,
        Some(10_000.0)
    );
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("chain.toml");
    std::fs::write(&path, &text).expect("write");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .arg("simulate")
        .arg(&path)
        .args([
            "runup",
            "--controller",
            "lqg",
            "--duration",
            "0.05",
            "--json",
        ])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["sample_rate_hz"].as_f64(), Some(40_000.0));
    assert_eq!(v["duration_s"].as_f64(), Some(0.05));
    assert_eq!(v["steps"].as_u64(), Some(2000));
    assert_eq!(v["chain"]["axes"][0]["delay_s"].as_f64(), Some(5.0e-6));
    let r = &v["lqg"];
    for key in [
        "touchdown",
        "touchdowns",
        "max_displacement_m",
        "max_current_a",
        "current_saturated",
        "peaks",
        "passed_critical_speeds_hz",
    ] {
        assert!(!r[key].is_null(), "key {key} missing: {r}");
    }
    assert_eq!(r["max_displacement_m"].as_array().map(Vec::len), Some(2));
    assert_eq!(r["max_current_a"].as_array().map(Vec::len), Some(2));
}

/// The inner step rule `ω_fast h ≤ 0.4` and the accuracy it is chosen for: RK4 on the undamped
/// oscillator `ẍ = −ω² x` at `ωh = 0.4`, integrated over 2000 steps (127 periods), loses
/// amplitude at the rate of a damping ratio `(ωh)⁵/144` and runs fast by `(ωh)⁴/120` relative
/// (the leading terms of RK4's amplification factor `R(iz) = 1 − z²/2 + z⁴/24 + i(z − z³/6)`;
/// the next terms change them by 2 % and 6 % at z = 0.4; 25 % still tells a wrong power of z,
/// a factor 2.5). The rule takes one
/// step per 1e-4 s sample for the example's fastest free motion (589 Hz, ωh = 0.37) and three
/// for its contact motion (1289 Hz), and never a step with `ωh > 0.4`.
#[test]
fn inner_step_rule_bounds_the_rk4_damping_and_frequency_errors() {
    use ambrotor::multibody::{rk4_step_into, Rk4Work};
    use ambrotor::sim::{substeps, MAX_OMEGA_H};
    use std::f64::consts::PI;
    let omega = 2.0 * PI * 589.0;
    let z = MAX_OMEGA_H;
    let h = z / omega;
    let mut x = vec![1.0, 0.0];
    let mut w = Rk4Work::new(2);
    let n = 2000;
    let mut f = |_t: f64, s: &[f64], d: &mut [f64]| {
        d[0] = s[1];
        d[1] = -omega * omega * s[0];
    };
    for k in 0..n {
        rk4_step_into(&mut f, k as f64 * h, &mut x, h, &mut w);
    }
    // Exact: x = A^n cos(n φ), ẋ/ω = −A^n sin(n φ), with A, φ the modulus and argument per step.
    let amp = x[0].hypot(x[1] / omega);
    let zeta = -amp.ln() / (n as f64 * z);
    let phase = (-x[1] / omega).atan2(x[0]);
    let turns = (n as f64 * z / (2.0 * PI)).floor();
    let total = phase.rem_euclid(2.0 * PI) + 2.0 * PI * turns;
    let freq_err = total / (n as f64 * z) - 1.0;
    let (zeta_lead, freq_lead) = (z.powi(5) / 144.0, z.powi(4) / 120.0);
    assert!(
        (zeta / zeta_lead - 1.0).abs() < 0.25,
        "damping {zeta:e} vs {zeta_lead:e}"
    );
    assert!(
        (freq_err.abs() / freq_lead - 1.0).abs() < 0.25,
        "frequency error {freq_err:e} vs {freq_lead:e}"
    );
    assert!(zeta < 7.2e-5 && freq_err.abs() < 2.2e-4);
    let t = 1e-4;
    assert_eq!(substeps(t, 589.14), 1);
    assert_eq!(substeps(t, 1288.65), 3);
    for k in 1..200 {
        let f_hz = 50.0 * k as f64;
        let m = substeps(t, f_hz);
        assert!(2.0 * PI * f_hz * t / m as f64 <= MAX_OMEGA_H * (1.0 + 1e-12));
        assert!(m == 1 || 2.0 * PI * f_hz * t / (m - 1) as f64 > MAX_OMEGA_H);
    }
}
