//! The critical speeds of the machine as built (`closedloop/design/whole_campbell.rs`): the
//! crossings with 1× of PID alone's loop as the DSP runs it (20 kHz, Tustin, the chain) on the
//! whole rotor, and the rigid modes by their shape, on the seed example.

use ambrotor::closedloop::whole_campbell::NO_PEAK_DAMPING;
use ambrotor::closedloop::{crossings, Designer};
use ambrotor::modal::Whirl;
use ambrotor::study::Study;
use std::f64::consts::PI;

fn seed_as_built() -> Study {
    let mut spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    Study::new(spec)
}

/// Each crossing is where a pole of the loop has the damped frequency of the speed: the poles
/// computed afresh at the crossing speed hold one of the same plane mode and whirl within
/// 1e-3 Hz of it (the refinement stops at 1e-4 Hz) with the listed damping (1e-6). The
/// crossings equal the design model's (the EROM, chain by Padé and hold by T/2, its own
/// crossing search on a 2 Hz grid) to 0.5 % in speed and 0.005 in ζ: the two models differ
/// in their truncation and in the hold's approximation, not in the rotor. A forward and a
/// backward crossing 1.05 Hz apart (the parallel rigid mode) are two, each with its whirl;
/// every mode's forward crossing rises with the speed faster than its backward one (the
/// gyroscopic split); none is overdamped beyond a resonance peak.
#[test]
fn seed_crossings_are_the_loop_poles_at_one_times_the_speed() {
    let study = seed_as_built();
    let spec = &study.spec;
    let d = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let (list, rotor) = d
        .pid_criticals(study.model(), &d.crossing_grid(400.0))
        .unwrap();
    let pid = d.pid_as_run().unwrap();
    assert!(list.len() >= 7, "{list:?}");
    for c in &list {
        assert!(c.damping_ratio < NO_PEAK_DAMPING, "{c:?}");
        let poles = d.poles_with(Some(&rotor), c.speed_hz, &pid).unwrap();
        let p = poles
            .iter()
            .filter(|p| p.mode == c.mode && p.whirl == c.whirl && p.frequency_hz > 0.0)
            .min_by(|a, b| {
                (a.frequency_hz - c.speed_hz)
                    .abs()
                    .total_cmp(&(b.frequency_hz - c.speed_hz).abs())
            })
            .unwrap();
        assert!((p.frequency_hz - c.speed_hz).abs() < 1e-3, "{c:?} vs {p:?}");
        assert!(
            (p.damping_ratio - c.damping_ratio).abs() < 1e-6,
            "{c:?} vs {p:?}"
        );
    }
    let grid: Vec<f64> = (0..=200).map(|i| 2.0 * i as f64).collect();
    let points: Vec<_> = grid
        .iter()
        .map(|&s| d.closed_loop_point(s).unwrap())
        .collect();
    let model = crossings(&points);
    for m in &model {
        let near = list
            .iter()
            .min_by(|a, b| {
                (a.speed_hz - m.speed_hz)
                    .abs()
                    .total_cmp(&(b.speed_hz - m.speed_hz).abs())
            })
            .unwrap();
        assert!(
            (near.speed_hz / m.speed_hz - 1.0).abs() < 5e-3,
            "{m:?} vs {near:?}"
        );
        assert!(
            (near.damping_ratio - m.damping_ratio).abs() < 5e-3,
            "{m:?} vs {near:?}"
        );
    }
    assert_eq!(model.len(), list.len(), "{model:?} vs {list:?}");
    let tie = list.windows(2).any(|w| {
        (w[1].speed_hz - w[0].speed_hz) < 1.5
            && w[0].whirl == Some(Whirl::Backward)
            && w[1].whirl == Some(Whirl::Forward)
            && w[0].mode == w[1].mode
    });
    assert!(tie, "{list:?}");
    for f in list.iter().filter(|c| c.whirl == Some(Whirl::Forward)) {
        for b in list
            .iter()
            .filter(|c| c.whirl == Some(Whirl::Backward) && c.mode == f.mode)
        {
            assert!(f.frequency_slope > b.frequency_slope, "{f:?} vs {b:?}");
        }
    }
}

