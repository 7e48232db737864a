//! Silent failures of the control design made loud: each test failed before.

use ambrotor::closedloop::{axes, design, gain_notes, pids_for, DesignError, TuningError};
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::plant::{rotor_plant, PlantKind};

fn example_text() -> String {
    std::fs::read_to_string("examples/seed_rotor.toml").unwrap()
}

/// With no elastic critical speed in the speed range the weight search has nothing to reduce:
/// before, `worst` stayed +∞, the first weight (1e-8) was taken and reported as meeting 10 dB.
#[test]
fn no_critical_speed_is_not_a_met_target() {
    let spec = parse_rotor(&example_text(), "seed_rotor.toml").unwrap();
    let model = FeModel::new(&spec);
    let d = design(&spec, &model, &[0.0, 10.0, 20.0]).unwrap();
    assert!(
        d.synthesis.critical_speeds_hz.is_empty(),
        "{:?}",
        d.synthesis.critical_speeds_hz
    );
    assert!(!d.synthesis.weight.met);
    let why = d.synthesis.weight.unmet.clone().unwrap();
    assert!(why.contains("no elastic critical speed"), "{why}");
}

/// AMBs named `A1` and `A1_top`: each axis gets its own AMB's gain (before, `A1_top_x` matched
/// the prefix `A1_` and took A1's gain).
#[test]
fn amb_names_sharing_a_prefix_keep_their_gains() {
    let text = example_text()
        .replace("name = \"B2\"", "name = \"A1\"")
        .replace("name = \"B6\"", "name = \"A1_top\"");
    let spec = parse_rotor(&text, "prefix.toml").unwrap();
    let model = FeModel::new(&spec);
    let lin = LinearErom::new(&Erom::identify(&spec, &model).unwrap());
    let plant = rotor_plant(&lin, &spec, 0.0, PlantKind::Amb).unwrap();
    let ax = axes(&plant, &spec).unwrap();
    let pids = pids_for(&spec.controller.pid, &ax, &[100.0, 200.0]);
    for (a, p) in ax.iter().zip(&pids) {
        let want = if a.amb == "A1" { 100.0 } else { 200.0 };
        assert_eq!(p.gain, want, "{}", a.name);
    }
    assert_eq!(ax.iter().filter(|a| a.amb == "A1_top").count(), 2);
}

/// One AMB cannot levitate the 4 rigid DOF: said up front, before any tuning or Riccati
/// numerics (before: an LQ "does not stabilise" error, or a PID tuning miss).
#[test]
fn one_amb_is_refused_with_the_root_cause() {
    let text = example_text();
    let start = text.find("[[amb]]\nname = \"B6\"").unwrap();
    let end = start + text[start..].find("\n\n").unwrap();
    let one = format!("{}{}", &text[..start], &text[end..]);
    let spec = parse_rotor(&one, "one_amb.toml").unwrap();
    assert_eq!(spec.ambs.len(), 1);
    let model = FeModel::new(&spec);
    match design(&spec, &model, &[0.0]) {
        Err(DesignError::Tuning(TuningError::TooFewAxes { ambs: 1, .. })) => {}
        other => panic!("{:?}", other.map(|d| d.synthesis.gains)),
    }
}

/// A gain of 4.7e7 A/m (what `k_i = 0.01 N/A` was tuned to): the design notes that it turns
/// sensor noise into more current than the AMB carries, and that a tenth of the air gap demands
/// more than the current limit (before: not a word); a given `current_limit` is said to be
/// unused by the linear design. The example's own gains (~1e3 A/m) give no gain note.
#[test]
fn saturating_gain_is_noted() {
    let spec = parse_rotor(&example_text(), "seed_rotor.toml").unwrap();
    let opts = &spec.controller.design;
    let notes = gain_notes(&spec, &[4.7e7, 4.7e7], opts);
    assert!(
        notes
            .iter()
            .any(|n| n.contains("AMB B2") && n.contains("sensor noise")),
        "{notes:?}"
    );
    assert!(notes.iter().any(|n| n.contains("air gap")), "{notes:?}");
    let quiet = gain_notes(&spec, &[1000.0, 1000.0], opts);
    assert!(
        quiet
            .iter()
            .all(|n| n.contains("not used by the linear design")),
        "{quiet:?}"
    );
    assert_eq!(quiet.len(), 2);
}
