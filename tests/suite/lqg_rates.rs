//! PID + LQG rebuilt at another DSP rate with the design's LQ weight and noise model, against
//! an independent sampled loop (`reference/lqg_rates.py`: from the same continuous problem, the
//! law by Tustin, the plant part by ZOH, both Riccati equations by scipy, closed around the
//! numpy FE rotor with its chain; fixture `tests/fixtures/lqg_rates.json`), and PID + LQ's
//! verdict on the compressor against a linear simulation of the same loop at two rates.

use ambrotor::closedloop::lqg::{discrete_kalman_filter, filter_problem, plant_part};
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::whole_rotor::LoopPole;
use ambrotor::closedloop::Designer;
use ambrotor::control::LoopAsBuilt;
use ambrotor::input::RotorSpec;
use ambrotor::study::Study;
use faer::Mat;
use serde_json::{json, Value};

/// The example `name` as built with its DSP's rate multiplied by `factor`.
fn rated(name: &str, factor: f64) -> RotorSpec {
    let mut spec = ambrotor::input::load(format!("examples/{name}.toml")).unwrap();
    let r = &mut spec.controller.radial;
    let rates = std::iter::once(&mut r.chain.sample_rate_hz)
        .chain(r.overrides.iter_mut().map(|o| &mut o.chain.sample_rate_hz));
    for f in rates {
        *f = f.map(|f| f * factor);
    }
    LoopAsBuilt::apply(&mut spec, false);
    spec
}

fn rows(m: &Mat<f64>) -> Value {
    let r: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    json!(r)
}

/// The pole of the largest growth rate.
fn worst(poles: &[LoopPole]) -> LoopPole {
    *poles
        .iter()
        .max_by(|a, b| a.growth_per_s.total_cmp(&b.growth_per_s))
        .unwrap()
}

