//! The loop as built, checked against a linear simulation of the same loop and across the
//! outputs of one report.
//!
//! *Verdict = simulated growth.* The whole-rotor verdict of a controller at a speed is the
//! largest `ln|z|/T` of the sampled loop's poles (an eigen-solve). Here the same loop (the plant
//! part `G` as the file builds it: FE rotor in modal coordinates, chain, hold; the controller
//! `K` as the DSP runs it, `i = −K y_m`) is stepped in time from a generic initial state,
//! `x[k+1] = Φ x[k] + Γ i[k]`, `ξ[k+1] = A_k ξ[k] + B_k y[k]`, `i = −(C_k ξ + D_k y)`, and its
//! growth (or decay) rate read from the norm of the state between two late windows: after the
//! other modes have died out relative to the dominant one it is the dominant pole's `ln|z|/T`,
//! whatever the eigen-solver says. Tolerance 1 % of the rate: the windowed norm of an
//! oscillating mode carries a modulation of under `1/(window · σ)` after renormalisation, well
//! under 1 % for the windows used; a wrong loop (sign, a missing delay) is off by far more.

use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::closedloop::Designer;
use ambrotor::control::{LoopAsBuilt, RateSource};
use ambrotor::input::RotorSpec;
use ambrotor::statespace::StateSpace;
use ambrotor::study::Study;

/// The spec of `path` with every chain sampled at `rate_hz`.
pub(crate) fn at_rate(path: &str, rate_hz: f64) -> RotorSpec {
    let mut spec = ambrotor::input::load(path).unwrap();
    let r = &mut spec.controller.radial;
    r.chain.sample_rate_hz = Some(rate_hz);
    r.overrides
        .iter_mut()
        .for_each(|o| o.chain.sample_rate_hz = Some(rate_hz));
    spec
}

/// `y = M x` for a dense row-major matrix.
fn mul(m: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
        .collect()
}

