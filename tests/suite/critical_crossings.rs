//! The machine's critical speeds of PID alone (`closedloop/design/whole_campbell.rs`) against
//! an independent full-FE sampled loop (`reference/asbuilt_crossings.py`: numpy FE on its own
//! mesh, the DSP's PID by Tustin, plant and chain by exact ZOH, its poles followed over a 2 Hz
//! grid and refined by the secant; fixture `tests/fixtures/crossings_seed_pid.json`).

use ambrotor::modal::Whirl;
use ambrotor::study::Study;

/// The seed as built (20 kHz, Tustin, 5 kHz amplifier): the design's PID crossings are the
/// script's, one for one, with the same whirl, each speed to 2e-4 relative (found at most
/// 7e-5: the two meshes' poles agree to about 1e-4) and damping ratio to 2e-4 absolute.
#[test]
fn seed_pid_crossings_equal_a_full_fe_loop() {
    let mut spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    let study = Study::new(spec);
    let speeds: Vec<f64> = (0..=8).map(|i| 50.0 * i as f64).collect();
    let d = study.design(&speeds).unwrap();
    let text = std::fs::read_to_string("tests/fixtures/crossings_seed_pid.json").unwrap();
    let fx: serde_json::Value = serde_json::from_str(&text).unwrap();
    let reference = fx["crossings"].as_array().unwrap();
    let ours = &d.analyses.critical.pid;
    assert_eq!(ours.len(), reference.len(), "{ours:?}");
    for (c, r) in ours.iter().zip(reference) {
        let s = r["speed_hz"].as_f64().unwrap();
        let zeta = r["damping_ratio"].as_f64().unwrap();
        let whirl = match r["whirl"].as_str().unwrap() {
            "forward" => Whirl::Forward,
            _ => Whirl::Backward,
        };
        assert!((c.speed_hz / s - 1.0).abs() < 2e-4, "{c:?} vs {r}");
        assert!((c.damping_ratio - zeta).abs() < 2e-4, "{c:?} vs {r}");
        assert_eq!(c.whirl, Some(whirl), "{c:?} vs {r}");
    }
}