/// The example's design at its file's rate (0, 200, 400 Hz), PID + LQG rebuilt at `factor`
/// times that rate with the design's weight and noise model (the DSP's discrete LQ and Kalman
/// predictor at that rate), its worst pole at 400 Hz on the design's converged whole rotor,
/// and (`dump`) the continuous problem it was made from.
fn rebuilt(name: &str, factor: f64, dump: bool) -> (LoopPole, Value) {
    let study = Study::new(rated(name, 1.0));
    let design = study.design(&[0.0, 200.0, 400.0]).unwrap();
    let w = design.analyses.whole_rotor.as_ref().unwrap();
    let zeta = study.spec.erom.damping_ratio;
    let rotor = ModalRotor::new(study.model(), w.plane_modes, zeta).unwrap();
    let spec = rated(name, factor);
    let d = Designer::new(&spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let (weight, est) = (
        design.synthesis.lq.weight,
        &design.synthesis.recovery.estimator,
    );
    let k = d.lqg_loop_controller(400.0, weight, est).unwrap();
    let pole = worst(&d.poles_with(Some(&rotor), 400.0, &k).unwrap());
    if !dump {
        return (pole, Value::Null);
    }
    let aug = d.dsp_augmented(400.0).unwrap();
    let law = d.dsp_law(&aug).unwrap();
    let (a_p, c_p, _) = plant_part(&aug);
    let [_, _, q, r] = d.dsp_lq_problem(&aug, weight).unwrap();
    let [_, _, wn, vn] = filter_problem(&aug, est);
    let t = d.chain.sample_time_s().unwrap();
    let dare = d.discrete_lq(&aug, weight, &d.chain).unwrap();
    let kd = d.dsp_gain_on(&aug, weight, &d.chain).unwrap();
    let ld = discrete_kalman_filter(&aug, est, t).unwrap().l;
    let value = json!({
        "rotor": name, "speed_hz": 400.0, "sample_rate_hz": 1.0 / t,
        "axes": d.axes.iter().map(|a| a.name.clone()).collect::<Vec<_>>(),
        "a_c": rows(&law.a_c), "b_c": rows(&law.b_c), "c_c": rows(&law.c_c), "d_c": rows(&law.d_c),
        "a_p": rows(&a_p), "b_i": rows(&aug.b_i), "c_p": rows(&c_p),
        "q": rows(&q), "r": rows(&r), "w": rows(&wn), "v": rows(&vn),
        "alpha": est.min_decay_per_s,
        "k": rows(&kd), "l_d": rows(&ld), "x": rows(&dare.x),
        "dare_residual": dare.residual, "dare_steps": [dare.iterations, dare.newton_steps],
        "growth_per_s": pole.growth_per_s, "frequency_hz": pole.frequency_hz,
        "damping_ratio": pole.damping_ratio,
    });
    (pole, value)
}

/// Writes the continuous problems of both examples' PID + LQG (at the file's rate and at twice
/// it) to `target/lqg_rates/NAME_xF.json`, the input of `reference/lqg_rates.py`.
#[test]
#[ignore]
fn dump_the_dsp_problems() {
    std::fs::create_dir_all("target/lqg_rates").unwrap();
    for name in ["seed_rotor", "ufu_amb_rig"] {
        for factor in [1.0, 2.0] {
            let (pole, v) = rebuilt(name, factor, true);
            eprintln!("{name} x{factor}: {pole:?}");
            let path = format!("target/lqg_rates/{name}_x{factor}.json");
            std::fs::write(path, serde_json::to_string(&v).unwrap()).unwrap();
        }
        let study = Study::new(rated(name, 2.0));
        let design = study.design(&[0.0, 200.0, 400.0]).unwrap();
        let w = design.analyses.whole_rotor.as_ref().unwrap();
        eprintln!(
            "{name} designed at twice the rate: weight {}, PID + LQG worst {:?}",
            design.synthesis.lq.weight, w.lqg.worst
        );
    }
}

/// `λ = σ + jω` of a pole: its growth rate and its frequency (the sign of `ω` dropped).
fn pole_of(growth_per_s: f64, frequency_hz: f64) -> faer::c64 {
    faer::c64::new(growth_per_s, 2.0 * std::f64::consts::PI * frequency_hz)
}

/// PID + LQG rebuilt at the file's rate and at twice it, at 400 Hz: ambrotor's least stable
/// pole on its converged whole rotor is the independent loop's (numpy FE on its own mesh, the
/// DSP's LQ and Kalman predictor rebuilt by scipy from the same continuous problem) to 1e-3 of
/// `|λ|` (found 7e-8 to 2.7e-4: the two meshes' poles), and both call the loop stable or
/// unstable alike. So the rebuild at another rate makes the controller the method defines,
/// and its verdict stands:
/// - the seed: stable at 20 kHz (a real pole at −6.6 1/s), unstable at 40 kHz with the 20 kHz
///   design's weight and noise model: plane mode 6, backward, 1339.3 Hz, ζ −0.0070 (ambrotor
///   +59.3 1/s, the script +58.6 1/s). The script's sweep of the rate in the fixture moves
///   continuously, no jump: at 25, 30, 35 kHz the least stable pole is a 2.55 kHz mode whose
///   damping falls with the rate (ζ +0.00026, −0.0011, −0.0019), at 40 kHz mode 6 has
///   overtaken it. The LQ weight and the filter were chosen
///   on the 20 kHz loop (the recovery search judges each candidate on the loop as built): a
///   faster DSP halves the hold's lag and changes the discrete LQ and Kalman gains, and mode 6,
///   outside the design model, is left with too little damping. The seed designed at 40 kHz
///   (its own weight and recovery search) is stable (largest `|z|` 0.99984 at 0, 200, 400 Hz).
/// - the UFU rig: unstable at both rates (mode 5, 838 Hz, ζ −0.025 at 20 kHz; mode 6, 1025 Hz,
///   ζ −0.016 at 40 kHz), as its design says at the file's rate.
#[test]
fn lqg_rebuilt_at_another_rate_is_the_independent_loop() {
    let text = std::fs::read_to_string("tests/fixtures/lqg_rates.json").unwrap();
    let fx: Value = serde_json::from_str(&text).unwrap();
    for name in ["seed_rotor", "ufu_amb_rig"] {
        for factor in [1.0, 2.0] {
            let (pole, _) = rebuilt(name, factor, false);
            let rate = 20_000.0 * factor;
            let reference = fx[name]["rates"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["sample_rate_hz"].as_f64() == Some(rate))
                .unwrap();
            let g = reference["growth_per_s"].as_f64().unwrap();
            let theirs = pole_of(g, reference["frequency_hz"].as_f64().unwrap());
            let ours = pole_of(pole.growth_per_s, pole.frequency_hz);
            let rel = (ours - theirs).norm() / theirs.norm();
            eprintln!("{name} at {rate} Hz: ours {pole:?}, script {reference}, |dλ|/|λ| {rel:.2e}");
            assert!(
                rel <= 1e-3,
                "{name} at {rate} Hz: {ours} vs {theirs} ({rel:.2e})"
            );
            assert_eq!(pole.growth_per_s > 0.0, g > 0.0, "{name} at {rate} Hz");
        }
    }
}
