//! `ambrotor design`'s acceptance checks: the loop as built (controller kind and
//! signal chain) in the design, the sensitivity and margins at the controller input, the
//! closed-loop critical speeds, API 617 and the static load of a horizontal rotor.

use ambrotor::closedloop::analysis::{sensitivity, ClosedLoopMode};
use ambrotor::closedloop::gravity::{static_loads, GRAVITY_M_S2};
use ambrotor::closedloop::lqg::{kalman_filter, Estimator};
use ambrotor::closedloop::radial::paths;
use ambrotor::closedloop::{crossings, design, lqg_sensitivity, Augmented, Design, SpeedPoint};
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::fe::FeModel;
use ambrotor::input::{parse_rotor, RotorSpec};
use ambrotor::plant::{rotor_plant, PlantKind};
use faer::Mat;
use std::f64::consts::PI;

pub fn seed_with(extra: &str) -> RotorSpec {
    let text = crate::common::paper_example_text();
    parse_rotor(&format!("{text}\n{extra}\n"), "seed_chain.toml").unwrap()
}

const CHAIN: &str =
    "[controller.chain]\namplifier_bandwidth_hz = 10000.0\nsensor_bandwidth_hz = 20000.0";

/// The design at rest and 20 Hz (no critical speed: the weight search has nothing to do).
fn quick_design(spec: &RotorSpec) -> (Design, Augmented) {
    let model = FeModel::new(spec);
    let d = design(spec, &model, &[0.0, 20.0]).unwrap();
    let lin = LinearErom::new(&Erom::identify(spec, &model).unwrap());
    let plant = rotor_plant(&lin, spec, 0.0, PlantKind::Amb).unwrap();
    let aug = Augmented::from_paths(
        &plant,
        &d.synthesis.axes,
        &paths(&d.synthesis.loops).unwrap(),
    )
    .unwrap();
    (d, aug)
}

pub fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f64::max)
}

/// With an amplifier and a sensor lag (no delay: both routes are exact) the PID sensitivity at
/// the controller input by the transfer matrix `(I + L)⁻¹` of `LoopTransfer` equals the
/// closed-loop state space of the augmented system with the chain's blocks in its paths,
/// `1 − [C (sI − A_cl)⁻¹ B_U]_kk`: two independent routes, equal to round-off (1e-7 relative,
/// the conditioning of `I + L` near the sharp elastic resonances). The tuning saw the chain:
/// the rigid modes meet the targets to 1e-6 with gains that differ from the ideal loop's.
#[test]
fn design_sees_the_signal_chain() {
    let (d, aug) = quick_design(&seed_with(CHAIN));
    let hz = &d.analyses.acceptance.sensitivity_hz;
    let ss = sensitivity(&aug.closed(None), &aug.b_u, &aug.c, hz).unwrap();
    for (k, curve) in d
        .analyses
        .acceptance
        .pid_sensitivity_at_rest
        .iter()
        .enumerate()
    {
        let e = max_rel(curve, &ss[k]);
        assert!(e < 1e-7, "axis {k}: {e:e}");
    }
    for (m, t) in d.analyses.rigid_modes_hz.iter().zip([35.0, 85.0]) {
        assert!(
            (m / t - 1.0).abs() < 1e-6,
            "{:?}",
            d.analyses.rigid_modes_hz
        );
    }
    let (ideal, ideal_aug) = quick_design(&seed_with(""));
    // One amplifier and one sensor state per axis.
    assert_eq!(
        aug.n_states(),
        ideal_aug.n_states() + 2 * d.synthesis.axes.len()
    );
    for (a, b) in d.synthesis.gains.iter().zip(&ideal.synthesis.gains) {
        assert!((a / b - 1.0).abs() > 1e-5, "chain {a} vs ideal {b}");
    }
    // The reported PID peak is the largest |S| (refined beyond the grid samples).
    for (v, curve) in d.analyses.acceptance.pid.axes.iter().zip(&ss) {
        let v = v.as_ref().unwrap();
        let grid = curve.iter().copied().fold(0.0, f64::max);
        assert!(v.stability.sensitivity_peak >= grid * (1.0 - 1e-12));
    }
}

