//! A simulation computes the rotor's open-loop Campbell diagram once, in the study's memo
//! (`Study::rotor_campbell`, the entry `Study::critical_speed_campbell` keeps for 0 to
//! `DESIGN_TOP_HZ`), and a design over the default speeds (0 to 400 Hz) reads that same entry:
//! a `simulate` and a `design` of one rotor file compute one Campbell diagram, and the critical
//! speeds of the two are one set (the same crossings of the same diagram, bit for bit).

use ambrotor::sim::{ControllerKind, Scenario};
use ambrotor::study::{SimulationRequest, Study};

#[test]
fn a_simulation_computes_one_campbell_diagram_which_the_design_shares() {
    let s = Study::load("examples/seed_rotor.toml".as_ref()).unwrap();
    let req = SimulationRequest {
        duration_s: Some(0.01),
        ..SimulationRequest::new(Scenario::Levitation, vec![ControllerKind::Pid])
    };
    let first = s.simulate(&req, |_, _, _| {}).unwrap();
    assert_eq!(s.computations().campbell, 1, "{:?}", s.computations());
    let again = s.simulate(&req, |_, _, _| {}).unwrap();
    assert_eq!(s.computations().campbell, 1, "{:?}", s.computations());
    assert_eq!(first.critical_speeds_hz, again.critical_speeds_hz);
    // `ambrotor design`'s default speeds, 0:400:41.
    let speeds: Vec<f64> = (0..41).map(|i| 400.0 * i as f64 / 40.0).collect();
    let d = s.design(&speeds).unwrap();
    let c = s.computations();
    assert_eq!((c.campbell, c.design), (1, 1), "{c:?}");
    assert!(!first.critical_speeds_hz.is_empty());
    assert_eq!(first.critical_speeds_hz, d.synthesis.critical_speeds_hz);
}