/// The rigid modes by shape: at rest the PID loop's modes whose kinetic energy the reference
/// body carries are the tuned 35 and 85 Hz modes (to 1e-6, the tuning's accuracy); the first
/// bending mode (189 Hz) is not among them, and the elastic crossings (the LQ targets) are
/// those of the bending modes only.
#[test]
fn seed_rigid_modes_are_found_by_shape() {
    let study = seed_as_built();
    let spec = &study.spec;
    let d = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let aug0 = d.augmented(0.0).unwrap();
    let shaped = d.rigid_shaped(&aug0).unwrap();
    for target in [35.0, 85.0] {
        assert!(
            shaped
                .iter()
                .any(|m| (m.frequency_hz / target - 1.0).abs() < 1e-6),
            "{shaped:?}"
        );
    }
    assert!(
        shaped
            .iter()
            .all(|m| (m.frequency_hz / 189.0 - 1.0).abs() > 0.05),
        "{shaped:?}"
    );
    let (rigid, band) = d.rigid_band(&aug0).unwrap();
    assert_eq!(rigid.len(), 2, "{rigid:?}");
    assert!(
        band[0] < 35.0 && band[1] > 85.0 && band[1] < 189.0,
        "{band:?}"
    );
    let (list, _) = d
        .pid_criticals(study.model(), &d.crossing_grid(400.0))
        .unwrap();
    let targets = ambrotor::closedloop::whole_campbell::lq_targets_hz(&list);
    assert!(!targets.is_empty());
    for t in &targets {
        let c = list.iter().find(|c| c.speed_hz == *t).unwrap();
        assert_eq!(c.rigid, Some(false), "{c:?}");
    }
}

/// In the UFU rig's loop sampled at 20 kHz the 18th plane mode (20.27 kHz at rest, undamped
/// in the file) is seen aliased near 270 Hz, where its gyroscopic split met 1× at 241.6 and
/// 306.4 Hz: no speed of the machine (unbalance at 1× does not excite a 20 kHz mode). Every
/// listed crossing is a mode seen at its own frequency: its plane mode's frequency at rest is
/// below the Nyquist frequency, and the LQ targets are the elastic ones of the bending modes.
#[test]
fn ufu_crossings_leave_out_aliased_modes() {
    let mut spec = ambrotor::input::load("examples/ufu_amb_rig.toml").unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    let study = Study::new(spec);
    let spec = &study.spec;
    let d = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let (list, rotor) = d
        .pid_criticals(study.model(), &d.crossing_grid(400.0))
        .unwrap();
    let nyquist = 0.5 * spec.controller.radial.chain.sample_rate_hz.unwrap();
    assert!(rotor.omega.iter().any(|w| w / (2.0 * PI) > nyquist));
    assert!(list.len() >= 10, "{list:?}");
    for c in &list {
        let rest = rotor.omega[c.mode.unwrap() - 1] / (2.0 * PI);
        assert!(rest < nyquist, "{c:?} of a {rest} Hz mode");
    }
    let targets = ambrotor::closedloop::whole_campbell::lq_targets_hz(&list);
    assert!(targets.len() >= 2, "{targets:?}");
    for t in &targets {
        let c = list.iter().find(|c| c.speed_hz == *t).unwrap();
        assert_eq!(c.rigid, Some(false), "{c:?}");
        assert!(c.mode.unwrap() > rotor.rigid, "{c:?}");
    }
}

/// The API 617 rows at the machine's critical speeds: one per crossing of each controller
/// (speed, whirl, mode exactly the crossing's); a forward crossing the unbalance response
/// peaks at takes that peak's amplification factor, and for a lightly damped mode it is the
/// single mode's `1/(2ζ)` to 25 % (the response peak is the mode's resonance plus the other
/// modes' background, and the half-power width is read off a 401-speed grid); a backward
/// crossing, which the forward test unbalance of this isotropic rotor does not excite, takes
/// `1/(2ζ)` and says so; one where the loop is unstable (ζ < 0) has none.
#[test]
fn seed_api617_rows_are_at_the_crossings() {
    use ambrotor::closedloop::api617_crossings::AmplificationSource;
    let study = seed_as_built();
    let d = study.design(&[0.0, 100.0, 200.0, 300.0, 400.0]).unwrap();
    let rows = &d.analyses.api617_crossings;
    for (list, crossings) in [
        (&rows.pid, &d.analyses.critical.pid),
        (&rows.lq, &d.analyses.critical.lq),
        (&rows.lqg, &d.analyses.critical.lqg),
    ] {
        assert_eq!(list.len(), crossings.len());
        for (r, c) in list.iter().zip(crossings) {
            assert_eq!(r.crossing, *c);
            assert_eq!(r.check.speed_hz, c.speed_hz);
        }
    }
    let mut from_response = 0;
    for r in &rows.pid {
        let c = &r.crossing;
        match r.amplification_source {
            AmplificationSource::Response => {
                from_response += 1;
                assert_eq!(c.whirl, Some(Whirl::Forward), "{r:?}");
                let af = r.check.amplification_factor.unwrap();
                if c.damping_ratio < 0.15 {
                    let single = 0.5 / c.damping_ratio;
                    assert!((af / single - 1.0).abs() < 0.25, "{r:?}: {af} vs {single}");
                }
            }
            AmplificationSource::Damping => {
                let af = r.check.amplification_factor.unwrap();
                assert!((af - 0.5 / c.damping_ratio).abs() < 1e-12, "{r:?}");
            }
            AmplificationSource::None => {
                assert!(c.damping_ratio <= 0.0, "{r:?}");
                assert_eq!(r.check.amplification_factor, None);
            }
        }
    }
    assert!(from_response >= 1, "{:?}", rows.pid);
    assert!(rows
        .pid
        .iter()
        .any(|r| r.crossing.whirl == Some(Whirl::Backward)
            && r.amplification_source == AmplificationSource::Damping));
}