/// PID + LQG with a zero LQ gain: the Kalman filter's states then never reach the loop, so the
/// sensitivity at the sensor is the PID's (identity, 1e-9 relative).
#[test]
fn lqg_sensitivity_without_lq_gain_is_the_pid_one() {
    let (d, aug) = quick_design(&seed_with(""));
    let plain = Estimator {
        force_noise_n: 1.0,
        sensor_noise_m: 1e-6,
        recovery_current_a: 0.0,
        min_decay_per_s: 0.0,
    };
    let l = kalman_filter(&aug, &plain).unwrap().l;
    let k = Mat::<f64>::zeros(aug.c.nrows(), aug.n_states());
    let hz = &d.analyses.acceptance.sensitivity_hz;
    let ss = sensitivity(&aug.closed(None), &aug.b_u, &aug.c, hz).unwrap();
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    for (axis, pid) in ss.iter().enumerate() {
        let lqg = lqg_magnitude(&aug, &k, &l, axis, &w);
        let e = max_rel(&lqg, pid);
        assert!(e < 1e-9, "axis {axis}: {e:e}");
    }
}

/// `|S_kk|` of `lqg_sensitivity` over `w` (rad/s).
fn lqg_magnitude(aug: &Augmented, k: &Mat<f64>, l: &Mat<f64>, axis: usize, w: &[f64]) -> Vec<f64> {
    lqg_sensitivity(aug, k, l, axis)
        .unwrap()
        .freqresp(w)
        .unwrap()
        .siso(0, 0)
        .iter()
        .map(|v| v.norm())
        .collect()
}

fn point(speed_hz: f64, modes: &[(f64, f64)]) -> SpeedPoint {
    SpeedPoint {
        speed_hz,
        modes: modes
            .iter()
            .map(|&(frequency_hz, damping_ratio)| ClosedLoopMode {
                frequency_hz,
                damping_ratio,
            })
            .collect(),
        max_real: -1.0,
        stable: true,
    }
}

/// Straight Campbell lines cross 1× where the closed form says: `f = 35` at 35 Hz, `f = 50 +
/// s/2` at 100 Hz (linear interpolation is exact on lines: 1e-12), damping interpolated; a
/// duplicate (x/y) line gives one crossing.
#[test]
fn closed_loop_crossings_of_straight_lines() {
    let pts: Vec<SpeedPoint> = (0..30)
        .map(|i| {
            let s = 7.0 * i as f64;
            let f = 50.0 + 0.5 * s;
            point(s, &[(35.0, 0.1), (35.0, 0.1), (f, 0.02 + 1e-4 * s)])
        })
        .collect();
    let c = crossings(&pts);
    assert_eq!(c.len(), 2, "{c:?}");
    assert!((c[0].speed_hz - 35.0).abs() < 1e-12 && (c[0].damping_ratio - 0.1).abs() < 1e-12);
    assert!((c[1].speed_hz - 100.0).abs() < 1e-12, "{c:?}");
    assert!((c[1].damping_ratio - (0.02 + 1e-2)).abs() < 1e-12, "{c:?}");
    assert!(c[0].frequency_slope.abs() < 1e-12 && (c[1].frequency_slope - 0.5).abs() < 1e-12);
}

/// A horizontal rotor's weight is carried by its two AMBs: forces sum to `m g` and balance the
/// moment about the centre of gravity (1e-12 relative); control current `F/k_i`. Vertical: none.
#[test]
fn static_load_balances_the_weight() {
    let spec = seed_with("").clone();
    let model = FeModel::new(&spec);
    let mp = model.mass_properties();
    assert!(static_loads(&spec, &mp).unwrap().is_empty());
    let text = crate::common::paper_example_text();
    let h = parse_rotor(
        &text.replacen("[rotor]\n", "[rotor]\norientation = \"horizontal\"\n", 1),
        "h.toml",
    )
    .unwrap();
    let loads = static_loads(&h, &mp).unwrap();
    let w = mp.mass_kg * GRAVITY_M_S2;
    let sum: f64 = loads.iter().map(|l| l.load_n).sum();
    assert!((sum / w - 1.0).abs() < 1e-12);
    let moment: f64 = loads
        .iter()
        .zip(&h.ambs)
        .map(|(l, a)| l.load_n * (a.z - mp.cg_z_m))
        .sum();
    assert!(moment.abs() < 1e-12 * w, "{moment}");
    for (l, a) in loads.iter().zip(&h.ambs) {
        assert!((l.control_current_a * a.current_gain / l.load_n - 1.0).abs() < 1e-12);
    }
}

