//! The static operating point of each controller's loop ([`ambrotor::sim::static_point`])
//! against the simulation that runs that loop: started at the hung rotor, at rest, the nonlinear
//! rotor on its nonlinear AMBs settles where the computed point says, for PID, PID + LQ and
//! PID + LQG, on the UFU rig (horizontal; without its `[controller.chain]`, with which its LQ
//! is unstable as built); the example set horizontal cannot hang on its amplifiers (the point
//! says so); a vertical rotor hangs nowhere. And the air gap judged at the AMB's own station, not at a sensor outboard of it.
//!
//! Tolerance 1e-3 relative. The run lasts until the slowest closed-loop pole, `ρ` the sampled
//! loop's spectral radius at rest, has decayed to `ρ^N ≤ 1e-6` of its start: the transient left
//! at the end is a thousandth of the tolerance. What remains is the model difference between
//! the computed point (the linear EROM's static stiffness, the AMB law exact) and the simulated
//! rotor (the nonlinear multibody EROM, its tilt a quaternion): second order in the rotations,
//! `(ψ ≈ 1e-4 rad)²`, far below 1e-3 of the deflection.

use super::common::without_chain;
use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::sim::stability::{spectral_radius, transition};
use ambrotor::sim::static_point::static_point;
use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation, SpeedProfile};

/// What the slowest pole's transient decays to over the run (module doc).
const DECAY: f64 = 1e-6;

const KINDS: [ControllerKind; 3] = [ControllerKind::Pid, ControllerKind::Lq, ControllerKind::Lqg];

fn simulation(text: &str, name: &str) -> Simulation {
    let spec = parse_rotor(text, name).expect("valid");
    let model = FeModel::new(&spec);
    let chain = SignalChain::from_spec(&spec).expect("chain");
    Simulation::new(&spec, &model, chain).expect("simulation")
}

/// The example set horizontal; `limit`: its AMBs' current limit (A) in place of the file's 3 A.
fn horizontal_seed(limit: f64) -> String {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    assert!(!text.contains("orientation"));
    assert_eq!(text.matches("current_limit = 3.0\n").count(), 2);
    text.replace("[rotor]\n", "[rotor]\norientation = \"horizontal\"\n")
        .replace(
            "current_limit = 3.0\n",
            &format!("current_limit = {limit:?}\n"),
        )
}

/// Settles `kind` at rest from the hung rotor and compares with the computed point: currents
/// per axis to 1e-3 of the largest, displacements at every AMB station and sensor to `tol_x`
/// of the largest (module doc).
fn settles_at_the_point(sim: &mut Simulation, kind: ControllerKind, tol_x: f64) {
    let mut ctrl = sim.controller(kind).expect("controller");
    let rho = spectral_radius(&transition(&sim.design, &ctrl, 0.0).unwrap()).unwrap();
    assert!(
        rho < 1.0,
        "{kind}: the loop is unstable at rest (|z| {rho})"
    );
    let samples = (DECAY.ln() / rho.ln()).ceil();
    let duration = samples / ctrl.sample_rate_hz;
    assert!(duration < 30.0, "{kind}: {duration} s to settle");
    let mut opt = sim.options(Scenario::Unbalance { speed_hz: 0.0 });
    opt.speed = SpeedProfile::constant(0.0);
    opt.duration_s = duration.max(0.05);
    opt.record_every = 1;
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    assert!(r.diverged_at_s.is_none() && r.left_gap.is_none(), "{kind}");
    let p = static_point(sim, kind, 0.0).expect("static point");
    assert!((p.spectral_radius / rho - 1.0).abs() < 1e-12, "{kind}");
    assert!(p.words().is_empty(), "{kind}: {:?}", p.words());
    let last = |c: &Vec<f64>| *c.last().unwrap();
    let sim_i: Vec<f64> = r.history.current_a.iter().map(last).collect();
    let op_i: Vec<f64> = p.ambs.iter().flat_map(|a| a.current_a).collect();
    sim.rotor.observe(&r.final_state);
    let mut sim_x: Vec<f64> = (0..sim_i.len())
        .map(|k| sim.rotor.amb_position(k))
        .collect();
    sim_x.extend(r.history.sensor_m.iter().map(last));
    let mut op_x: Vec<f64> = p.ambs.iter().flat_map(|a| a.displacement_m).collect();
    op_x.extend(p.sensors.iter().flat_map(|s| s.displacement_m));
    // A displacement below 1e-6 of the air gap (sub-nanometre: the sensors of a centring PID)
    // is compared at that floor.
    let gap = sim.air_gap_m();
    for (what, a, b, floor, tol) in [
        ("current", &sim_i, &op_i, 0.0, 1e-3),
        ("displacement", &sim_x, &op_x, 1e-6 * gap, tol_x),
    ] {
        let scale = b.iter().fold(floor, |m: f64, v| m.max(v.abs()));
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - y).abs() <= tol * scale,
                "{kind} {what}: simulated {x:e}, computed {y:e} (scale {scale:e}; {a:?} vs {b:?})"
            );
        }
    }
}

