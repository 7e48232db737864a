//! One PID + LQG: `export-controller` and a `simulate` with no design before it build their
//! controllers by the design's synthesis (its critical speeds of the machine, LQ weight and
//! Kalman filter's recovery judged on the whole rotor as built), so the controller a C file
//! carries is the one whose whole-rotor verdict `design` gives.
//!
//! *Matrices.* The exported gain table at every grid speed equals the design's own DSP
//! controller there (`Designer::dsp_model` with the design's weight, the discrete Kalman
//! predictor of the design's noise model) to 1e-12 relative: both are the same functions of the
//! same inputs, so anything above round-off is another controller.
//!
//! *Independent check* (`reference/asbuilt_dsp_loop.py`, fixture
//! `tests/fixtures/export_design_compressor.json`): the exported controller.json closed around
//! the numpy full-FE rotor with its chain. Its spectral radius and least damped pole at rest and
//! at 400 Hz agree with the design's whole-rotor verdict: the same stable/unstable call, the
//! radius to 1e-4, the least damped pole's frequency to 1 % and damping ratio to 1e-3 absolute
//! (the tool's whole rotor is the FE rotor in modal coordinates truncated at its cut-off, the
//! script's the full FE model with its own mesh: they differ by the modes above the cut-off and
//! the mesh, far below these tolerances; another controller, e.g. the filter of another
//! recovery, moves the radius by 1e-2 and the pole by tens of hertz).

use ambrotor::closedloop::lqg::{discrete_kalman_filter, plant_part, predictor_observer};
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::Designer;
use ambrotor::input::parse_rotor;
use ambrotor::sim::{ControllerKind, SignalChain, Simulation};
use ambrotor::study::Study;
use faer::Mat;

/// The compressor with its run-up (and so the exported gain table) ending at 400 Hz, the top
/// of `design`'s default speeds, every 20 Hz: the table's speeds are the design's; with
/// `modes` retained elastic modes per plane in its EROM (the design model).
fn compressor_to_400(modes: usize) -> Study {
    let text = std::fs::read_to_string("examples/compressor.toml").unwrap();
    assert!(text.contains("\nmodes = 2\n"));
    let text = text.replace("\nmodes = 2\n", &format!("\nmodes = {modes}\n"))
        + "\n[runup]\nend_hz = 400.0\n";
    Study::new(parse_rotor(&text, "compressor.toml").unwrap())
}

/// The script's per-speed rows of PID + LQG in `fixture`.
fn script_rows(fixture: &str) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(fixture).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["controllers"]["lqg"]["per_speed"]
        .as_array()
        .unwrap()
        .clone()
}

/// The design's whole-rotor spectral radius of PID + LQG at each of the script's speeds equals
/// the script's to 1e-4, with the same stable/unstable call.
fn radii_agree(w: &ambrotor::closedloop::whole_rotor::WholeRotor, rows: &[serde_json::Value]) {
    for row in rows {
        let speed = row["speed_hz"].as_f64().unwrap();
        let radius = row["radius"].as_f64().unwrap();
        let i = w.speeds_hz.iter().position(|&v| v == speed).unwrap();
        let ours = w.lqg.worst[i];
        assert!(
            (ours - radius).abs() < 1e-4,
            "{speed} Hz: {ours} vs {radius}"
        );
        assert_eq!(ours < 1.0, radius < 1.0, "{speed} Hz");
    }
}

/// The least damped oscillating pole of a rotor mode (not of the controller or the chain).
pub(crate) fn least_damped_rotor_pole(
    poles: &[ambrotor::closedloop::whole_rotor::LoopPole],
) -> ambrotor::closedloop::whole_rotor::LoopPole {
    *poles
        .iter()
        .filter(|p| p.mode.is_some() && p.frequency_hz > 0.0)
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .unwrap()
}

/// `design`'s default speeds, `--speeds 0:400:41`.
fn design_speeds() -> Vec<f64> {
    (0..41).map(|i| 10.0 * i as f64).collect()
}

fn flat(m: &Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// `‖a − b‖ / ‖b‖` of two row-major tables.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n.max(f64::MIN_POSITIVE)).sqrt()
}

