//! Rigid modes by their shape on a heavy vertical flywheel whose parallel mode the loop
//! overdamps (`reference/flywheel_rigid.toml`): the two lowest oscillating closed-loop modes at
//! rest are the conical mode and the first bending mode. Reference values from the independent
//! full-FE loop `reference/flywheel_rigid.py` (numpy Euler-Bernoulli FE, the file's transfer
//! functions, its own rigid-body energy share).

use ambrotor::closedloop::{Designer, LoopController};
use ambrotor::study::Study;
use std::path::Path;

const FLYWHEEL: &str = "tests/suite/reference/flywheel_rigid.toml";
/// The script's conical mode at rest (rigid share 1.000), Hz.
const CONICAL_HZ: f64 = 13.1500;
/// The script's first bending mode at rest (rigid share 0.002), Hz.
const BENDING_HZ: f64 = 380.3050;

/// The design names the conical mode, alone, as rigid (its frequency the script's to 1 %: the
/// design model keeps two elastic modes a plane, found 0.33 %); the first bending mode, second
/// by rank among the oscillating modes, is not rigid, and the rigid band ends well below it.
#[test]
fn flywheel_bending_mode_is_not_rigid() {
    let study = Study::load_as_built(Path::new(FLYWHEEL), true).unwrap();
    let spec = &study.spec;
    let designer = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let by_rank: Vec<f64> = designer
        .closed_loop_point(0.0)
        .unwrap()
        .modes
        .iter()
        .filter(|m| m.frequency_hz > 1.0 && m.damping_ratio < 0.99)
        .map(|m| m.frequency_hz)
        .collect();
    assert!(
        (by_rank[0] / CONICAL_HZ - 1.0).abs() < 0.01
            && by_rank
                .iter()
                .skip(1)
                .any(|f| (f / BENDING_HZ - 1.0).abs() < 0.01)
            && by_rank[1] < 1.01 * BENDING_HZ,
        "the second oscillating mode by rank is the bending mode: {by_rank:?}"
    );
    let speeds: Vec<f64> = (0..=20).map(|i| 20.0 * i as f64).collect();
    let d = study.design(&speeds).unwrap();
    assert_eq!(
        d.analyses.rigid_modes_hz.len(),
        1,
        "{:?}",
        d.analyses.rigid_modes_hz
    );
    let conical = d.analyses.rigid_modes_hz[0];
    assert!((conical / CONICAL_HZ - 1.0).abs() < 0.01, "{conical}");
    assert!(
        d.synthesis.rigid_band_hz[1] < 0.5 * BENDING_HZ,
        "rigid band {:?}",
        d.synthesis.rigid_band_hz
    );
    assert!(designer.rigid_ceiling_hz() < 1.1 * BENDING_HZ);
    let bending = |f: f64| (f / BENDING_HZ - 1.0).abs() < 0.1;
    for c in d
        .analyses
        .critical
        .pid
        .iter()
        .filter(|c| bending(c.speed_hz))
    {
        assert_eq!(c.rigid, Some(false), "{c:?}");
    }
}

/// On the whole rotor at rest (analog loop), the closed-loop poles of `modes --amb`'s machinery
/// equal the script's: the conical mode and the first bending mode to 1e-3 in frequency and 1 %
/// in damping ratio, the conical mode in a rigid plane mode, the bending one in the first
/// elastic; no oscillating pole of the parallel mode (overdamped).
#[test]
fn flywheel_whole_rotor_poles_at_rest_equal_the_script() {
    let mut spec = ambrotor::input::load(FLYWHEEL).unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, true);
    let study = Study::new(spec);
    let spec = &study.spec;
    let designer = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let c = designer
        .amb_campbell(study.model(), &[0.0], LoopController::Pid, None, false)
        .unwrap();
    assert!(!c.ideal && c.plane_modes > 4);
    let poles: Vec<_> = c.poles[0].iter().filter(|p| p.frequency_hz > 1.0).collect();
    let near = |f: f64| {
        poles
            .iter()
            .min_by(|a, b| {
                (a.frequency_hz - f)
                    .abs()
                    .total_cmp(&(b.frequency_hz - f).abs())
            })
            .copied()
            .unwrap()
    };
    for (f, zeta, rigid) in [(CONICAL_HZ, 0.62239, true), (BENDING_HZ, 0.00788, false)] {
        let p = near(f);
        assert!((p.frequency_hz / f - 1.0).abs() < 1e-3, "{p:?} vs {f}");
        assert!(
            (p.damping_ratio / zeta - 1.0).abs() < 0.01,
            "{p:?} vs {zeta}"
        );
        assert_eq!(p.mode.unwrap() <= 2, rigid, "{p:?}");
    }
    let rigid_poles = poles.iter().filter(|p| p.mode.is_some_and(|m| m <= 2));
    assert!(
        rigid_poles
            .clone()
            .all(|p| (p.frequency_hz / CONICAL_HZ - 1.0).abs() < 1e-3),
        "one rigid oscillating mode: {:?}",
        rigid_poles.collect::<Vec<_>>()
    );
}
