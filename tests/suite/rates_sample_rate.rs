//! The loop run at another DSP rate than the rotor file's (`--sample-rate`: a simulation's, an
//! export's): the whole-rotor model its verdicts are made on is converged up to the Nyquist
//! frequency of THAT rate (`Designer::whole_rotor_cutoff_hz` of the loop's chain), not the
//! file's. The seed (file: 20 kHz, Tustin) run at 40 kHz, against an independent full-FE
//! sampled loop at 40 kHz (`reference/rates_nyquist_loop.py`, the loop of
//! `reference/asbuilt_sampled_loop.py` with its poles up to the Nyquist frequency; fixture
//! `tests/fixtures/rates_seed_40k_sampled.json`).

use crate::whole_rotor::worst_match;
use ambrotor::closedloop::lqg::discrete_kalman_filter;
use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::{Designer, GainTable, LqgRecipe};
use ambrotor::sim::{ControlDesign, ControllerKind};
use ambrotor::study::Study;
use serde_json::Value;

const RATE_HZ: f64 = 40_000.0;
const SPEEDS_HZ: [f64; 3] = [0.0, 200.0, 400.0];

fn fixture() -> Value {
    let text = std::fs::read_to_string("tests/fixtures/rates_seed_40k_sampled.json").unwrap();
    serde_json::from_str(&text).unwrap()
}

fn seed() -> Study {
    let mut spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    ambrotor::control::LoopAsBuilt::apply(&mut spec, false);
    Study::new(spec)
}

/// The seed's design (at the file's 20 kHz) run by the DSP at 40 kHz: PID alone with the
/// design's gains, PID + LQG with the DSP's discrete LQ gain and Kalman predictor rebuilt at
/// 40 kHz from the design's weight and noise model. The whole-rotor cut-off is that rate's
/// Nyquist frequency (20 kHz; the file's loop: 10 kHz), so its model keeps every plane mode
/// below 40 kHz and is converged (poles moving under 1e-3) up to 20 kHz: the modes between
/// the two Nyquist frequencies (10.4 to 19.9 kHz) are in the spillover table below the
/// cut-off and not aliased, those above 20 kHz aliased. Against the independent full-FE loop
/// at 40 kHz: every pole at rest below 0.98 × the Nyquist frequency, and below 1.9 kHz at 0,
/// 200 and 400 Hz, to 1e-3 of its modulus (the tolerance of the seed in
/// `whole_rotor::sampled_loops_as_built_equal_an_independent_full_fe_loop`: the convergence
/// criterion, and the two meshes differ); the FE rotor's plane modes below 20 kHz are the
/// model's to 1e-3 (the meshes); PID alone is unstable at 400 Hz on both, its least damped
/// pole the reference's to 1 % in frequency and damping ratio (that test's tolerance).
#[test]
fn whole_rotor_at_another_rate_is_converged_to_its_nyquist_frequency() {
    let fx = fixture();
    let study = seed();
    let d = study.design(&SPEEDS_HZ).unwrap();
    let at_file = d.analyses.whole_rotor.as_ref().unwrap();
    assert_eq!(at_file.cutoff_hz, 10_000.0, "the file's loop: 20 kHz");
    for (g, r) in d
        .synthesis
        .gains
        .iter()
        .zip(fx["gains_a_per_m"].as_array().unwrap())
    {
        assert!(
            (g / r.as_f64().unwrap() - 1.0).abs() < 1e-9,
            "the reference's gains"
        );
    }
    let spec = &study.spec;
    let mut designer = Designer::of_synthesis(spec, study.erom().unwrap(), &d.synthesis).unwrap();
    designer.chain = designer.chain.clone().with_sample_rate(RATE_HZ);
    let t = 1.0 / RATE_HZ;
    assert_eq!(fx["sample_time_s"].as_f64(), Some(t));
    let (w, est) = (d.synthesis.lq.weight, d.synthesis.recovery.estimator);
    let mut table = GainTable::default();
    for s in SPEEDS_HZ {
        let aug = designer.dsp_augmented(s).unwrap();
        table.speeds_hz.push(s);
        table
            .k
            .push(designer.dsp_gain_on(&aug, w, &designer.chain).unwrap());
        table
            .l
            .push(discrete_kalman_filter(&aug, &est, t).unwrap().l);
    }
    let recipe = LqgRecipe::new(w, est);
    let model = study.model();
    let whole = designer
        .whole_rotor(model, &SPEEDS_HZ, &table, &recipe)
        .unwrap();
    eprintln!(
        "at 40 kHz: cut-off {} Hz, {} plane modes (top {:.0} Hz), change {:e}",
        whole.cutoff_hz, whole.plane_modes, whole.highest_mode_hz, whole.convergence_change
    );
    assert_eq!(whole.sample_time_s, Some(t));
    assert_eq!(whole.cutoff_hz, 0.5 * RATE_HZ);
    assert!(whole.converged, "{}", whole.convergence_change);
    assert!(
        whole.highest_mode_hz >= RATE_HZ,
        "{}",
        whole.highest_mode_hz
    );
    // The FE rotor's plane modes below the Nyquist frequency are the model's.
    for r in fx["plane_modes_hz"].as_array().unwrap() {
        let r = r.as_f64().unwrap();
        let near = (whole.mode_frequencies_hz.iter())
            .map(|f| (f - r).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near <= 1e-3 * r.max(1.0),
            "plane mode {r} Hz: {near} Hz off"
        );
    }
    let between: Vec<_> = (whole.spillover.iter())
        .filter(|m| m.free_free_hz > 10_000.0 && m.free_free_hz < 0.5 * RATE_HZ)
        .collect();
    assert!(
        between.len() >= 2 * 4,
        "PID and PID + LQG, 4 modes: {}",
        between.len()
    );
    for m in &whole.spillover {
        let above = m.free_free_hz > 0.5 * RATE_HZ;
        assert_eq!(m.aliased, above, "mode {} at {} Hz", m.mode, m.free_free_hz);
        assert_eq!(
            m.above_cutoff, above,
            "mode {} at {} Hz",
            m.mode, m.free_free_hz
        );
    }
    let zeta = spec.erom.damping_ratio;
    let rotor = ModalRotor::new(model, whole.plane_modes, zeta).unwrap();
    let pid = designer.pid_as_run().unwrap();
    for (i, s) in SPEEDS_HZ.iter().enumerate() {
        let ours = designer.poles_with(Some(&rotor), *s, &pid).unwrap();
        let e = worst_match(&fx["poles"][i], &ours);
        let e_high = if i == 0 {
            worst_match(&fx["nyquist_poles"], &ours)
        } else {
            0.0
        };
        eprintln!(
            "PID at 40 kHz, {s} Hz: below 1.9 kHz {e:e}, to the Nyquist frequency {e_high:e}"
        );
        assert!(e < 1e-3 && e_high < 1e-3, "{s} Hz: {e:e}, {e_high:e}");
    }
    let reference = &fx["least_damped_at_top"];
    assert!(reference["radius"].as_f64().unwrap() > 1.0);
    let p = whole.pid.least_damped.unwrap();
    assert!(!whole.pid.stable && p.speed_hz == 400.0, "{p:?}");
    for (ours, key) in [
        (p.frequency_hz, "frequency_hz"),
        (p.damping_ratio, "damping_ratio"),
    ] {
        let r = reference[key].as_f64().unwrap();
        assert!((ours / r - 1.0).abs() < 0.01, "{key}: {ours} vs {r}");
    }
}

