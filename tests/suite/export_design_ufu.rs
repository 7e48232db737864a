//! The UFU rig's recommended PID + LQG as built against the independent full-FE script
//! (`reference/asbuilt_dsp_loop.py`: the numpy FE rotor with its chain, closed with the
//! difference equations `export-controller` writes; fixture `tests/fixtures/export_design_ufu.json`
//! at the export's grid speeds 0, 344.86 and 364.02 Hz). The rig's own transfer-function
//! controllers already destabilise its 3rd and 4th elastic modes as built, and no Kalman filter of
//! the recovery search stabilises PID + LQG: the design must call it unstable, with the script's
//! least damped pole.

use super::export_design::least_damped_rotor_pole;
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::Designer;
use ambrotor::study::Study;
use std::path::Path;

/// At each of the script's speeds the design's PID + LQG on its converged whole rotor has the
/// script's largest `|z|` to 1e-4 (both above 1) and its least damped oscillating rotor pole to
/// 1 % in frequency and 1e-3 in damping ratio; the design's verdict is unstable.
#[test]
fn ufu_pid_lqg_as_built_is_unstable_with_the_full_fe_loops_pole() {
    let s = Study::load(Path::new("examples/ufu_amb_rig.toml")).unwrap();
    let speeds: Vec<f64> = (0..41).map(|i| 10.0 * i as f64).collect();
    let d = s.design(&speeds).unwrap();
    let w = d
        .analyses
        .whole_rotor
        .as_ref()
        .expect("whole-rotor verdicts");
    assert!(!w.lqg.stable, "{}", w.verdict_line(&w.lqg));
    let text = std::fs::read_to_string("tests/fixtures/export_design_ufu.json").unwrap();
    let fx: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (spec, erom) = (&s.spec, s.erom().unwrap());
    let designer = Designer::of_synthesis(spec, erom, &d.synthesis).unwrap();
    let rotor = ModalRotor::new(s.model(), w.plane_modes, spec.erom.damping_ratio).unwrap();
    for row in fx["controllers"]["lqg"]["per_speed"].as_array().unwrap() {
        let speed = row["speed_hz"].as_f64().unwrap();
        let lqg = designer
            .lqg_loop_controller(
                speed,
                d.synthesis.weight.weight,
                &d.synthesis.recovery.estimator,
            )
            .unwrap();
        let poles = designer.poles_with(Some(&rotor), speed, &lqg).unwrap();
        let radius = poles.iter().filter_map(|p| p.radius).fold(0.0, f64::max);
        let r = row["radius"].as_f64().unwrap();
        assert!((radius - r).abs() < 1e-4, "{speed} Hz: |z| {radius} vs {r}");
        assert!(radius > 1.0 && r > 1.0);
        let p = least_damped_rotor_pole(&poles);
        let f = row["least_damped"]["frequency_hz"].as_f64().unwrap();
        let z = row["least_damped"]["damping_ratio"].as_f64().unwrap();
        eprintln!(
            "{speed} Hz: |z| {radius} vs {r}; least damped {} Hz ζ {} vs {f} Hz ζ {z}",
            p.frequency_hz, p.damping_ratio
        );
        assert!(
            (p.frequency_hz / f - 1.0).abs() < 0.01,
            "{speed} Hz: {p:?} vs {f} Hz"
        );
        assert!(
            (p.damping_ratio - z).abs() < 1e-3,
            "{speed} Hz: {p:?} vs ζ {z}"
        );
    }
}
