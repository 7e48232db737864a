//! The chain as built is resolved once from the rotor file: `[controller.chain]` with each AMB's
//! `[controller.amb.<name>.chain]` override, two axes per AMB in file order; AMBs at different
//! rates are refused naming the AMB.

use ambrotor::control::{AxisChain, ControllerError, SignalChain};
use ambrotor::input::{parse_rotor, Discretisation};

/// The seed example with `extra` appended.
fn seed_with(extra: &str) -> ambrotor::input::RotorSpec {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    parse_rotor(&format!("{text}\n{extra}"), "seed_override.toml").unwrap()
}

/// An override of B6's amplifier and delay reaches B6's two axes only; the other keys (rate,
/// rule) come from `[controller.chain]`; the file's table of each AMB is the resolved chain's
/// table of its axes, key for key (exact: the same values copied).
#[test]
fn the_file_defaults_and_overrides_are_resolved_once() {
    let spec =
        seed_with("[controller.amb.B6.chain]\namplifier_bandwidth_hz = 3000.0\ndelay_s = 2.0e-5\n");
    let chain = SignalChain::from_spec(&spec).unwrap();
    assert_eq!(chain.sample_rate_hz, Some(20_000.0));
    assert_eq!(chain.discretisation, Discretisation::Tustin);
    let common = AxisChain {
        amplifier_bandwidth_hz: Some(5000.0),
        sensor_bandwidth_hz: None,
        delay_s: 0.0,
        pade_order: 2,
    };
    let b6 = AxisChain {
        amplifier_bandwidth_hz: Some(3000.0),
        sensor_bandwidth_hz: None,
        delay_s: 2.0e-5,
        pade_order: 2,
    };
    assert_eq!(chain.axes, vec![common, common, b6, b6]);
    assert!(!chain.is_ideal());
    let tables = chain.axis_tables(4);
    for (i, amb) in spec.ambs.iter().enumerate() {
        let file = spec.controller.radial.for_amb(&amb.name).chain;
        assert_eq!(tables[2 * i], file, "{}", amb.name);
        assert_eq!(tables[2 * i + 1], file, "{}", amb.name);
    }
}

/// B6 sampled at 10 kHz beside the file's 20 kHz: one DSP cannot run both, refused naming B6
/// and both rates.
#[test]
fn an_amb_at_another_rate_is_refused_naming_it() {
    let spec = seed_with("[controller.amb.B6.chain]\nsample_rate_hz = 10000.0\n");
    let e = SignalChain::from_spec(&spec).unwrap_err();
    assert_eq!(
        e,
        ControllerError::MixedSampleRates {
            amb: "B6".into(),
            rate_hz: 10_000.0,
            other_hz: 20_000.0,
        }
    );
    assert!(
        e.to_string()
            .contains("AMB B6 is sampled at 10000 Hz, another at 20000 Hz"),
        "{e}"
    );
}

/// B6 discretised by ZOH where the loop's rule is Tustin: one DSP runs one rule, so the chain is
/// refused (not resolved with the loop's rule in place of B6's own).
#[test]
fn an_amb_with_another_rule_is_refused() {
    let spec = seed_with("[controller.amb.B6.chain]\ndiscretisation = \"zoh\"\n");
    assert_ne!(
        spec.controller.radial.chain.discretisation,
        Discretisation::Zoh,
        "the example's own rule must differ from B6's for this test"
    );
    assert_eq!(
        SignalChain::from_spec(&spec).unwrap_err(),
        ControllerError::MixedSampling
    );
    assert_eq!(
        SignalChain::as_written(&spec).unwrap_err(),
        ControllerError::MixedSampling
    );
}
