//! The digital loop as the simulation runs it, sample by sample (the controller's difference
//! equations of `DigitalController::step`, the plant held by ZOH), against the exact
//! discrete-time response of the same linear loop, `z[k+1] = M z[k] + G d` (powers of the
//! one-sample transition matrix of `sim::stability`): a step of disturbance current at one
//! axis, from rest, at a speed between two points of the gain schedule.

use ambrotor::closedloop::rejection::sampled_part;
use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::sim::stability::{plant_at, transition};
use ambrotor::sim::{ControllerKind, SignalChain, Simulation};
use ambrotor::statespace::StateSpace;
use faer::Mat;

/// Both sides are the same linear recursion computed two ways (scalar loops against matrix
/// products), so they agree to round-off: 1e-9 of the largest reading over 3000 samples
/// (0.3 s, several periods of the slowest rigid mode), for PID, PID + LQ and PID + LQG.
#[test]
fn step_response_of_the_digital_loop_is_its_exact_discrete_response() {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    let spec = parse_rotor(&text, "seed_rotor.toml").unwrap();
    let model = FeModel::new(&spec);
    let sim = Simulation::new(&spec, &model, SignalChain::ideal(10_000.0)).unwrap();
    let speed_hz = 97.3;
    let (a_p, b_i, c_p) = plant_at(&sim.design, speed_hz);
    for kind in [ControllerKind::Pid, ControllerKind::Lq, ControllerKind::Lqg] {
        let mut ctrl = sim.controller(kind).unwrap();
        let t = 1.0 / ctrl.sample_rate_hz;
        let n = b_i.ncols();
        let part = StateSpace::new(
            a_p.clone(),
            b_i.clone(),
            c_p.clone(),
            Mat::zeros(n, n),
            None,
        );
        let sp = sampled_part(&part.unwrap(), &ctrl.chain, t).unwrap();
        let m = transition(&sim.design, &ctrl, speed_hz).unwrap();
        let (na, ns) = (ctrl.n_axes, sp.phi.nrows());
        let d = 0.01; // A, at axis 0
        let steps = 3000;

        // Sample by sample, as the simulation does.
        let mut x = Mat::<f64>::zeros(ns, 1);
        let mut cur = vec![0.0; na];
        let mut sim_y = Vec::with_capacity(steps);
        for _ in 0..steps {
            let y: Vec<f64> = (0..na).map(|k| (&sp.c * &x)[(k, 0)]).collect();
            let xp: Vec<f64> = sp.plant_states.iter().map(|&i| x[(i, 0)]).collect();
            ctrl.step(&y, speed_hz, &xp, &mut cur);
            sim_y.push(y);
            let u = Mat::from_fn(na, 1, |k, _| cur[k] + if k == 0 { d } else { 0.0 });
            x = &sp.phi * &x + &sp.gamma * &u;
        }

        // The exact discrete response of the loop.
        let n = m.nrows();
        let g = Mat::from_fn(n, 1, |i, _| if i < ns { sp.gamma[(i, 0)] * d } else { 0.0 });
        let mut z = Mat::<f64>::zeros(n, 1);
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for y in &sim_y {
            for (k, yk) in y.iter().enumerate() {
                let exact: f64 = (0..ns).map(|i| sp.c[(k, i)] * z[(i, 0)]).sum();
                worst = worst.max((exact - yk).abs());
                scale = scale.max(exact.abs());
            }
            z = &m * &z + &g;
        }
        assert!(scale > 1e-9, "{kind:?}: no response ({scale:e} m)");
        assert!(
            worst <= 1e-9 * scale,
            "{kind:?}: {worst:e} m against a response of {scale:e} m"
        );
    }
}
