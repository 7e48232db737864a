//! Time simulation (`ambrotor::sim`) and the exported controller (`ambrotor::export`).

use ambrotor::closedloop::{axes, Augmented};
use ambrotor::control::Actuator;
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::export::to_c;
use ambrotor::fe::FeModel;
use ambrotor::input::{parse_rotor, RotorSpec};
use ambrotor::multibody::{rk4_step_into, Rk4Work};
use ambrotor::plant::{rotor_plant, PlantKind};
use ambrotor::sim::{
    ControllerKind, DigitalController, Discretisation, NonlinearRotor, RunOptions, Scenario,
    SignalChain, Simulation, SpeedProfile,
};
use faer::c64;
use std::f64::consts::PI;
use std::sync::OnceLock;

use crate::common::random;

fn seed_text(extra: &str) -> String {
    let base = std::fs::read_to_string("examples/seed_rotor.toml").expect("example rotor");
    format!("{base}\n{extra}")
}

/// The example rotor with the test tables (backup bearings, G 6.3 unbalance, run-up).
fn seed() -> &'static (RotorSpec, FeModel, Simulation) {
    static S: OnceLock<(RotorSpec, FeModel, Simulation)> = OnceLock::new();
    S.get_or_init(|| {
        let tables = std::fs::read_to_string("tests/data/sim_tables.toml").expect("tables");
        let spec = parse_rotor(&seed_text(&tables), "seed+sim.toml").expect("valid");
        let model = FeModel::new(&spec);
        // The law by zero-order hold, as these tests' figures are stated (the file's rule,
        // Tustin by default, is the other one the DSP can run).
        let chain =
            SignalChain::default().with_discretisation(ambrotor::input::Discretisation::Zoh);
        let sim = Simulation::new(&spec, &model, chain).expect("simulation");
        (spec, model, sim)
    })
}

#[test]
fn force_law_is_linear_for_small_motion_and_follows_its_closed_form_near_the_gap() {
    let (spec, _, _) = seed();
    let a = Actuator::new(&spec.ambs[0]);
    let (_, _, g0) = a.circuit.expect("circuit");
    // i = 0: f = k i0² 4 g0 x / (g0² − x²)², so f / (k_s x) = 1 / (1 − (x/g0)²)² exactly.
    for r in [1e-4, 1e-3, 1e-2, 0.1, 0.5, 0.9] {
        let x = r * g0;
        let ratio = a.force(0.0, x) / a.linear_force(0.0, x);
        let exact = 1.0 / (1.0 - r * r).powi(2);
        assert!(
            (ratio / exact - 1.0).abs() < 1e-12,
            "x/g0 {r}: {ratio} vs {exact}"
        );
    }
    // Small motion and current: the linear law, relative error O(x/g0 + i/i0)² (1e-3 → ~1e-6).
    let (k_i, i0) = (a.current_gain, a.circuit.expect("circuit").1);
    let (x, i) = (1e-3 * g0, 1e-3 * i0);
    let f_lin = k_i * i + a.negative_stiffness * x;
    assert!((a.force(i, x) / f_lin - 1.0).abs() < 1e-5);
}

#[test]
fn discrete_controller_matrices_are_the_zoh_of_the_continuous_ones() {
    let (_, _, sim) = seed();
    let c = sim.controller(ControllerKind::Pid).expect("controller");
    let (a, b) = (&sim.design.a_c, &sim.design.b_c);
    let (n, m) = (a.nrows(), b.ncols());
    let t = 1.0 / c.sample_rate_hz;
    // Independent reference: RK4 with 2000 steps over one sample of ẋ = A x + B u, from x = e_j
    // (column j of Φ) and from x = 0 with u = e_j held (column j of Γ); RK4's own error at
    // |λ| h < 1e-3 is below 1e-14. Tolerance 1e-8 of the column's largest entry: the Padé
    // exponential of the augmented [A B; 0 0] T (norm ~ ω_f² T ~ 1e4 for the 2 kHz filter)
    // loses about ‖·‖ ε in its squarings.
    let mut work = Rk4Work::new(n);
    let steps = 2000;
    let h = t / steps as f64;
    for col in 0..n + m {
        let mut x = vec![0.0; n];
        let mut u = vec![0.0; m];
        if col < n {
            x[col] = 1.0;
        } else {
            u[col - n] = 1.0;
        }
        let mut f = |_: f64, x: &[f64], dx: &mut [f64]| {
            for i in 0..n {
                dx[i] = (0..n).map(|j| a[(i, j)] * x[j]).sum::<f64>()
                    + (0..m).map(|j| b[(i, j)] * u[j]).sum::<f64>();
            }
        };
        for s in 0..steps {
            rk4_step_into(&mut f, s as f64 * h, &mut x, h, &mut work);
        }
        let scale = x.iter().fold(1e-30f64, |s, v| s.max(v.abs()));
        for (i, xi) in x.iter().enumerate() {
            let d = if col < n {
                c.phi_c[i * n + col]
            } else {
                c.gamma_c[i * m + col - n]
            };
            assert!((d - xi).abs() <= 1e-8 * scale, "({i}, {col}): {d} vs {xi}");
        }
    }
}

