//! A levitation starts on the backup bearings: the contact of the lift-off is not a touchdown,
//! and a rotor the AMBs lift is reported as lifted off, with its rise time, for a vertical rotor
//! (resting against one side, pulled there by the AMBs' negative stiffness until the current
//! rises) and for a horizontal one (resting at the bottom under gravity).

use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation};

fn levitation(name: &str) -> ambrotor::sim::Summary {
    let text = std::fs::read_to_string(format!("examples/{name}.toml")).expect("example");
    let spec = parse_rotor(&text, name).expect("valid");
    let model = FeModel::new(&spec);
    let chain = SignalChain::from_spec(&spec).expect("chain");
    let mut sim =
        Simulation::for_controllers(&spec, &model, chain, &[ControllerKind::Pid]).expect("sim");
    let opt = sim.options(Scenario::Levitation);
    let mut ctrl = sim.controller(ControllerKind::Pid).expect("controller");
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    assert!(
        r.touchdowns.iter().any(|t| t.time_s <= opt.lift_ramp_s),
        "{name}: starts in contact"
    );
    sim.summary(ControllerKind::Pid, &opt, &r)
}

#[test]
fn the_pid_lifts_both_examples_off_their_backup_bearings() {
    for name in ["seed_rotor", "ufu_amb_rig"] {
        let s = levitation(name);
        let l = s.levitation.as_ref().expect("levitation");
        // Lifted within the 50 ms ramp and the 50 ms it may take to settle off the bearing.
        let t = l.lift_off_s.expect("lifted off");
        assert!(t > 0.0 && t < 0.1, "{name}: {t}");
        assert!(l.rise_time_s.is_finite() && l.rise_time_s > 0.0, "{name}");
        assert!(!s.touchdown, "{name}: {:?}", s.touchdowns);
        assert!(
            s.verdict.starts_with("lifted off at"),
            "{name}: {}",
            s.verdict
        );
    }
}
