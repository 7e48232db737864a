//! Touchdown on the backup bearings: the saturating force law, the penalty contact against the
//! closed forms of the linear oscillator and of rolling, the energy balance with contact, the
//! resting and static loads under gravity, the drop and the example's run-up through contact.

use ambrotor::control::Actuator;
use ambrotor::erom::Erom;
use ambrotor::fe::FeModel;
use ambrotor::input::{parse_rotor, RotorSpec};
use ambrotor::multibody::{rk4_step_into, Rk4Work};
use ambrotor::sim::magnet::{MagnetAxis, DEFAULT_SATURATION_T};
use ambrotor::sim::{ControllerKind, NonlinearRotor, Scenario, SignalChain, Simulation, Whirl};
use std::f64::consts::PI;

const G: f64 = 9.80665;

fn example(name: &str) -> RotorSpec {
    let text = std::fs::read_to_string(format!("examples/{name}.toml")).expect("example");
    parse_rotor(&text, name).expect("valid")
}

#[test]
fn saturating_law_is_todays_law_in_the_linear_range_and_bounded_at_the_pole_faces() {
    let spec = example("seed_rotor");
    let amb = &spec.ambs[0];
    let m = MagnetAxis::new(amb, DEFAULT_SATURATION_T);
    let a = Actuator::new(amb);
    let (_, i0, g0) = a.circuit.expect("circuit");
    // Linear range (flux ≤ 0.3 B_s): the unsaturated law to 2 (0.3)^8 / 8 = 1.6e-5 relative.
    for (i, x) in [(0.0, 0.1), (0.2, -0.2), (-0.3, 0.3), (0.5, 0.0)] {
        let (i, x) = (i * i0, x * g0);
        assert!(m.flux_density_t(i, x) < 0.3 * DEFAULT_SATURATION_T);
        let (f, f0) = (m.force(i, x), a.force(i, x));
        assert!((f - f0).abs() <= 2e-5 * f0.abs().max(1e-9), "{f} vs {f0}");
    }
    // At the centre the slopes are k_i and k_s (central differences, step 1e-6 of i0 and g0:
    // truncation ~1e-12, rounding ~1e-10 relative).
    let (di, dx) = (1e-6 * i0, 1e-6 * g0);
    let k_i = (m.force(di, 0.0) - m.force(-di, 0.0)) / (2.0 * di);
    let k_s = (m.force(0.0, dx) - m.force(0.0, -dx)) / (2.0 * dx);
    assert!((k_i / amb.current_gain - 1.0).abs() < 1e-6, "{k_i}");
    assert!((k_s / amb.negative_stiffness - 1.0).abs() < 1e-6, "{k_s}");
    // Bounded: at, beyond and just before the pole face and at the current limit no magnet
    // pulls more than B_s² A cos α / μ0; the old law there is 1e4 times larger.
    let f_sat = m.saturation_force_n();
    let lim = amb.current_limit.expect("limit");
    for x in [0.99 * g0, g0, 1.5 * g0, 10.0 * g0] {
        let f = m.force(lim, x);
        assert!(
            f.is_finite() && f > 0.0 && f <= f_sat * (1.0 + 1e-12),
            "{f} vs {f_sat}"
        );
    }
    assert!(a.force(lim, 0.99 * g0) > 1e3 * f_sat);
    // Saturated: the force approaches F_s (the knee's p = 8: within 1 % at 5 B_s).
    let f = m.force(lim, 0.9 * g0);
    assert!(m.flux_density_t(lim, 0.9 * g0) > 5.0 * DEFAULT_SATURATION_T);
    assert!((f / f_sat - 1.0).abs() < 0.01, "{f} vs {f_sat}");
}

