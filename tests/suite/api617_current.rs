//! The 1× control current of the API 617 rows (`closedloop/design/api617_crossings.rs`): against
//! an independent full-FE sampled loop (`reference/asbuilt_one_x_current.py`: numpy FE, the
//! DSP's PID by Tustin, plant and chain by exact ZOH, the unbalance force applied continuously;
//! fixture `tests/fixtures/one_x_current_seed.json`), and the flag where it exceeds the bias.

use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::{Designer, GainTable, LoopController};
use ambrotor::control::zoh_fundamental;
use ambrotor::study::Study;
use faer::c64;
use std::f64::consts::PI;

/// The seed as built (20 kHz, Tustin, 5 kHz amplifier), PID alone: the DSP's 1× current
/// command per AMB (the current divided by the closed forms of the hold's and the amplifier's
/// share) on the whole rotor in every plane mode equals the script's on its own FE mesh to
/// 1e-3 at 60-380 Hz (found at most 4.5e-4, at 250 Hz next to the forward elastic
/// crossing; the two meshes' poles agree to about 1e-4). On the design model (two elastic modes a plane) the same
/// currents are up to 16 % off near the elastic crossings, which is why the rows use the
/// whole rotor.
#[test]
fn seed_pid_one_x_current_equals_a_full_fe_loop() {
    let mut spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    let study = Study::new(spec);
    let spec = &study.spec;
    let d = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let text = std::fs::read_to_string("tests/fixtures/one_x_current_seed.json").unwrap();
    let fx: serde_json::Value = serde_json::from_str(&text).unwrap();
    let u = fx["unbalance_kg_m"].as_f64().unwrap();
    let t = 1.0 / spec.controller.radial.chain.sample_rate_hz.unwrap();
    let amp_hz = spec.controller.radial.chain.amplifier_bandwidth_hz.unwrap();
    let all = ModalRotor::new(
        study.model(),
        2 * study.model().n_nodes(),
        spec.erom.damping_ratio,
    )
    .unwrap();
    let rotor = Some(&all);
    let mut errors: Vec<(f64, usize, f64, f64, f64)> = Vec::new();
    for (k, s) in fx["speeds_hz"].as_array().unwrap().iter().enumerate() {
        let s = s.as_f64().unwrap();
        let w = 2.0 * PI * s;
        let share = zoh_fundamental(w, t).norm() / c64::new(1.0, s / amp_hz).norm();
        let ours = d
            .one_x_currents(rotor, s, (LoopController::Pid, &GainTable::default()), u)
            .unwrap();
        for (j, r) in fx["command_amplitude_a"][k]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let r = r.as_f64().unwrap();
            errors.push((s, j, ours[j] / share, r, (ours[j] / share / r - 1.0).abs()));
        }
    }
    assert!(errors.iter().all(|e| e.4 < 1e-3), "{errors:?}");
}

/// With the operating range up to 200 Hz the API 617 test unbalance is twice that of 400 Hz:
/// each row's largest 1× current exceeds the bias exactly where it is flagged, the flag names
/// the AMB, its bias and a speed range within the crossing's band, and PID + LQ has none.
#[test]
fn seed_rows_flag_currents_beyond_the_bias() {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap()
        + "\n[operating]\nmin_speed_hz = 50.0\nmax_speed_hz = 200.0\n";
    let spec = ambrotor::input::parse_rotor(&text, "seed_200.toml").unwrap();
    let bias: Vec<f64> = spec
        .ambs
        .iter()
        .map(|a| a.circuit.as_ref().unwrap().bias_current)
        .collect();
    let study = Study::new(spec);
    let speeds: Vec<f64> = (0..=8).map(|i| 50.0 * i as f64).collect();
    let d = study.design(&speeds).unwrap();
    let rows = &d.analyses.api617_crossings;
    assert!(rows.lq.iter().all(|r| r.control_current_a.is_empty()));
    let mut flagged = 0;
    for r in rows.pid.iter().chain(&rows.lqg) {
        let c = &r.crossing;
        if c.damping_ratio <= 0.0 {
            assert!(r.control_current_a.is_empty());
            continue;
        }
        assert_eq!(r.control_current_a.len(), bias.len());
        for (j, i) in r.control_current_a.iter().enumerate() {
            let name = &study.spec.ambs[j].name;
            let flag = r.current_beyond_bias.iter().find(|f| &f.amb == name);
            assert_eq!(flag.is_some(), *i > bias[j], "{c:?}: {i} A vs {}", bias[j]);
            if let Some(f) = flag {
                flagged += 1;
                let band = c.damping_ratio.clamp(0.02, 0.2) * c.speed_hz * (1.0 + 1e-9);
                assert!(f.peak_current_a == *i && f.bias_current_a == bias[j]);
                assert!(
                    f.speed_range_hz[0] <= f.peak_speed_hz
                        && f.peak_speed_hz <= f.speed_range_hz[1]
                );
                assert!((f.speed_range_hz[0] - c.speed_hz).abs() <= band, "{f:?}");
                assert!((f.speed_range_hz[1] - c.speed_hz).abs() <= band, "{f:?}");
            }
        }
    }
    assert!(
        flagged > 0,
        "the doubled unbalance drives some AMB beyond its bias"
    );
}