/// A free-free steel shaft with one backup bearing at its middle, without AMBs.
fn drop_rotor(stiffness: f64, damping: f64) -> (RotorSpec, Erom) {
    let extra = format!(
        "[erom]\nmodes = 2\nstations = [0.0, 0.15, 0.3, 0.45, 0.6]\n\n[[backup_bearing]]\nz = 0.3\n\
         clearance = 1.0e-4\nstiffness = {stiffness}\ndamping = {damping}\nfriction = 0.0\n"
    );
    let spec = crate::common::shaft(0.6, 0.04, 20, "", &extra);
    let model = FeModel::new(&spec);
    let erom = Erom::identify(&spec, &model).expect("erom");
    (spec, erom)
}

/// Runs the uncontrolled rotor from the state `x` for `duration` s with step `h`; returns the
/// times and the contact force at each step.
fn free_run(rotor: &mut NonlinearRotor, x: &mut [f64], h: f64, duration: f64) -> Vec<(f64, f64)> {
    let mut work = Rk4Work::new(x.len());
    let mut out = Vec::new();
    let steps = (duration / h).round() as usize;
    for k in 0..steps {
        let f = rotor.contact_at(x)[0];
        out.push((k as f64 * h, f));
        let mut d = |_: f64, xx: &[f64], dx: &mut [f64]| rotor.derivative(xx, &[], 0.0, dx);
        rk4_step_into(&mut d, k as f64 * h, x, h, &mut work);
    }
    out
}

#[test]
fn dropped_rotor_bounces_as_the_penalty_closed_form_says() {
    // Undamped penalty contact at the centre of gravity (no tilt): a half period of the spring
    // k on the mass, with the elastic modes' static compliance at the station in series,
    // k_eff = 1 / (1/k + Σ u_r²/(μ_r ω_r²)); contact time π √(M / k_eff), the rotor leaves at
    // the speed it arrived. Contact at ~20 Hz, the first elastic mode ~560 Hz: the modes follow
    // quasi-statically to (20/560)² ≈ 1e-3; tolerance 1 %.
    let k = 1.0e5;
    let (spec, erom) = drop_rotor(k, 0.0);
    let mut rotor = NonlinearRotor::new(&spec, &erom).expect("rotor");
    let w = erom.mesh.translation_weights(0.3).expect("station");
    let compliance: f64 = erom
        .modes
        .iter()
        .map(|m| {
            let u: f64 = w.iter().map(|&(i, c)| c * m.shape[i]).sum();
            u * u / (m.modal_mass_kg * m.omega_rad_s * m.omega_rad_s)
        })
        .sum();
    let k_eff = 1.0 / (1.0 / k + compliance);
    let mass = erom.target.mass_kg;
    let t_contact = PI * (mass / k_eff).sqrt();
    let v0 = 0.01;
    let mut x = rotor.initial_state(0.0, 1.0e-4, 0.0).expect("state");
    x[0] = v0; // V_x: moving into the bearing
    let h = 2e-5;
    let hist = free_run(&mut rotor, &mut x, h, 1.5 * t_contact);
    let touching: Vec<f64> = hist.iter().filter(|p| p.1 > 0.0).map(|p| p.0).collect();
    let duration = touching.last().expect("contact") - touching[0] + h;
    assert!(
        (duration / t_contact - 1.0).abs() < 0.01,
        "contact {duration} s vs closed form {t_contact} s"
    );
    // After the bounce the rotor moves back out at −v0 (no damping): momentum M V_x.
    assert!(
        (x[0] / -v0 - 1.0).abs() < 0.01,
        "rebound {} vs {}",
        x[0],
        -v0
    );
}

#[test]
fn no_contact_force_inside_the_clearance() {
    let (spec, erom) = drop_rotor(1.0e7, 100.0);
    let mut rotor = NonlinearRotor::new(&spec, &erom).expect("rotor");
    // From 0.2 c toward the bearing at 1 mm/s for 0.05 s: it travels 0.5 c, stays inside.
    let mut x = rotor.initial_state(0.0, 2.0e-5, 0.0).expect("state");
    x[0] = 1e-3;
    let hist = free_run(&mut rotor, &mut x, 1e-4, 0.05);
    assert!(hist.iter().all(|p| p.1 == 0.0));
    // The same at 3 mm/s crosses the clearance (0.8 c travel + 0.2 c start): contact appears.
    let mut x = rotor.initial_state(0.0, 2.0e-5, 0.0).expect("state");
    x[0] = 3e-3;
    let hist = free_run(&mut rotor, &mut x, 1e-5, 0.05);
    assert!(hist.iter().any(|p| p.1 > 0.0));
}