/// At rest a mode's x and y copies are one repeated pole whose whirl label is the round-off's;
/// spinning, it splits into a forward and a backward branch. Both branches are crossings: with
/// both copies at rest labelled backward (as round-off may leave them), a forward pole at
/// 9.6 Hz and a backward one at 8.9 Hz at 10 Hz give two crossings, one per whirl, each where
/// the straight line between the grid speeds meets 1×: `f(s) = f_0 + (f_1 − f_0) s / 10`
/// meets `s` at `s = f_0 / (1 − (f_1 − f_0) / 10)` (exact in floating point to 1e-12).
#[test]
fn a_repeated_pole_at_rest_is_followed_into_both_whirls() {
    use ambrotor::closedloop::whole_campbell::machine_crossings;
    use ambrotor::closedloop::whole_rotor::LoopPole;
    let pole = |speed_hz: f64, frequency_hz: f64, whirl: Whirl| LoopPole {
        speed_hz,
        frequency_hz,
        damping_ratio: 0.1,
        growth_per_s: -0.1 * 2.0 * PI * frequency_hz,
        radius: None,
        round_off: 0.0,
        mode: Some(2),
        whirl: Some(whirl),
    };
    let at_rest = vec![
        pole(0.0, 9.2, Whirl::Backward),
        pole(0.0, 9.2, Whirl::Backward),
    ];
    let spinning = vec![
        pole(10.0, 8.9, Whirl::Backward),
        pole(10.0, 9.6, Whirl::Forward),
    ];
    let list = machine_crossings(&[at_rest, spinning], 2);
    for c in both_whirls_of_the_pole_at_9_2_hz(&list) {
        assert_eq!(c.rigid, Some(true));
    }
}

/// The two crossings of the repeated 9.2 Hz pole at rest followed linearly to 8.9 Hz backward
/// and 9.6 Hz forward at 10 Hz: `f = 9.2/(1 − (f₁ − 9.2)/10)`, to 1e-12 (exact interpolation).
fn both_whirls_of_the_pole_at_9_2_hz(
    list: &[ambrotor::closedloop::whole_campbell::MachineCritical],
) -> &[ambrotor::closedloop::whole_campbell::MachineCritical] {
    assert_eq!(list.len(), 2, "{list:?}");
    for (c, whirl, f1) in [
        (&list[0], Whirl::Backward, 8.9),
        (&list[1], Whirl::Forward, 9.6),
    ] {
        let expected = 9.2 / (1.0 - (f1 - 9.2) / 10.0);
        assert_eq!(c.whirl, Some(whirl), "{c:?}");
        assert!((c.speed_hz - expected).abs() < 1e-12, "{c:?} vs {expected}");
    }
    list
}

/// A heavily damped pole that the energy measure names by the same plane mode (a pole of the
/// controller, ζ 0.99 at 1.4 Hz) is not a third branch of the repeated pole at rest: the poles
/// are followed one-to-one, nearest in the complex plane first, so the two branches of the
/// rotor's pole take its two copies and the crossings are the two of
/// `a_repeated_pole_at_rest_is_followed_into_both_whirls`, to 1e-12.
#[test]
fn a_damped_pole_of_the_same_mode_is_not_a_third_branch() {
    use ambrotor::closedloop::whole_campbell::machine_crossings;
    use ambrotor::closedloop::whole_rotor::LoopPole;
    let pole = |speed_hz: f64, frequency_hz: f64, zeta: f64, whirl: Whirl| {
        let wd = 2.0 * PI * frequency_hz;
        LoopPole {
            speed_hz,
            frequency_hz,
            damping_ratio: zeta,
            growth_per_s: -zeta * wd / (1.0 - zeta * zeta).sqrt(),
            radius: None,
            round_off: 0.0,
            mode: Some(2),
            whirl: Some(whirl),
        }
    };
    let at_rest = vec![
        pole(0.0, 9.2, 0.1, Whirl::Backward),
        pole(0.0, 9.2, 0.1, Whirl::Backward),
    ];
    let spinning = vec![
        pole(10.0, 1.4, 0.99, Whirl::Backward),
        pole(10.0, 8.9, 0.1, Whirl::Backward),
        pole(10.0, 9.6, 0.1, Whirl::Forward),
    ];
    let list = machine_crossings(&[at_rest, spinning], 2);
    both_whirls_of_the_pole_at_9_2_hz(&list);
}