/// API 617 on the example (PID): the lightly damped elastic peak's amplification factor by
/// half-power agrees with `(1 − σ)/(2ζ)` of the PID closed-loop Campbell crossing nearest to it
/// (ζ its damping ratio, σ = df/dΩ its slope: the peak over speed is narrower by `1 − σ` than
/// over frequency; light damping, one dominant mode: 10 %, ζ and σ being interpolated on a 20 Hz
/// grid) and
/// sits within 1 % of that crossing; with `[operating]` each verdict is `margin ≥ required`.
#[test]
fn api617_on_the_example() {
    let spec = seed_with("[operating]\nmin_speed_hz = 50.0\nmax_speed_hz = 120.0");
    let model = FeModel::new(&spec);
    let speeds: Vec<f64> = (0..=20).map(|i| 20.0 * i as f64).collect();
    let d = design(&spec, &model, &speeds).unwrap();
    let a = &d.analyses.acceptance;
    let u = a.unbalance_g_mm.unwrap();
    let m = Erom::identify(&spec, &model).unwrap().target.mass_kg;
    assert!((u / (6350.0 * m / 7200.0) - 1.0).abs() < 1e-12);
    let light = a
        .api617
        .iter()
        .filter(|p| p.check.amplification_factor.is_some_and(|af| af > 20.0))
        .max_by(|x, y| x.amplitude_m.total_cmp(&y.amplitude_m))
        .expect("a lightly damped peak");
    let af = light.check.amplification_factor.unwrap();
    let near = a.closed_loop_critical_speeds[0]
        .iter()
        .min_by(|x, y| {
            (x.speed_hz - light.check.speed_hz)
                .abs()
                .total_cmp(&(y.speed_hz - light.check.speed_hz).abs())
        })
        .unwrap();
    assert!(
        (near.speed_hz / light.check.speed_hz - 1.0).abs() < 0.01,
        "{near:?} {light:?}"
    );
    let closed_form = (1.0 - near.frequency_slope) / (2.0 * near.damping_ratio);
    assert!(
        (af / closed_form - 1.0).abs() < 0.10,
        "AF {af} vs (1 − σ)/(2ζ) {closed_form} ({near:?})"
    );
    for p in &a.api617 {
        let c = &p.check;
        let want = c
            .required_margin_percent
            .is_none_or(|r| c.margin_percent.unwrap() >= r);
        assert_eq!(c.pass, Some(want), "{c:?}");
    }
    // The lowest closed-loop critical speed is the parallel rigid mode (35 Hz at rest).
    let lowest = a.closed_loop_critical_speeds[0][0].speed_hz;
    assert!((lowest / 35.0 - 1.0).abs() < 0.1, "{lowest}");
    // Per controller (PID + LQG, PID + LQ): the worst response at least 20 dB below PID's (the
    // vibration controller damps the lightly damped peak; the closed form above does not
    // apply to LQG as is: its Campbell has crossings of Kalman-filter modes sitting on the
    // transmission zeros, ζ ≈ 0.007, that the unbalance barely excites), and every verdict is
    // margin ≥ required.
    let worst = |p: &[ambrotor::closedloop::UnbalancePeak]| {
        p.iter().map(|x| x.amplitude_m).fold(0.0, f64::max)
    };
    for peaks in [&a.api617_lqg, &a.api617_lq] {
        assert!(!peaks.is_empty());
        eprintln!("worst {} m vs PID {} m", worst(peaks), worst(&a.api617));
        assert!(worst(peaks) < 0.1 * worst(&a.api617)); // measured: 2.6 µm (LQG), 1.6 µm (LQ) vs 625 µm
        for p in peaks {
            let c = &p.check;
            let want = c
                .required_margin_percent
                .is_none_or(|r| c.margin_percent.unwrap() >= r);
            assert_eq!(c.pass, Some(want), "{c:?}");
        }
    }
}