#[test]
fn the_exported_pid_lqg_is_the_designs() {
    let s = compressor_to_400(2);
    let d = s.design(&design_speeds()).unwrap();
    let (spec, model) = (&s.spec, s.model());
    let chain = SignalChain::from_spec(spec).unwrap();
    let sim = Simulation::for_controllers(spec, model, chain, &[ControllerKind::Lqg]).unwrap();
    assert_eq!(sim.design.lq_weight, d.synthesis.weight.weight);
    assert_eq!(
        sim.design.recovery.estimator,
        d.synthesis.recovery.estimator
    );
    assert_eq!(
        sim.design.critical_speeds_hz,
        d.synthesis.critical_speeds_hz
    );
    let c = sim.controller(ControllerKind::Lqg).unwrap();
    let erom = s.erom().unwrap();
    let designer = Designer::of_synthesis(spec, erom, &d.synthesis).unwrap();
    let t = 1.0 / c.sample_rate_hz;
    assert_eq!(c.speeds_hz.len(), 21);
    for (j, &speed) in c.speeds_hz.iter().enumerate() {
        assert!((speed - 20.0 * j as f64).abs() < 1e-9, "{speed} Hz");
        let (aug, k) = designer
            .dsp_model(speed, d.synthesis.weight.weight)
            .unwrap();
        let l = discrete_kalman_filter(&aug, &d.synthesis.recovery.estimator, t)
            .unwrap()
            .l;
        let (a_p, c_p, _) = plant_part(&aug);
        let (phi_o, gamma_o) = predictor_observer(&a_p, &aug.b_i, &c_p, &l, t).unwrap();
        for (what, ours, design) in [
            ("K", &c.k[j], flat(&k)),
            ("Phi_o", &c.phi_o[j], flat(&phi_o)),
            ("Gamma_o", &c.gamma_o[j], flat(&gamma_o)),
        ] {
            let r = relative(ours, &design);
            assert!(r < 1e-12, "{what} at {speed} Hz: {r:e}");
        }
    }
}

#[test]
fn the_exported_pid_lqg_closed_around_the_fe_rotor_has_the_designs_verdict() {
    let s = compressor_to_400(2);
    let d = s.design(&design_speeds()).unwrap();
    let w = d
        .analyses
        .whole_rotor
        .as_ref()
        .expect("whole-rotor verdicts");
    let rows = script_rows("tests/fixtures/export_design_compressor.json");
    radii_agree(w, &rows);
    let top = rows.last().unwrap();
    assert_eq!(top["speed_hz"].as_f64(), Some(400.0));
    assert_eq!(
        w.lqg.stable,
        rows.iter().all(|r| r["radius"].as_f64() < Some(1.0))
    );
    // The least damped rotor pole of the design's PID + LQG on its whole rotor at 400 Hz (the
    // poles the verdict takes its least damped pole from) against the script's there.
    let (spec, erom) = (&s.spec, s.erom().unwrap());
    let designer = Designer::of_synthesis(spec, erom, &d.synthesis).unwrap();
    let rotor = ModalRotor::new(s.model(), w.plane_modes, spec.erom.damping_ratio).unwrap();
    let lqg = designer
        .lqg_loop_controller(
            400.0,
            d.synthesis.weight.weight,
            &d.synthesis.recovery.estimator,
        )
        .unwrap();
    let p = least_damped_rotor_pole(&designer.poles_with(Some(&rotor), 400.0, &lqg).unwrap());
    let f = top["least_damped"]["frequency_hz"].as_f64().unwrap();
    let z = top["least_damped"]["damping_ratio"].as_f64().unwrap();
    assert!((p.frequency_hz / f - 1.0).abs() < 0.01, "{p:?} vs {f} Hz");
    assert!((p.damping_ratio - z).abs() < 1e-3, "{p:?} vs ζ {z}");
}

/// A larger design model: with the compressor's third elastic mode in the EROM (`[erom] modes =
/// 3`, 1483.6 Hz at rest, above the response grid, so in the model but no target) the Kalman
/// filter and the LQ gain know the mode, the recovery meets the LQG targets (with 2 modes it
/// does not), and PID + LQG is stable on the whole rotor as built, where PID alone is not.
/// Checked against the independent script closing the exported controller around the full FE
/// rotor (fixture `export_design_compressor_3modes.json`): the same radii to 1e-4 and the same
/// stable verdict.
#[test]
fn a_design_model_with_the_third_mode_keeps_the_compressors_pid_lqg_stable() {
    let s = compressor_to_400(3);
    let d = s.design(&design_speeds()).unwrap();
    assert!(d.synthesis.recovery.met, "{:?}", d.synthesis.recovery.unmet);
    let w = d
        .analyses
        .whole_rotor
        .as_ref()
        .expect("whole-rotor verdicts");
    assert_eq!(w.design_model_elastic_modes, 3);
    assert!(!w.pid.stable);
    assert!(w.lqg.stable, "{:?}", w.lqg.least_damped);
    radii_agree(
        w,
        &script_rows("tests/fixtures/export_design_compressor_3modes.json"),
    );
}