/// A simulation (or an export) at 40 kHz designs its controllers and finds its closed-loop
/// crossings on the whole rotor of ITS loop: the crossing rotor keeps the plane modes below
/// twice the 40 kHz loop's cut-off (20 kHz), more than the file's loop's (10 kHz), and the
/// simulation's crossings are found on that rotor.
#[test]
fn a_simulation_at_another_rate_finds_its_crossings_on_the_rotor_of_that_rate() {
    let study = seed();
    let (spec, model) = (&study.spec, study.model());
    let chain = study.signal_chain(Some(RATE_HZ)).unwrap();
    let designer = Designer::new(spec, study.erom().unwrap(), &spec.controller.design).unwrap();
    let at_file = designer
        .crossing_rotor(model, 400.0, &designer.chain)
        .unwrap();
    let at_rate = designer.crossing_rotor(model, 400.0, &chain).unwrap();
    assert!(at_file.top_hz() >= 20_000.0 && at_rate.top_hz() >= 40_000.0);
    assert!(at_rate.len() > at_file.len());
    let kinds = [ControllerKind::Pid];
    let campbell = ControlDesign::rotor_campbell(spec, model).unwrap();
    let sim = ControlDesign::with_controllers(spec, model, &campbell, None, 20.0, &chain, &kinds)
        .unwrap();
    let crit = sim
        .machine_criticals(spec, model, &kinds, [0.0, 400.0])
        .unwrap();
    let top = ambrotor::sim::design::DESIGN_TOP_HZ.max(400.0);
    let expected = designer.crossing_rotor(model, top, &chain).unwrap();
    assert_eq!(crit.plane_modes, expected.len());
    assert!(!crit.pid.is_empty());
}