/// `ambrotor design --json` carries the acceptance keys (one value per axis, a zone letter, the
/// API 617 entries with their five keys, the closed-loop critical speeds per controller), and
/// `ambrotor modes --amb` gives the closed-loop rigid modes at rest at the tuning targets
/// (35 / 85 Hz to 1e-3: the table's rounding).
#[test]
fn design_json_and_modes_amb() {
    let exe = env!("CARGO_BIN_EXE_ambrotor");
    let o = std::process::Command::new(exe)
        .args([
            "design",
            "examples/seed_rotor.toml",
            "--analog",
            "--speeds",
            "0:400:21",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "sensitivity_peaks",
        "sensitivity_peak_hz",
        "iso_zone",
        "gain_margin_db",
        "phase_margin_deg",
        "sensitivity_peaks_pid",
        "iso_zone_pid",
        "gain_margin_db_pid",
        "phase_margin_deg_pid",
    ] {
        let m = v[key].as_object().unwrap_or_else(|| panic!("{key}"));
        assert_eq!(m.len(), 4, "{key}: {m:?}");
    }
    for z in v["iso_zone"].as_object().unwrap().values() {
        assert!(["A", "B", "C", "D"].contains(&z.as_str().unwrap()));
    }
    for key in ["api617_lqg", "api617_lq"] {
        assert!(!v[key].as_array().unwrap().is_empty(), "{key}");
    }
    let api = v["api617"].as_array().unwrap();
    assert!(!api.is_empty());
    for p in api {
        for key in [
            "speed_hz",
            "amplification_factor",
            "required_margin_percent",
            "margin_percent",
            "pass",
        ] {
            assert!(p.get(key).is_some(), "{key} in {p}");
        }
        assert!(p["pass"].is_null(), "no [operating]: no verdict");
    }
    for c in ["pid", "lq", "lqg"] {
        assert!(v["closed_loop_critical_speeds_hz"][c].is_array(), "{c}");
    }
    assert!(v["sensitivity_peaks_lq_input_side"].is_object());
    let o = std::process::Command::new(exe)
        .args([
            "modes",
            "examples/seed_rotor.toml",
            "--analog",
            "--amb",
            "--controller",
            "pid",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["controller"], "pid");
    let f: Vec<f64> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(
        (f[0] / 35.0 - 1.0).abs() < 1e-3 && (f[1] / 85.0 - 1.0).abs() < 1e-3,
        "{f:?}"
    );
}

/// A digital controller at 10 MHz: the design's PID verdict is the sampled-data one
/// (`sampled`), and it converges to the analog loop's: the sensitivity peak within 2 % (the
/// seed's B2 peak, |S| ≈ 12, turns a phase error φ into about |S| φ relative: ω T ≈ 1e-4 rad
/// at the 188 Hz mode) at the same frequency within 0.1 %.
#[test]
fn sampled_design_converges_to_the_analog_one() {
    let (analog, _) = quick_design(&seed_with(""));
    let (digital, _) = quick_design(&seed_with("[controller.chain]\nsample_rate_hz = 1.0e7"));
    assert!(digital.analyses.acceptance.sampled && !analog.analyses.acceptance.sampled);
    for (a, d) in analog
        .analyses
        .acceptance
        .pid
        .axes
        .iter()
        .zip(&digital.analyses.acceptance.pid.axes)
    {
        let (a, d) = (
            &a.as_ref().unwrap().stability,
            &d.as_ref().unwrap().stability,
        );
        assert!(
            (d.sensitivity_peak / a.sensitivity_peak - 1.0).abs() < 0.02,
            "{} vs {}",
            d.sensitivity_peak,
            a.sensitivity_peak
        );
        assert!((d.sensitivity_peak_hz / a.sensitivity_peak_hz - 1.0).abs() < 1e-3);
    }
}

/// `modes --amb` per controller: without `--controller` it takes the design's recommendation
/// (PID + LQG on the example: its Kalman filter meets the targets in the continuous loop) and
/// says so, on the whole rotor, the same modes as `--controller lqg`; the PID + LQ (ideal)
/// modes at rest are the eigenvalues of the design's own closed loop there (the design's
/// Campbell point at 0 Hz, to 1e-9 relative: the same matrices assembled twice).
#[test]
fn modes_amb_per_controller() {
    let exe = env!("CARGO_BIN_EXE_ambrotor");
    // The paper's analog loop: the example without its DSP chain, as `paper_example` below.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("seed_rotor_analog.toml");
    std::fs::write(&file, crate::common::paper_example_text()).unwrap();
    let file = file.to_str().unwrap();
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["modes", file, "--analog", "--amb", "--json"];
        args.extend_from_slice(extra);
        let o = std::process::Command::new(exe)
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let default = run(&[]);
    assert_eq!(default["controller"], "lqg");
    assert!(default["controller_chosen_by"]
        .as_str()
        .unwrap()
        .contains("recommended"));
    let spec = crate::common::paper_example();
    let model = FeModel::new(&spec);
    let d = design(&spec, &model, &[0.0, 400.0]).unwrap();
    assert_eq!(
        default["rotor_model"]["ideal"], false,
        "PID + LQG on the whole rotor"
    );
    assert_eq!(default["modes"], run(&["--controller", "lqg"])["modes"]);
    for (v, point) in [(&run(&["--controller", "lq"]), &d.analyses.campbell_lq[0])] {
        let got: Vec<f64> = v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["frequency_hz"].as_f64().unwrap())
            .collect();
        for (g, w) in got.iter().zip(&point.modes) {
            assert!((g / w.frequency_hz - 1.0).abs() < 1e-9, "{g} vs {w:?}");
        }
    }
}

/// The whirl of the closed-loop crossings (PID, the example over 0-400 Hz): the gyroscopic
/// split of a rigid mode puts its backward crossing below its forward one (the backward branch
/// falls with speed, the forward one rises), and the elastic crossings keep the whirl order of
/// the FE Campbell's (1B, 1F, 2B: the AMBs stiffen those modes, they do not turn their whirl),
/// an independent classification (the FE solver's eigenvectors).
#[test]
fn closed_loop_crossings_have_their_whirl() {
    use ambrotor::modal::{Campbell, ModalOptions, Whirl};
    let spec = seed_with("");
    let model = FeModel::new(&spec);
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let d = design(&spec, &model, &speeds).unwrap();
    let pid = &d.analyses.acceptance.closed_loop_critical_speeds[0];
    assert!(pid.iter().all(|c| c.whirl.is_some()), "{pid:?}");
    let whirl = |lo: f64, hi: f64| -> Vec<Whirl> {
        pid.iter()
            .filter(|c| (lo..hi).contains(&c.speed_hz))
            .filter_map(|c| c.whirl)
            .collect()
    };
    // The parallel (near 35 Hz) and conical (near 85 Hz) pairs.
    assert_eq!(whirl(25.0, 45.0), [Whirl::Backward, Whirl::Forward]);
    assert_eq!(whirl(60.0, 110.0), [Whirl::Backward, Whirl::Forward]);
    let fe = Campbell::compute(&model, &speeds, &ModalOptions::default(), None).unwrap();
    let fe_elastic: Vec<Whirl> = fe
        .critical_speeds
        .iter()
        .filter(|c| !c.rigid)
        .map(|c| c.whirl)
        .collect();
    assert_eq!(whirl(120.0, 400.0), fe_elastic);
}

/// PID + LQG as one controller `i = −K(s) y_m` (`Designer::lqg_controller`) in the exact loop
/// of PID alone's plant and chains: without a chain its sensitivity at the controller input
/// equals the closed-loop form of `lqg_sensitivity` (the augmented system with the observer,
/// `S = I + [C 0](sI − A_cl)⁻¹ B_v`), axis by axis, at rest and at 206 Hz spin, to 1e-8 relative
/// over 1-2000 Hz (two realisations of one transfer function: ~1e-12 measured, the margin
/// covers the conditioning near the sensitivity peaks).
#[test]
fn lqg_controller_loop_equals_the_closed_loop_sensitivity() {
    use ambrotor::closedloop::analysis::log_grid;
    use ambrotor::control::LoopTransfer;
    let spec = seed_with("");
    let model = FeModel::new(&spec);
    let erom = Erom::identify_checked(&spec, &model).unwrap();
    let designer =
        ambrotor::closedloop::Designer::new(&spec, &erom, &spec.controller.design).unwrap();
    let est = Estimator {
        force_noise_n: 1.0,
        sensor_noise_m: 1e-6,
        recovery_current_a: 10.0,
        min_decay_per_s: 220.0,
    };
    let weight = 1e-3;
    let hz = log_grid(1.0, 2000.0, 800);
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    let lin = LinearErom::new(&erom);
    for s in [0.0, 206.0] {
        let aug = designer.dsp_augmented(s).unwrap();
        let k = designer.dsp_gain(&aug, weight).unwrap();
        let l = kalman_filter(&aug, &est).unwrap().l;
        let plant = rotor_plant(&lin, &spec, 2.0 * PI * s, PlantKind::Amb).unwrap();
        // Currents in, axis sensors out (the plant has no feed-through).
        let ax = &designer.axes;
        let (n, q) = (plant.nstates(), ax.len());
        let axis_plant = ambrotor::statespace::StateSpace::new(
            plant.a().to_owned(),
            Mat::from_fn(n, q, |i, j| plant.b()[(i, ax[j].current_input)]),
            Mat::from_fn(q, n, |i, j| plant.c()[(ax[i].sensor_output, j)]),
            Mat::zeros(q, q),
            None,
        )
        .unwrap();
        let ctrl = designer.lqg_controller(s, weight, &est).unwrap();
        let ideal = ambrotor::control::SignalChain::analog_loop(Vec::new());
        let lt = LoopTransfer::new(&axis_plant, &ctrl, &ideal).unwrap();
        for axis in 0..designer.axes.len() {
            let exact: Vec<f64> = lt
                .axis_sensitivity(axis, &w)
                .unwrap()
                .iter()
                .map(|v| v.norm())
                .collect();
            let closed = lqg_magnitude(&aug, &k, &l, axis, &w);
            let e = max_rel(&exact, &closed);
            assert!(e < 1e-8, "{s} Hz axis {axis}: {e:e}");
        }
    }
}