/// The supply bound on the coils' flux linkage `λ = L(g) i`, `|dλ/dt| ≤ V` (`sim::magnet`):
/// at a fixed gap it is the slew `V / L` over a sample; for a gap that moves faster than the
/// supply can follow, the flux stays where it was, the current follows the gap (`i ∝ g`) and
/// the two equal fluxes pull equally: no net force, where a held current would pull with the
/// negative stiffness.
#[test]
fn the_supply_bounds_each_coils_flux_linkage() {
    let spec = example("seed_rotor");
    let m = MagnetAxis::new(&spec.ambs[0], DEFAULT_SATURATION_T);
    let (_, i0, g0) = m.actuator.circuit.expect("circuit");
    let t = 1e-4;
    // Fixed gap: a far command is held to the slew (to round-off).
    for x in [0.0, 0.3 * g0] {
        let step = m.slew_a_per_s(x) * t;
        // At an offset the coil with the smaller gap binds: its L is the larger.
        let rel = m.supply_limited(10.0, (0.1, x), x, t) - 0.1;
        assert!(
            (rel / step - 1.0).abs() < 1e-12,
            "{rel} vs {step} A at x = {x}"
        );
    }
    // A gap that moves 0.2 g0 within a sample of 1e-9 s: the flux is held (to V T / λ =
    // 150 V · 1e-9 s / 8 mWb ≈ 2e-5 relative), the current is −i0 x / g0 in both coils.
    let x = 0.2 * g0;
    let i = m.supply_limited(0.0, (0.0, 0.0), x, 1e-9);
    assert!((i / (-i0 * x / g0) - 1.0).abs() < 1e-4, "{i}");
    assert!(m.force(i, x).abs() < 1e-3 * m.force(0.0, x).abs());
    // Without a supply bound worth the name the command is what the coils get.
    assert_eq!(m.supply_limited(0.05, (0.0, 0.0), x, 1.0), 0.05);
}

/// A free-free steel shaft (0.6 m, 40 mm) with backup bearings, no AMB unless `amb`.
fn shaft(orientation: &str, backups: &str, amb: &str) -> (RotorSpec, Erom) {
    let text = format!(
        "[rotor]\nname = \"t\"\norientation = \"{orientation}\"\n\n[[material]]\nname = \"steel\"\n\
         density = 7850.0\nyoungs_modulus = 2.1e11\npoisson_ratio = 0.3\n\n[[shaft]]\nlength = 0.6\n\
         outer_diameter = 0.04\nmaterial = \"steel\"\nelements = 20\n\n[erom]\nmodes = 2\n\
         stations = [0.0, 0.15, 0.3, 0.45, 0.6]\n\n{backups}\n{amb}\n"
    );
    let spec = parse_rotor(&text, "t.toml").expect("valid");
    let model = FeModel::new(&spec);
    let erom = Erom::identify(&spec, &model).expect("erom");
    (spec, erom)
}

fn backup(z: f64, c: f64, k: f64, d: f64, mu: f64) -> String {
    format!(
        "[[backup_bearing]]\nz = {z}\nclearance = {c}\nstiffness = {k}\ndamping = {d}\nfriction = {mu}\n\
         journal_radius = 0.02\n"
    )
}