fn dense(m: faer::MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The growth rate (1/s) of the sampled loop of `g` and `k` (sample time `t`) by simulation:
/// `seconds` of steps, the log-norm (renormalised every step) at the maxima of two windows of
/// `window_s`, one at the middle and one at the end.
pub(crate) fn simulated_growth(
    g: &StateSpace,
    k: &StateSpace,
    t: f64,
    seconds: f64,
    window_s: f64,
) -> f64 {
    assert_eq!(g.d().norm_max(), 0.0, "a plant part with a feed-through");
    let (ag, bg, cg) = (dense(g.a()), dense(g.b()), dense(g.c()));
    let (ak, bk, ck, dk) = (dense(k.a()), dense(k.b()), dense(k.c()), dense(k.d()));
    let (ng, nk) = (ag.len(), ak.len());
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut x: Vec<f64> = (0..ng).map(|_| rnd()).collect();
    let mut xi: Vec<f64> = (0..nk).map(|_| rnd()).collect();
    let steps = (seconds / t).round() as usize;
    let win = (window_s / t).round() as usize;
    let mut log_scale = 0.0;
    let (mut w1, mut w2) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let (mid, end) = (steps / 2, steps);
    for step in 1..=steps {
        let y = mul(&cg, &x);
        let ky = mul(&dk, &y);
        let cx = mul(&ck, &xi);
        let i: Vec<f64> = cx.iter().zip(&ky).map(|(a, b)| -(a + b)).collect();
        let mut xn = mul(&ag, &x);
        for (v, u) in xn.iter_mut().zip(mul(&bg, &i)) {
            *v += u;
        }
        let mut xin = mul(&ak, &xi);
        for (v, u) in xin.iter_mut().zip(mul(&bk, &y)) {
            *v += u;
        }
        let norm = xn.iter().chain(&xin).map(|v| v * v).sum::<f64>().sqrt();
        log_scale += norm.ln();
        x = xn.iter().map(|v| v / norm).collect();
        xi = xin.iter().map(|v| v / norm).collect();
        if step > mid - win && step <= mid {
            w1 = w1.max(log_scale);
        }
        if step > end - win {
            w2 = w2.max(log_scale);
        }
    }
    (w2 - w1) / ((end - mid) as f64 * t)
}

/// The largest `ln|z|/T` of the loop of `pid` at `speed_hz` on `rotor` (the verdict's value).
pub(crate) fn eigen_growth(d: &Designer, rotor: &ModalRotor, speed_hz: f64, k: &StateSpace) -> f64 {
    d.poles_with(Some(rotor), speed_hz, k)
        .unwrap()
        .iter()
        .map(|p| p.growth_per_s)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// PID alone at the loop's rate (the default where the file gives none) and at twice it, at the top speed, on both examples: the
/// simulated rate equals the verdict's to 1 %; at the file's rate it is the design's own
/// whole-rotor verdict (`worst`, `|z|` → `ln|z|/T`), and PID + LQG (the DSP's controller)
/// likewise.
#[test]
fn verdicts_equal_the_growth_of_a_linear_simulation() {
    for path in ["examples/seed_rotor.toml", "examples/ufu_amb_rig.toml"] {
        let mut spec = ambrotor::input::load(path).unwrap();
        let lab = LoopAsBuilt::apply(&mut spec, false);
        let study = Study::new(spec);
        let speeds = [0.0, 200.0, 400.0];
        let design = study.design(&speeds).unwrap();
        let w = design.analyses.whole_rotor.as_ref().unwrap();
        let t_file = w.sample_time_s.expect("the loop as built is sampled");
        assert_eq!(lab.sample_rate_hz, Some(1.0 / t_file));
        let zeta = study.spec.erom.damping_ratio;
        let rotor = ModalRotor::new(study.model(), w.plane_modes, zeta).unwrap();
        for (rate, check_design) in [(1.0 / t_file, true), (2.0 / t_file, false)] {
            let spec = at_rate(path, rate);
            let erom = study.erom().unwrap();
            let d = Designer::new(&spec, erom, &spec.controller.design).unwrap();
            let t = 1.0 / rate;
            let (g, ts) = d.loop_plant_as_built(Some(&rotor), 400.0).unwrap();
            assert_eq!(ts, Some(t));
            let mut loops = vec![("PID", d.pid_as_run().unwrap(), w.pid.worst[2])];
            if check_design {
                let lqg = d
                    .lqg_loop_controller(
                        400.0,
                        design.synthesis.lq.weight,
                        &design.synthesis.recovery.estimator,
                    )
                    .unwrap();
                loops.push(("PID+LQG", lqg, w.lqg.worst[2]));
            }
            for (name, k, worst) in loops {
                let sigma = eigen_growth(&d, &rotor, 400.0, &k);
                if check_design {
                    let verdict = worst.ln() / t;
                    assert!(
                        (verdict - sigma).abs() <= 1e-6 * sigma.abs().max(1.0),
                        "{path} {name}: verdict {verdict} vs the loop's {sigma}"
                    );
                }
                let sim = simulated_growth(&g, &k, t, 8.0, 0.2);
                assert!(
                    (sim - sigma).abs() <= 0.01 * sigma.abs(),
                    "{path} {name} at {rate} Hz: simulated {sim} 1/s vs verdict {sigma} 1/s"
                );
            }
        }
    }
}

/// Without `sample_rate_hz` the default DSP rate applies to the design, the simulation's
/// chain and the statement at the top; `--analog` (apply with `analog`) removes it everywhere.
#[test]
fn one_default_rate_for_every_analysis() {
    let mut spec = ambrotor::input::load("examples/compressor.toml").unwrap();
    spec.controller.radial.chain.sample_rate_hz = None;
    spec.controller
        .radial
        .overrides
        .iter_mut()
        .for_each(|o| o.chain.sample_rate_hz = None);
    let mut analog = spec.clone();
    let lab = LoopAsBuilt::apply(&mut spec, false);
    assert_eq!(lab.rate_source, RateSource::Default);
    assert_eq!(
        lab.sample_rate_hz,
        Some(ambrotor::control::DEFAULT_SAMPLE_RATE_HZ)
    );
    assert!(lab.line().contains("default DSP rate"), "{}", lab.line());
    let sim = ambrotor::sim::SignalChain::from_spec(&spec).unwrap();
    assert_eq!(
        sim.sample_rate_hz,
        Some(ambrotor::control::DEFAULT_SAMPLE_RATE_HZ)
    );
    assert_eq!(
        ambrotor::sim::DEFAULT_SAMPLE_RATE_HZ,
        ambrotor::control::DEFAULT_SAMPLE_RATE_HZ
    );
    for a in &spec.ambs {
        let c = spec.controller.radial.for_amb(&a.name).chain;
        assert_eq!(c.sample_rate_hz, lab.sample_rate_hz, "{}", a.name);
    }
    let lab = LoopAsBuilt::apply(&mut analog, true);
    assert_eq!(lab.rate_source, RateSource::Analog);
    assert!(analog.ambs.iter().all(|a| analog
        .controller
        .radial
        .for_amb(&a.name)
        .chain
        .sample_rate_hz
        .is_none()));
}

/// `report --json`'s sections name one chain: the loop stated at the top, the design's loop
/// (its own statement and the whole-rotor verdicts' sample time, which API 617 is marked
/// with) and the run-up's sample rate.
#[test]
fn report_sections_name_the_same_chain() {
    let dir = tempfile::tempdir().unwrap();
    crate::common::report_example(dir.path());
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(f)).unwrap()).unwrap()
    };
    let top = read("loop_as_built.json");
    let design = read("design.json");
    let runup = read("runup.json");
    let rate = top["sample_rate_hz"].as_f64().unwrap();
    let spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    assert_eq!(
        Some(rate),
        spec.controller.radial.chain.sample_rate_hz,
        "the rotor file's rate"
    );
    assert_eq!(top["rate_source"], "file");
    assert_eq!(design["loop_as_built"], top);
    let t = design["whole_rotor"]["sample_time_s"].as_f64().unwrap();
    assert!((t * rate - 1.0).abs() < 1e-12, "{t}");
    assert_eq!(runup["sample_rate_hz"].as_f64().unwrap(), rate);
    assert_eq!(top["discretisation"], "tustin");
    assert_eq!(design["loop_as_built"]["delay_s"], top["delay_s"]);
    // One verdict per controller, and the Kalman filter search's check named as the design
    // model's.
    for c in ["pid", "lqg"] {
        assert_eq!(
            design["verdicts"][c]["stable"],
            design[format!("stable_{c}")],
            "{c}"
        );
    }
    let check = &design["lqg_estimator"]["loop_check"];
    assert!(check.get("stable").is_none() && check["design_model_stable"].is_boolean());
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(
        html.contains(&format!("sampled at {rate} Hz")),
        "the page states the loop"
    );
}