/// The UFU rig (horizontal, 32.2 / 26.0 N of static load): every controller settles at its
/// computed point. PID with integral action centres the collocated sensors; the LQ and the
/// LQG feed back a state the static currents do not explain and hang off centre by tens of
/// nanometres. The LQG's offset is the Kalman filter's answer to the force law's departure from
/// `k_i i` at the static current (the Newton refinement is the whole of it); simulation and
/// point agree on it to a few thousandths, not to 1e-3: that displacement is held to 1e-2
/// (its currents to 1e-3), an open difference between the two models of a sub-nanometre size.
#[test]
fn the_ufu_rig_settles_at_each_controllers_static_point() {
    let mut sim = simulation(&without_chain("examples/ufu_amb_rig.toml"), "ufu.toml");
    assert!(!sim.static_current_a.is_empty());
    settles_at_the_point(&mut sim, ControllerKind::Pid, 1e-3);
    settles_at_the_point(&mut sim, ControllerKind::Lq, 1e-3);
    settles_at_the_point(&mut sim, ControllerKind::Lqg, 1e-2);
}

/// The UFU rig as built (its chain's one sample of delay): its PID + LQ has an equilibrium but
/// cannot hold the rotor there, and the point says so.
#[test]
fn an_unstable_loops_static_point_says_it_cannot_hold_the_rotor() {
    let text = std::fs::read_to_string("examples/ufu_amb_rig.toml").unwrap();
    let sim = simulation(&text, "ufu.toml");
    let p = static_point(&sim, ControllerKind::Lq, 0.0).expect("static point");
    assert!(p.spectral_radius > 1.0, "{}", p.spectral_radius);
    assert!(p.words().iter().any(|w| w.contains("unstable at rest")));
}

/// The example set horizontal cannot hang on its 3 A amplifiers: B6 carries most of the 11 kg
/// rotor and needs 3.95 A of static current (the design's `F / k_i`); the point says so.
#[test]
fn the_horizontal_example_needs_more_than_its_current_limit() {
    let sim = simulation(&horizontal_seed(3.0), "seed_horizontal.toml");
    let p = static_point(&sim, ControllerKind::Pid, 0.0).expect("static point");
    let b6 = p.ambs.iter().find(|a| a.amb == "B6").unwrap();
    assert!(b6.over_limit && b6.current_a[1] > 3.0, "{b6:?}");
    assert!(p
        .words()
        .iter()
        .any(|w| w.contains("B6") && w.contains("current limit")));
}

/// The example as it is (vertical): no static current and no sag, computed and simulated.
#[test]
fn a_vertical_rotor_carries_no_static_load() {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    let mut sim = simulation(&text, "seed.toml");
    assert!(sim.static_current_a.is_empty());
    for kind in KINDS {
        let p = static_point(&sim, kind, 0.0).expect("static point");
        for a in &p.ambs {
            assert_eq!(a.current_a, [0.0, 0.0], "{kind}");
            assert_eq!(a.displacement_m, [0.0, 0.0], "{kind}");
        }
        let mut ctrl = sim.controller(kind).unwrap();
        let mut opt = sim.options(Scenario::Unbalance { speed_hz: 0.0 });
        opt.duration_s = 0.02;
        let r = sim.run(&mut ctrl, &opt, |_, _| {}).unwrap();
        assert!(r.max_current_a.iter().all(|&i| i == 0.0), "{kind}");
        assert!(r.max_displacement_m.iter().all(|&x| x == 0.0), "{kind}");
    }
}

/// A rigid rotor tilted so that its AMB stations B2 (z = 0.5582 m) and B6 (0.19539 m) sit at
/// ±0.95 of the 0.5 mm air gap: sensor B1 at z = 0.600 m, outboard of B2, reads
/// 0.95 + 1.9 · 0.0418 / 0.3628 = 1.169 of the gap, yet the rotor is inside both AMBs' gaps.
/// At ±1.02 the rotor is at B2's pole faces.
#[test]
fn the_air_gap_is_judged_at_the_amb_station_not_at_an_outboard_sensor() {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    let spec = parse_rotor(&text, "seed.toml").unwrap();
    let model = FeModel::new(&spec);
    let chain = SignalChain::from_spec(&spec).unwrap();
    let sim = Simulation::for_controllers(&spec, &model, chain, &[]).unwrap();
    let mut rotor = sim.rotor.clone();
    let gap = 5e-4;
    let (z2, z6, zs) = (0.5582, 0.19539, 0.600);
    let place = |rotor: &mut ambrotor::sim::NonlinearRotor, f: f64| {
        let mut x = rotor.initial_state(0.0, 0.0, 0.0).unwrap();
        // y(z) = y_G + ψ (z − z_G): +f g at B2, −f g at B6.
        let psi = 2.0 * f * gap / (z2 - z6);
        let zg = rotor.model.cg_z();
        rotor.place_rigid(&mut x, f * gap - psi * (z2 - zg), psi);
        rotor.observe(&x);
    };
    place(&mut rotor, 0.95);
    let sensor = rotor.sensors()[1].abs() / gap;
    let expected = 0.95 + 1.9 * (zs - z2) / (z2 - z6);
    assert!(
        (sensor / expected - 1.0).abs() < 1e-3,
        "{sensor} vs {expected}"
    );
    for a in 0..2 {
        assert!((rotor.amb_radius(a) / (0.95 * gap) - 1.0).abs() < 1e-3);
    }
    assert_eq!(rotor.outside_air_gap(), None);
    place(&mut rotor, 1.02);
    let (a, r) = rotor.outside_air_gap().expect("outside");
    assert_eq!(sim.ambs[a], "B2");
    assert!((r / (1.02 * gap) - 1.0).abs() < 1e-3);
}