/// Integrates the rotor with the held commands; calls `each(t, x, rotor)` at every step.
fn integrate(
    rotor: &mut NonlinearRotor,
    x: &mut [f64],
    cmd: &[f64],
    h: f64,
    duration: f64,
    mut each: impl FnMut(f64, &[f64], &mut NonlinearRotor),
) {
    let mut w = Rk4Work::new(x.len());
    for k in 0..(duration / h).round() as usize {
        let t = k as f64 * h;
        each(t, x, rotor);
        let mut f = |_: f64, xx: &[f64], dx: &mut [f64]| rotor.derivative(xx, cmd, 0.0, dx);
        rk4_step_into(&mut f, t, x, h, &mut w);
        assert!(x.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn resting_contact_forces_equal_the_static_closed_form() {
    // Horizontal shaft on two backup bearings at z = 0.1 and 0.4 (CG at 0.3): statics of the
    // rigid rotor F_1 = W (z_2 − z_G)/(z_2 − z_1) = W/3, F_2 = 2W/3 (two supports: determinate,
    // the shaft's flexibility does not change them). Settled by the contact damping over 1 s;
    // the mean over the last 0.1 s. Tolerance 0.5 %.
    let b = backup(0.1, 1e-4, 1e7, 2000.0, 0.0) + &backup(0.4, 1e-4, 1e7, 2000.0, 0.0);
    let (spec, erom) = shaft("horizontal", &b, "");
    let mut rotor = NonlinearRotor::new(&spec, &erom).expect("rotor");
    let w = erom.target.mass_kg * G;
    let zg = erom.target.cg_z_m;
    let mut x = rotor.initial_state(0.0, 0.0, -1e-4).expect("state");
    let mut sum = [0.0; 2];
    let mut n = 0;
    integrate(&mut rotor, &mut x, &[], 2e-5, 1.0, |t, xx, r| {
        if t >= 0.9 {
            let f = r.contact_at(xx);
            sum[0] += f[0];
            sum[1] += f[1];
            n += 1;
        }
    });
    let exact = [w * (0.4 - zg) / 0.3, w * (zg - 0.1) / 0.3];
    for b in 0..2 {
        let f = sum[b] / n as f64;
        assert!(
            (f / exact[b] - 1.0).abs() < 5e-3,
            "bearing {b}: {f} vs {}",
            exact[b]
        );
    }
}

#[test]
fn one_damped_impact_matches_the_linear_oscillators_closed_form() {
    // Impact at the CG (no tilt) at v0 on k, d: the linear oscillator δ = (v0/ω_d) e^{−σt}
    // sin ω_d t (ω_n² = k/M, σ = d/2M). The penalty force k δ + d δ̇ falls to zero (the law
    // clips it) at ω_d t* = π − atan(d ω_d / (k − d σ)); the rotor leaves with δ̇(t*):
    // restitution e = e^{−σ t*} (cos ω_d t* − σ/ω_d sin ω_d t*) (−: rebounds). Contact at
    // 20 Hz against the first elastic mode at ~560 Hz: the modes' static compliance in series
    // changes the spring by ~1e-3 (the undamped test in sim.rs). Tolerance 1 %.
    let (k, zeta) = (1e5, 0.1);
    let (spec0, erom0) = shaft("vertical", &backup(0.3, 1e-4, k, 0.0, 0.0), "");
    let m = erom0.target.mass_kg;
    let d = 2.0 * zeta * (k * m).sqrt();
    drop((spec0, erom0));
    let (spec, erom) = shaft("vertical", &backup(0.3, 1e-4, k, d, 0.0), "");
    let mut rotor = NonlinearRotor::new(&spec, &erom).expect("rotor");
    let (wn, sigma) = ((k / m).sqrt(), d / (2.0 * m));
    let wd = (wn * wn - sigma * sigma).sqrt();
    let t_star = (PI - (d * wd / (k - d * sigma)).atan()) / wd;
    let e = (-sigma * t_star).exp() * ((wd * t_star).cos() - sigma / wd * (wd * t_star).sin());
    let v0 = 0.01;
    let mut x = rotor.initial_state(0.0, 1e-4, 0.0).expect("state");
    x[0] = v0;
    let h = 1e-5;
    let mut touching = 0usize;
    integrate(&mut rotor, &mut x, &[], h, 2.0 * t_star, |_, xx, r| {
        if r.contact_at(xx)[0] > 0.0 {
            touching += 1;
        }
    });
    let duration = touching as f64 * h;
    assert!(
        (duration / t_star - 1.0).abs() < 0.01,
        "{duration} vs {t_star}"
    );
    assert!(
        (x[0] / v0 / e - 1.0).abs() < 0.01,
        "restitution {} vs {e}",
        x[0] / v0
    );
}

/// The whirl rate (Hz) of backup station 0 and the mean penetration and |slip| / (Ω R) over the
/// last half of a free run of `duration` s from rolling contact at a whirl rate `start` times
/// the kinematic one.
fn whirl_run(mu: f64, start: f64, duration: f64) -> (f64, f64, f64, f64) {
    let (c, k, r_j) = (1e-4, 1e7, 0.02);
    let (spec, erom) = shaft("vertical", &backup(0.3, c, k, 0.0, mu), "");
    let mut rotor = NonlinearRotor::new(&spec, &erom).expect("rotor");
    let m = erom.target.mass_kg;
    // Rolling at whirl rate ψ̇ on radius c + δ: k δ = M ψ̇² (c + δ), ψ̇ (c + δ) = Ω R.
    let psi_dot = 2.0 * PI * 80.0 * start;
    let mut delta = 0.0;
    for _ in 0..50 {
        delta = m * psi_dot * psi_dot * (c + delta) / k;
    }
    let omega = psi_dot * (c + delta) / r_j / start;
    let mut x = rotor.initial_state(omega, c + delta, 0.0).expect("state");
    x[1] = -psi_dot * (c + delta); // backward: ψ̇ < 0 with Ω > 0
    let (mut angle, mut last, mut t0) = (0.0, 0.0, f64::NAN);
    let (mut pen, mut slip, mut n) = (0.0, 0.0, 0usize);
    integrate(&mut rotor, &mut x, &[], 1e-5, duration, |t, xx, r| {
        r.contact_at(xx);
        let (px, py) = r.backup_position(0);
        let a = py.atan2(px);
        if t >= 0.5 * duration {
            if t0.is_nan() {
                t0 = t;
            } else {
                let mut da = a - last;
                da -= 2.0 * PI * (da / (2.0 * PI)).round();
                angle += da;
            }
            pen += px.hypot(py) - c;
            slip += r.contact_detail[0].slip.abs() / (omega * r_j);
            n += 1;
        }
        last = a;
    });
    let rate = angle / (2.0 * PI) / (duration - t0);
    let pen = pen / n as f64;
    let kinematic = -omega * r_j / (c + pen) / (2.0 * PI);
    (rate, kinematic, pen, slip / n as f64)
}

#[test]
fn backward_whirl_rolls_at_the_kinematic_rate_and_slips_with_low_friction() {
    // Started at half the rolling rate: friction μ = 0.3 speeds the whirl up until the rotor
    // rolls (slip below 1 % of the surface speed), at −Ω R/(c + δ) to 1 % (the regularised
    // Coulomb law slides only as much as the friction the whirl still needs).
    let (rate, kin, pen, slip) = whirl_run(0.3, 0.5, 0.3);
    assert!(pen > 0.0);
    assert!(slip < 0.01, "slip {slip}");
    assert!(
        rate < 0.0 && (rate / kin - 1.0).abs() < 0.01,
        "{rate} vs {kin} Hz"
    );
    // μ = 0.002: the friction cannot bring the whirl up to rolling in the same time.
    let (rate, kin, _, slip) = whirl_run(0.002, 0.5, 0.3);
    assert!(slip > 0.2, "slip {slip}");
    assert!((rate / kin - 1.0).abs() > 0.2, "{rate} vs {kin} Hz");
}

#[test]
fn energy_balances_through_contact_with_friction_and_a_magnet() {
    // Horizontal shaft, no modal damping, a constant-current AMB at the middle and two backup
    // bearings with damping and friction: dropped from the centre. Kinetic + strain energy +
    // the normal contact work (spring + damper) + the friction heat − the work of the gravity
    // and magnet forces stays at its start value to 1e-4 of the work done (RK4 at h = 1e-5 s,
    // contact at ~400 Hz: ω h = 0.025).
    let b = backup(0.1, 1e-4, 1e7, 300.0, 0.3) + &backup(0.5, 1e-4, 1e7, 300.0, 0.3);
    let amb = "[[amb]]\nname = \"M\"\nz = 0.3\ncoil_turns = 200.0\npole_area = 4.0e-4\n\
               air_gap = 5.0e-4\nbias_current = 0.4\npole_angle_deg = 22.5\n\n[[sensor]]\n\
               name = \"S\"\nz = 0.3\n";
    let (spec, erom) = shaft("horizontal", &b, amb);
    let mut rotor = NonlinearRotor::new(&spec, &erom).expect("rotor");
    let n = rotor.model.n_states();
    let mut x = rotor.initial_state(0.0, 2e-5, 0.0).expect("state");
    x[1] = 0.02;
    let e0 = rotor.model.energy(&x[..n]);
    let cmd = [0.1, -0.2];
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    let mut touched = false;
    integrate(&mut rotor, &mut x, &cmd, 1e-5, 0.2, |_, xx, r| {
        let e = r.model.energy(&xx[..n]);
        let contact: f64 = (0..2)
            .map(|b| r.normal_work(xx, b) + r.friction_energy(xx, b))
            .sum();
        let ext = r.external_work(xx);
        touched |= r.contact_at(xx).iter().any(|f| *f > 0.0);
        let bal = e.kinetic + e.strain + contact - ext - e0.kinetic - e0.strain;
        worst = worst.max(bal.abs());
        scale = scale.max(ext.abs()).max(contact.abs());
    });
    assert!(touched);
    let heat: f64 = (0..2).map(|b| rotor.friction_energy(&x, b)).sum();
    assert!(heat > 0.0);
    assert!(worst < 1e-4 * scale, "balance {worst} J of {scale} J");
}

#[test]
fn horizontal_rotor_hangs_at_the_designs_static_currents_and_a_vertical_one_carries_none() {
    // The rig without its DSP chain (the default rate, ideal lags): its PID alone is unstable
    // as built with the chain (an elastic mode grows from rest), which is not this test's subject.
    let text = crate::common::without_chain("examples/ufu_amb_rig.toml");
    let spec = parse_rotor(&text, "ufu_amb_rig").expect("valid");
    let model = FeModel::new(&spec);
    let loads = ambrotor::closedloop::gravity::static_loads(&spec, &model.mass_properties())
        .expect("loads");
    let mut sim =
        Simulation::new(&spec, &model, SignalChain::from_spec(&spec).expect("chain")).expect("sim");
    let g0 = sim.air_gap_m();
    // Without the static current the controllers' integrators must pick the weight up: after
    // 1 s the y currents equal F / k_i of the design's static load to 1e-3.
    let mut opt = sim.options(Scenario::Unbalance { speed_hz: 0.0 });
    opt.duration_s = 1.0;
    opt.record_every = 1;
    opt.static_current_a.clear();
    let mut ctrl = sim.controller(ControllerKind::Pid).expect("controller");
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    for (a, l) in loads.iter().enumerate() {
        let i = *r.history.current_a[2 * a + 1].last().expect("current");
        assert!(
            (i / l.control_current_a - 1.0).abs() < 1e-3,
            "{}: {i} vs {}",
            l.amb,
            l.control_current_a
        );
        let y = *r.history.sensor_m[2 * a + 1].last().expect("y");
        assert!(y.abs() < 1e-3 * g0, "{}: sag {y}", l.amb);
    }
    // With it (the DSP's static current), the rotor hangs centred from the start.
    let opt = sim.options(Scenario::Unbalance { speed_hz: 0.0 });
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    assert!(
        r.max_displacement_m.iter().all(|d| *d < 1e-3 * g0),
        "{:?}",
        r.max_displacement_m
    );
    // The vertical example carries no radial static load.
    let seed = example("seed_rotor");
    let m = FeModel::new(&seed);
    let s = Simulation::new(&seed, &m, SignalChain::default()).expect("sim");
    assert!(s.static_current_a.is_empty() && s.rotor.weights.is_empty());
}

#[test]
fn a_drop_falls_freely_onto_the_backup_bearings_and_the_run_stays_finite() {
    // UFU rig at 60 Hz: power lost at 50 ms, the rotor falls freely through the 0.2 mm
    // clearance (closed form below; tolerance 3 %: the contact is seen at the 0.1 ms sample
    // grid, 1.6 % of the fall, and the modes' gyroscopic split at 60 Hz is left out).
    let spec = example("ufu_amb_rig");
    let model = FeModel::new(&spec);
    let mut sim =
        Simulation::new(&spec, &model, SignalChain::from_spec(&spec).expect("chain")).expect("sim");
    let mut opt = sim.options(Scenario::Drop {
        speed_hz: 60.0,
        deceleration_hz_per_s: Some(20.0),
    });
    opt.duration_s = 0.5;
    let mut ctrl = sim.controller(ControllerKind::Pid).expect("controller");
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    assert!(r.diverged_at_s.is_none());
    let s = sim.summary(ControllerKind::Pid, &opt, &r);
    let d = s.drop.as_ref().expect("drop");
    // Each station falls from where it hung at the fault: rigid free fall plus the modes
    // springing back from their static sag (free-free elastic modes take no modal force from
    // a uniform gravity field), y_b(t) = y_b0 − g t²/2 + Σ_r u_r(z_b) q_r0 (cos ω_r t − 1).
    let h = &r.history;
    let k = h
        .time_s
        .iter()
        .position(|t| *t >= d.fault_s)
        .expect("fault");
    let mut x = sim
        .rotor
        .initial_state(2.0 * PI * 60.0, 0.0, 0.0)
        .expect("state");
    let currents = sim.static_current_a.clone();
    sim.rotor.hang(&mut x, &currents);
    let erom = &sim.design.erom;
    let lin = ambrotor::erom::LinearErom::new(erom);
    let n = erom.modes.len();
    let o = sim.rotor.model.q_offset();
    let fall = (0..2)
        .map(|b| {
            let z = sim.rotor.backups[b].z;
            let row = lin
                .station_row(z, ambrotor::erom::Direction::Y)
                .expect("row");
            let y0 = h.backup_m[2 * b + 1][k];
            (1..20000)
                .map(|i| i as f64 * 1e-6)
                .find(|&t| {
                    let modal: f64 = (0..n)
                        .map(|r| {
                            row[2 + n + 2 + r]
                                * x[o + 8 + n + r]
                                * ((erom.modes[r].omega_rad_s * t).cos() - 1.0)
                        })
                        .sum();
                    y0 - 0.5 * G * t * t + modal <= -2e-4
                })
                .expect("falls")
        })
        .fold(f64::INFINITY, f64::min);
    let t = d.time_to_contact_s.expect("contact");
    assert!((t / fall - 1.0).abs() < 0.03, "{t} vs {fall}");
    assert!(s.touchdown && d.peak_contact_force_n.iter().all(|f| *f > 0.0));
    // Inside the clearance: the penetration is the bearing's deflection, far below the gap.
    assert!(
        s.max_penetration_m.iter().all(|p| *p < 0.1 * 2e-4),
        "{:?}",
        s.max_penetration_m
    );
    assert!(d.friction_energy_j >= 0.0);
    assert!(s.verdict.contains("touched down"), "{}", s.verdict);
    let _ = Whirl::Backward;
}
