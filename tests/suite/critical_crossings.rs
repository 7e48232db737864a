//! The machine's critical speeds (`closedloop/design/whole_campbell.rs`) against an independent
//! full-FE sampled loop (`reference/asbuilt_crossings.py`: numpy FE on its own mesh, plant and
//! chain by exact ZOH; PID alone the script's own Tustin law, PID + LQG the DSP's exported
//! difference equations with their tables linear between the export's grid speeds; the poles
//! followed one-to-one in the complex plane over a 5 Hz grid and refined by the Illinois regula
//! falsi; fixtures `tests/fixtures/crossings_*.json`).

use ambrotor::closedloop::whole_campbell::MachineCritical;
use ambrotor::modal::Whirl;
use ambrotor::study::Study;

fn fixture(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(format!("tests/fixtures/{name}")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The design's crossings `ours` are the script's `reference`, one for one, with the same
/// whirl, each speed to `speed_rel` relative and damping ratio to `zeta_abs`.
fn same_crossings(
    ours: &[MachineCritical],
    reference: &[serde_json::Value],
    speed_rel: f64,
    zeta_abs: f64,
) {
    assert_eq!(ours.len(), reference.len(), "{ours:?} vs {reference:?}");
    let mut worst = [0.0_f64; 2];
    for (c, r) in ours.iter().zip(reference) {
        let s = r["speed_hz"].as_f64().unwrap();
        let zeta = r["damping_ratio"].as_f64().unwrap();
        let whirl = match r["whirl"].as_str().unwrap() {
            "forward" => Whirl::Forward,
            _ => Whirl::Backward,
        };
        assert!((c.speed_hz / s - 1.0).abs() < speed_rel, "{c:?} vs {r}");
        assert!((c.damping_ratio - zeta).abs() < zeta_abs, "{c:?} vs {r}");
        assert_eq!(c.whirl, Some(whirl), "{c:?} vs {r}");
        worst[0] = worst[0].max((c.speed_hz / s - 1.0).abs());
        worst[1] = worst[1].max((c.damping_ratio - zeta).abs());
    }
    eprintln!(
        "worst speed {:.2e} relative, damping {:.2e}",
        worst[0], worst[1]
    );
}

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
    let fx = fixture("crossings_seed_pid.json");
    same_crossings(
        &d.analyses.critical.pid,
        fx["crossings"].as_array().unwrap(),
        2e-4,
        2e-4,
    );
    // PID + LQ on the design model: its rigid pole near 9 Hz, repeated at rest, crosses 1×
    // once backward and once forward (the forward branch was lost when both copies at rest
    // were followed into the backward pole).
    let low: Vec<_> = d
        .analyses
        .critical
        .lq
        .iter()
        .filter(|c| c.speed_hz < 20.0)
        .map(|c| c.whirl)
        .collect();
    assert_eq!(
        low,
        [Some(Whirl::Backward), Some(Whirl::Forward)],
        "{:?}",
        d.analyses.critical.lq
    );
}

/// PID + LQG as the DSP runs it, on an example as built: the design, with its gain table on
/// the export's grid speeds (and 400 Hz, the top of the export's own synthesis, so that both
/// make the same controller), against the script's full-FE loop closed with the exported
/// difference equations. Compared below the export's top grid speed (above it the export
/// holds its last table, the design goes on to 400 Hz). Each physical pole crosses once:
/// the lists are equal one for one, with the same whirl, each speed to `speed_rel` and the
/// damping ratio to 1e-3. The two meshes agree to about 1e-4; between grid speeds both read the
/// DSP's tables (LQ gain, Kalman predictor `Φ_o`, `Γ_o`) linearly, as the DSP does
/// (`closedloop::schedule`).
fn lqg_crossings_equal_a_full_fe_loop(example: &str, fixture_name: &str, speed_rel: f64) {
    let fx = fixture(fixture_name);
    let grid: Vec<f64> = fx["gain_grid_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let top = *grid.last().unwrap();
    let mut speeds = grid.clone();
    speeds.push(400.0);
    let mut spec = ambrotor::input::load(example).unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    let study = Study::new(spec);
    let d = study.design(&speeds).unwrap();
    let ours: Vec<MachineCritical> = d
        .analyses
        .critical
        .lqg
        .iter()
        .filter(|c| c.speed_hz < top)
        .copied()
        .collect();
    same_crossings(&ours, fx["crossings"].as_array().unwrap(), speed_rel, 1e-3);
}

/// The seed's 9 crossings below 378 Hz, each pole once (the repeated rigid pole at rest into
/// one backward crossing at 8.53 Hz and one forward at 9.13 Hz), to 1e-4 relative (the two
/// meshes' agreement). The backward rigid crossing at 342.7 Hz (ζ 0.62, its frequency falling
/// at 0.57 Hz/Hz) is the one the static flexibility of the modes left out at the collocated
/// AMBs moves most: the rotor of the crossings, truncated to the modes below three times the
/// top speed, carries it as its residual feed-through
/// ([`ambrotor::closedloop::modal_plant::ModalRotor`]; without it that crossing was 4.6e-4 off).
#[test]
fn seed_lqg_crossings_equal_a_full_fe_loop() {
    lqg_crossings_equal_a_full_fe_loop("examples/seed_rotor.toml", "crossings_seed_lqg.json", 1e-4);
}

/// UFU's 5 crossings below 364 Hz, each pole once (the repeated rigid pole at rest into one
/// forward and one backward crossing near 6.4 and 7.1 Hz), to 1e-4 relative.
#[test]
fn ufu_lqg_crossings_equal_a_full_fe_loop() {
    lqg_crossings_equal_a_full_fe_loop("examples/ufu_amb_rig.toml", "crossings_ufu_lqg.json", 1e-4);
}