#[test]
fn exported_c_controller_reproduces_the_rust_one() {
    let (_, _, sim) = seed();
    let dir = tempfile::tempdir().expect("tempdir");
    // Tustin gives the controller a feed-through D_c: the C has it too.
    for (kind, disc) in [
        (ControllerKind::Pid, Discretisation::Zoh),
        (ControllerKind::Lqg, Discretisation::Zoh),
        (ControllerKind::Lqg, Discretisation::Tustin),
    ] {
        let mut ctrl =
            DigitalController::new(&sim.design, kind, &sim.chain, disc).expect("controller");
        if disc == Discretisation::Tustin {
            assert!(ctrl.d_c.iter().any(|v| *v != 0.0));
        }
        let (h, c) = to_c(&ctrl);
        let exe = crate::common::compile_c_controller(dir.path(), &h, &c);
        let na = ctrl.n_axes;
        let steps = 300;
        let r = random(steps * (na + 1), 7);
        let samples: Vec<(f64, Vec<f64>)> = (0..steps)
            .map(|k| {
                let speed = 200.0 + 190.0 * r[k * (na + 1)];
                (
                    speed,
                    (0..na).map(|a| 1e-5 * r[k * (na + 1) + 1 + a]).collect(),
                )
            })
            .collect();
        let (worst, scale) = crate::common::c_against_rust(&exe, &mut ctrl, &samples);
        assert!(
            worst <= 1e-12 * scale.max(1.0),
            "{kind:?}: C and Rust differ by {worst} A (largest command {scale} A)"
        );
    }
}

#[test]
fn small_unbalance_steady_state_equals_the_linear_closed_loop_response() {
    // Unbalance at the B2 AMB station (so the linear model's AMB-force input carries it),
    // 20 Hz, PID + LQ, 40 kHz control (the sampling's phase lag at 20 Hz, 1.5 samples, 0.27°,
    // is below the 1 % tolerance). Reference: the continuous closed loop of eq. 30-33 with the
    // gain at 20 Hz, force phasors F_x = U Ω², F_y = −j U Ω².
    let extra = "[[unbalance]]\nz = 0.5582\namount = 2.0e-6\nangle_deg = 30.0\n";
    let spec = parse_rotor(&seed_text(extra), "seed+u.toml").expect("valid");
    let model = FeModel::new(&spec);
    let chain = SignalChain::ideal(40_000.0);
    let mut sim = Simulation::new(&spec, &model, chain).expect("simulation");
    let speed_hz = 20.0;
    let mut ctrl = sim.controller(ControllerKind::Lq).expect("controller");
    let opt = RunOptions {
        duration_s: 0.5,
        speed: SpeedProfile::constant(speed_hz),
        offset: (0.0, 0.0),
        lift_ramp_s: 0.0,
        record_every: 1,
        substeps: None,
        power_loss_s: None,
        static_current_a: Vec::new(),
    };
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    let h = &r.history;
    // Least squares of y(t) = a cos Ωt + b sin Ωt over the last 0.1 s (2 periods).
    let w = 2.0 * PI * speed_hz;
    let (mut s, mut rhs) = ([[0.0; 2]; 2], [0.0; 2]);
    for (k, &t) in h.time_s.iter().enumerate().filter(|(_, &t)| t >= 0.4) {
        let (c, sn) = ((w * t).cos(), (w * t).sin());
        let y = h.sensor_m[0][k];
        s[0][0] += c * c;
        s[0][1] += c * sn;
        s[1][1] += sn * sn;
        rhs[0] += c * y;
        rhs[1] += sn * y;
    }
    s[1][0] = s[0][1];
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    let a = (rhs[0] * s[1][1] - rhs[1] * s[0][1]) / det;
    let b = (s[0][0] * rhs[1] - s[1][0] * rhs[0]) / det;
    let sim_phasor = c64::new(a, -b); // y = Re(Y e^{jΩt})

    let erom = Erom::identify(&spec, &model).expect("erom");
    let lin = LinearErom::new(&erom);
    let plant = rotor_plant(&lin, &spec, w, PlantKind::Amb).expect("plant");
    let ax = axes(&plant, &spec).expect("axes");
    let aug = Augmented::new(&plant, &ax, &sim.design.filter, &sim.design.pids).expect("aug");
    // The gain the controller uses at 20 Hz: interpolated between its grid points.
    let (j, wt) = ctrl.interpolation(speed_hz);
    let sch = &sim.design.schedule;
    let k = &sch[j].k * faer::Scale(1.0 - wt) + &sch[j + 1].k * faer::Scale(wt);
    let u = 2.0e-6 * w * w;
    let e = c64::new(30f64.to_radians().cos(), 30f64.to_radians().sin());
    let (fx, fy) = (e * u, e * c64::new(0.0, -u));
    let g = |d: usize| {
        aug.disturbance_response(Some(&k), d)
            .expect("ss")
            .evaluate(c64::new(0.0, w))
            .expect("frf")[(0, 0)]
    };
    let lin_phasor = g(0) * fx + g(1) * fy;
    let rel = (sim_phasor - lin_phasor).norm() / lin_phasor.norm();
    assert!(
        rel < 0.01,
        "simulated {sim_phasor:?} vs linear {lin_phasor:?}: {rel:.2e}"
    );
}

