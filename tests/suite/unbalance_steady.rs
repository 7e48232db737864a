//! `simulate unbalance --speed`: the steady 1× response the nonlinear simulation settles to,
//! fitted over whole revolutions at the end of the run, against the linear closed-loop response
//! of the same sampled loop (`sim::stability::unbalance_response`: the EROM plant linearised at
//! the hanging rotor's operating point, the chain, the DSP's difference equations, the
//! unbalance force held exactly over each sample), for every controller the simulation runs.
//! A controller whose loop is unstable as built at that speed is reported unstable and not
//! fitted.

use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::sim::stability::{least_stable_pole, unbalance_response, unbalance_response_about};
use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation};
use faer::c64;

/// Why 0.5 % holds. The unbalance is a quarter of the file's default (ISO G 2.5 at the run-up's
/// end), so the orbit stays within about 1 % of the air gap: the force law's cubic terms move
/// the 1× response by (x/g)², below 1e-4. The run lasts twice the `n` samples in which the
/// least stable pole decays to 1e-6 (`ρⁿ = 1e-6`, ρ the loop's spectral radius), and the fit
/// takes its second half: the transient left in the window is below 1e-6 of the start's (the
/// start's transient, the observer and the unbalance switched on at rest, can be a hundred
/// times the steady orbit: PID + LQG on the UFU rig drifts 47 µm off centre), and the fit's residual, which holds whatever is not 1×, is asserted
/// below 1e-3 of the 1× amplitude. The fit runs over
/// whole revolutions at one sample per 1/f_s, so the 1× and constant terms are orthogonal to
/// round-off. What is left is the multibody rotor's nonlinearity in its tilts and the
/// hold of the unbalance force evaluated at RK4's substeps: both far below 0.5 %.
const TOL: f64 = 5e-3;

fn check(path: &str, speed_hz: f64, max_duration_s: f64) {
    let text = std::fs::read_to_string(path).unwrap();
    let probe = parse_rotor(&text, path).unwrap();
    let model = FeModel::new(&probe);
    let m = model.mass_properties().mass_kg;
    let z = probe
        .disks
        .iter()
        .max_by(|a, b| a.mass.total_cmp(&b.mass))
        .map_or(model.mass_properties().cg_z_m, |d| d.z);
    let chain = SignalChain::from_spec(&probe).unwrap();
    let mut sim = Simulation::new(&probe, &model, chain.clone()).unwrap();
    let end = sim.runup.end_hz;
    let amount = 0.25 * m * 2.5e-3 / (2.0 * std::f64::consts::PI * end);
    let text = format!("{text}\n[[unbalance]]\nz = {z}\namount = {amount}\nangle_deg = 30.0\n");
    let spec = parse_rotor(&text, path).unwrap();
    sim = Simulation::new(&spec, &model, chain).unwrap();
    let mut fitted = 0;
    for kind in ControllerKind::ALL {
        let mut ctrl = sim.controller(kind).unwrap();
        let (rho, f, zeta) = least_stable_pole(&sim.design, &ctrl, speed_hz).unwrap();
        let settle = if rho < 1.0 {
            1e-6f64.ln() / rho.ln() / ctrl.sample_rate_hz
        } else {
            0.1
        };
        let mut opt = sim.options(Scenario::Unbalance { speed_hz });
        opt.duration_s = (2.0 * settle).max(0.2);
        assert!(
            opt.duration_s <= max_duration_s,
            "{kind:?}: settles in {settle:.2} s"
        );
        opt.record_every = 1;
        let r = sim.run(&mut ctrl, &opt, |_, _| {}).unwrap();
        let s = sim.summary(kind, &opt, &r);
        let l = s.loop_at_speed.clone().unwrap();
        assert_eq!(l.spectral_radius, rho);
        eprintln!(
            "{path} {kind:?} at {speed_hz} Hz: rho {rho:.6}, least stable pole {f:.2} Hz, zeta {zeta:.4}"
        );
        if rho >= 1.0 {
            assert!(!l.stable && s.steady_state.is_empty(), "{kind:?}: {s:?}");
            assert!(s.verdict.contains("UNSTABLE at"), "{}", s.verdict);
            continue;
        }
        // A stable loop under the small unbalance stays within the bias.
        assert!(
            s.current_beyond_bias.is_empty(),
            "{kind:?}: {:?}",
            s.current_beyond_bias
        );
        // Where the run settled: each axis' mean coil current over the fit's window and its
        // station's displacement at the end (its 1× part is below 1 % of the offset it corrects).
        let h = &r.history;
        let from = h.len() / 2;
        let op: Vec<(f64, f64)> = (0..ctrl.n_axes)
            .map(|k| {
                let c = &h.current_a[k][from..];
                (
                    c.iter().sum::<f64>() / c.len() as f64,
                    sim.rotor.amb_position(k),
                )
            })
            .collect();
        let reference = unbalance_response_about(&sim, &spec, &ctrl, (speed_hz, &op)).unwrap();
        let centred = unbalance_response(&sim, &spec, &ctrl, speed_hz).unwrap();
        for (k, axis) in sim.design.axes.iter().enumerate() {
            let fit = &s.steady_state[axis.sensor_output];
            let p = c64::new(
                fit.phase_deg.to_radians().cos(),
                fit.phase_deg.to_radians().sin(),
            ) * fit.amplitude_m;
            let err = (p - reference[k]).norm() / reference[k].norm();
            let off = (p - centred[k]).norm() / centred[k].norm();
            eprintln!(
                "  {}: simulated {:.6e} m {:.3} deg, linear {:.6e} m {:.3} deg, error {err:.2e} (about the centre {off:.2e}), op {:?}, residual {:.2e}",
                fit.signal,
                fit.amplitude_m,
                fit.phase_deg,
                reference[k].norm(),
                reference[k].im.atan2(reference[k].re).to_degrees(),
                op[k],
                fit.residual
            );
            assert!(err < TOL, "{kind:?} {}: {err:.2e}", fit.signal);
            assert!(fit.residual < 1e-3, "{kind:?} {}: not steady", fit.signal);
        }
        fitted += 1;
    }
    assert!(
        fitted > 0,
        "no controller is stable as built at {speed_hz} Hz"
    );
}

