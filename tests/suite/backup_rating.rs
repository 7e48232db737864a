//! The backup bearing's `load_rating`: validated at its key, given in both examples, and the
//! touchdown verdict judged against it (within, beyond, or not judged without a rating).

use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation};

fn example_text(name: &str) -> String {
    std::fs::read_to_string(format!("examples/{name}.toml")).expect("example")
}

#[test]
fn a_load_rating_that_is_not_positive_is_refused_at_its_key_and_line() {
    let text = example_text("ufu_amb_rig").replace("load_rating = 10200.0", "load_rating = -1.0");
    let line = 1 + text[..text.find("load_rating = -1.0").expect("key")]
        .matches('\n')
        .count();
    let e = parse_rotor(&text, "rig.toml")
        .expect_err("refused")
        .to_string();
    assert!(e.contains("backup_bearing[0].load_rating"), "{e}");
    assert!(e.starts_with(&format!("rig.toml:{line}:")), "{e}");
}

#[test]
fn both_examples_rate_their_backup_bearings() {
    // The static load ratings C0 of a 6005 (seed) and a 6007 (UFU rig) deep-groove ball
    // bearing, as the files state.
    for (name, c0) in [("seed_rotor", 6550.0), ("ufu_amb_rig", 10200.0)] {
        let spec = parse_rotor(&example_text(name), name).expect("valid");
        let b = &spec.sim.backup_bearings;
        assert!(!b.is_empty(), "{name}");
        assert!(b.iter().all(|b| b.load_rating == Some(c0)), "{name}");
    }
}

#[test]
fn a_drops_touchdown_is_judged_against_the_load_rating() {
    // The UFU rig dropped at 60 Hz (power lost at 50 ms): the rotor lands on both bearings.
    // One run, judged three ways: rated far above its peak force, rated below it, not rated.
    let spec = parse_rotor(&example_text("ufu_amb_rig"), "rig").expect("valid");
    let model = FeModel::new(&spec);
    let chain = SignalChain::from_spec(&spec).expect("chain");
    let mut sim = Simulation::new(&spec, &model, chain).expect("sim");
    let mut opt = sim.options(Scenario::Drop {
        speed_hz: 60.0,
        deceleration_hz_per_s: Some(20.0),
    });
    opt.duration_s = 0.3;
    let mut ctrl = sim.controller(ControllerKind::Pid).expect("controller");
    let r = sim.run(&mut ctrl, &opt, |_, _| {}).expect("run");
    let s = sim.summary(ControllerKind::Pid, &opt, &r);
    assert!(s.touchdown, "{}", s.verdict);
    let peak = s.peak_contact_force_n.iter().copied().fold(0.0, f64::max);
    assert!(peak > 0.0);
    // The file's rating (10.2 kN) against the peak of this gentle drop.
    for l in &s.backup_load {
        assert_eq!(l.load_rating_n, Some(10200.0));
        assert_eq!(l.within_rating, Some(l.peak_contact_force_n <= 10200.0));
    }
    let json = serde_json::to_value(&s).expect("json");
    assert!(
        json["backup_load"][0]["within_rating"].is_boolean(),
        "{json}"
    );

    for b in &mut sim.rotor.backups {
        b.load_rating = Some(0.5 * peak);
    }
    let s = sim.summary(ControllerKind::Pid, &opt, &r);
    let worst = s
        .backup_load
        .iter()
        .find(|l| l.peak_contact_force_n == peak)
        .expect("worst");
    assert_eq!(worst.within_rating, Some(false));
    assert!(
        s.verdict.contains("× its load rating") && s.verdict.contains("beyond what the bearing"),
        "{}",
        s.verdict
    );
    assert!(s.verdict.contains("2.0 × its load rating"), "{}", s.verdict);

    for b in &mut sim.rotor.backups {
        b.load_rating = None;
    }
    let s = sim.summary(ControllerKind::Pid, &opt, &r);
    assert!(s.backup_load.iter().all(|l| l.within_rating.is_none()));
    assert!(s.verdict.contains("could not be judged"), "{}", s.verdict);
    let json = serde_json::to_value(&s).expect("json");
    assert!(json["backup_load"][0]["within_rating"].is_null(), "{json}");
}