/// The paper's purpose with the controller a DSP can run: PID + LQG (discrete Kalman filter with
/// its degree of stability, the design's digital controller at 10 kHz, ZOH) takes the example
/// on its nonlinear model (force law with bias and coil currents, negative stiffness) through
/// all three critical speeds on the file's run-up (0 to 378 Hz at 40 Hz/s), with an ISO
/// 21940-11 G 1.0 unbalance at the disk (z = 0.1007 m, 1.0 mm/s at 378 Hz): no divergence, no
/// touchdown, no saturation. Measured: max 1.2 µm, max current 0.43 A.
///
/// The limit, measured (`ambrotor simulate ROTOR runup` with `[[unbalance]]` tables): with G 1.6
/// it still passes (max 0.19 mm, 0.93 A); with G 2.5 (the CLI's default) PID + LQG runs away
/// at 322 Hz while PID + LQ (full state measured) passes with 0.18 A; with the G 6.3 two-plane
/// tables of `tests/data/sim_tables.toml` PID + LQ touches down too. The cause is the current
/// a force at the disk costs PID + LQG: on the linear design model at 328.6 Hz spin,
/// |i_B6 / F_disk| = 8.8e-3 A/N against 5.8e-4 A/N for PID + LQ, so G 2.5's 47 N there asks
/// 0.42 A of B6, beyond its 0.4 A bias (one coil off, the negative stiffness grows, the run
/// leaves the linear range). Two sensors per plane cannot estimate the state for forces at
/// three planes (both AMBs and the disk): adding the disk to the filter's noise model at ten
/// times the recovery level cuts that current to 1.4e-3 A/N but puts PID + LQG's peak response
/// to AMB-station forces 4-15 dB above PID + LQ's at the critical speeds (2-5 dB without it),
/// which costs the elastic-peak targets. With the full state
/// (PID + LQ) or with bigger AMBs the G 2.5 run passes.
#[test]
fn example_runup_passes_every_critical_speed_with_lqg() {
    let text = seed_text("[[unbalance]]\nz = 0.1007\ngrade = 1.0\nmax_speed_hz = 378.0\n");
    let spec = parse_rotor(&text, "seed+g1.toml").expect("valid");
    let model = FeModel::new(&spec);
    let chain = SignalChain::from_spec(&spec).expect("chain");
    let mut sim = Simulation::new(&spec, &model, chain).expect("simulation");
    assert!(sim.design.recovery.met, "{:?}", sim.design.recovery.unmet);
    let opt = sim.options(Scenario::Runup);
    let mut ctrl = sim.controller(ControllerKind::Lqg).expect("controller");
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    let s = sim.summary(ControllerKind::Lqg, &opt, &r);
    eprintln!(
        "σ_i = {} A, α = {} 1/s: max {:?} m, {:?} A",
        sim.design.recovery.estimator.recovery_current_a,
        sim.design.recovery.estimator.min_decay_per_s,
        s.max_displacement_m,
        s.max_current_a
    );
    assert!(r.diverged_at_s.is_none());
    assert!(s.ran_away_at_hz.is_none());
    assert!(!s.touchdown, "{:?}", s.touchdowns);
    assert!(!s.current_saturated);
    // Well inside the linear range of the force law: displacement ≪ the 0.5 mm air gap.
    assert!(
        s.max_displacement_m.iter().all(|x| *x < 1e-5),
        "{:?}",
        s.max_displacement_m
    );
    assert_eq!(s.passed_critical_speeds_hz, sim.design.critical_speeds_hz);
    assert_eq!(s.passed_critical_speeds_hz.len(), 3);
}