#[test]
fn seed_steady_unbalance_response_equals_the_linear_sampled_loop() {
    check("examples/seed_rotor.toml", 60.0, 5.0);
}

#[test]
fn ufu_steady_unbalance_response_equals_the_linear_sampled_loop() {
    check("examples/ufu_amb_rig.toml", 60.0, 6.0);
}

/// The seed under PID + LQG (stable as built at 60 Hz) with 40 times the small unbalance above
/// (ten times the file's default): the control current beyond the static one exceeds the AMBs'
/// 0.4 A bias, and the flag names the AMB, the speed and a peak that is the largest recorded
/// |i − i_s| (checked here from the history), above the bias.
#[test]
fn a_large_unbalance_is_flagged_beyond_the_bias() {
    let path = "examples/seed_rotor.toml";
    let text = std::fs::read_to_string(path).unwrap();
    let probe = parse_rotor(&text, path).unwrap();
    let model = FeModel::new(&probe);
    let m = model.mass_properties().mass_kg;
    let chain = SignalChain::from_spec(&probe).unwrap();
    let sim =
        Simulation::for_controllers(&probe, &model, chain.clone(), &[ControllerKind::Lqg]).unwrap();
    let amount = 10.0 * m * 2.5e-3 / (2.0 * std::f64::consts::PI * sim.runup.end_hz);
    let z = probe
        .disks
        .iter()
        .max_by(|a, b| a.mass.total_cmp(&b.mass))
        .unwrap()
        .z;
    let text = format!("{text}\n[[unbalance]]\nz = {z}\namount = {amount}\n");
    let spec = parse_rotor(&text, path).unwrap();
    let mut sim =
        Simulation::for_controllers(&spec, &model, chain, &[ControllerKind::Lqg]).unwrap();
    let mut opt = sim.options(Scenario::Unbalance { speed_hz: 60.0 });
    opt.duration_s = 0.3;
    opt.record_every = 1;
    let mut ctrl = sim.controller(ControllerKind::Lqg).unwrap();
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).unwrap();
    let s = sim.summary(ControllerKind::Lqg, &opt, &r);
    assert!(!s.current_beyond_bias.is_empty(), "{}", s.verdict);
    for b in &s.current_beyond_bias {
        let a = sim.ambs.iter().position(|n| *n == b.amb).unwrap();
        let peak = [2 * a, 2 * a + 1]
            .iter()
            .flat_map(|&k| {
                let i_s = sim.static_current_a.get(k).copied().unwrap_or(0.0);
                r.history.current_a[k].iter().map(move |i| (i - i_s).abs())
            })
            .fold(0.0, f64::max);
        assert_eq!(b.peak_a, peak);
        assert!(
            b.peak_a > b.bias_a && (b.bias_a - 0.4).abs() < 1e-12,
            "{b:?}"
        );
        assert!(
            (b.from_hz - 60.0).abs() < 1e-9 && (b.to_hz - 60.0).abs() < 1e-9,
            "{b:?}"
        );
        assert!(
            s.verdict.contains(&format!(
                "{} needed more than its bias current at 60 Hz",
                b.amb
            )),
            "{}",
            s.verdict
        );
    }
}
