//! API 617 Level I stability: the anticipated cross-coupling against an independent value, the
//! log decrement and Q0 of a single-mode rotor on the AMB loop against the closed form, the Q0
//! search, the screening criteria at their boundaries, the `[[impeller]]` errors and the
//! compressor example's verdict.

use ambrotor::closedloop::LoopController;
use ambrotor::input::{parse_rotor, Impeller, StageKind};
use ambrotor::standards::api617_level1::{
    anticipated_cross_coupling, csr_boundary, find_q0, screen, CsrPoint, Q0_RELATIVE_TOLERANCE,
};
use ambrotor::study::stability::StabilityOptions;
use ambrotor::study::Study;
use faer::c64;
use std::f64::consts::PI;

fn impeller(power_w: f64, d: f64, h: f64, ratio: f64) -> Impeller {
    Impeller {
        name: "i".into(),
        z: 0.0,
        kind: StageKind::Centrifugal,
        rated_power_w: power_w,
        diameter_m: d,
        discharge_width_m: h,
        density_ratio: ratio,
        suction_density_kg_m3: None,
    }
}

/// ROSS 3.x's `stability_level_1` docstring example: two stages of 10 kW, D = 0.35 m,
/// H = 0.08 m, ρ_d/ρ_s = 1.11 and 1.14 at 1000 rpm give Qa = 23022.32142857143 N/m with the
/// standard's rounded C = 9.55; here `T = P/Ω` exactly (C = 60/2π = 9.5493), 7.3e-5 lower.
#[test]
fn anticipated_cross_coupling_matches_ross_example() {
    let f = 1000.0 / 60.0;
    let qa = anticipated_cross_coupling(&impeller(1e4, 0.35, 0.08, 1.11), f)
        + anticipated_cross_coupling(&impeller(1e4, 0.35, 0.08, 1.14), f);
    let ross = 23022.32142857143 * (60.0 / (2.0 * PI)) / 9.55;
    assert!((qa / ross - 1.0).abs() < 1e-12, "{qa} vs {ross}");
    assert!((qa / 23022.32142857143 - 1.0).abs() < 1e-4);
    // An axial stage: B = 1.5 and no density ratio.
    let mut ax = impeller(1e4, 0.35, 0.08, 1.11);
    ax.kind = StageKind::Axial;
    let q = anticipated_cross_coupling(&ax, f);
    assert!((q - 1.5 * 1e4 / (2.0 * PI * f) / (0.35 * 0.08)).abs() < 1e-9 * q);
}

const KI: f64 = 100.0;
const KS: f64 = 1e5;
const KP: f64 = 1e4;
const KD: f64 = 5.0;

/// A rigid-like rotor (0.4 m × 100 mm steel: first bending near 2.9 kHz) on two identical AMBs
/// symmetric about its centre, collocated sensors, an ideal PD (`kind = "pid"`, derivative
/// filter at 100 kHz), no gyroscopics, the impeller at the centre: its cylindrical mode is one
/// mode `m s² + c s + k − i Q = 0` (`w = x + i y`) with `k = 2 (k_i k_p − k_s)`, `c = 2 k_i k_d`.
fn single_mode_rotor() -> Study {
    let text = format!(
        r#"
[model]
gyroscopic = false
[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3
[[shaft]]
length = 0.4
outer_diameter = 0.1
material = "steel"
elements = 20
[[amb]]
name = "A1"
z = 0.02
current_gain = {KI}
negative_stiffness = {KS}
[[amb]]
name = "A2"
z = 0.38
current_gain = {KI}
negative_stiffness = {KS}
[[sensor]]
name = "S1"
z = 0.02
[[sensor]]
name = "S2"
z = 0.38
[controller]
kind = "pid"
kp = {KP}
kd = {KD}
derivative_filter_hz = 1e5
[operating]
min_speed_hz = 50.0
max_speed_hz = 100.0
[[impeller]]
z = 0.2
rated_power_kw = 125.0
diameter_m = 0.3
discharge_width_m = 0.02
density_ratio = 1.0
"#
    );
    Study::new(parse_rotor(&text, "single_mode.toml").unwrap())
}

/// The forward root of `m s² + c s + k − i q = 0` and its log decrement.
fn closed_form(m: f64, c: f64, k: f64, q: f64) -> (f64, f64) {
    let disc = (c64::new(c * c - 4.0 * m * k, 4.0 * m * q)).sqrt();
    let roots = [(-c + disc) / (2.0 * m), (-c - disc) / (2.0 * m)];
    let s = roots.into_iter().find(|s| s.im > 0.0).unwrap();
    let zeta = -s.re / s.norm();
    (
        s.im / (2.0 * PI),
        2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt(),
    )
}

/// δ and the frequency at Q = 0 and at Q_A, and Q_0, against the closed form of the single
/// mode. The model is not exactly one mode: the shaft's flexibility at the AMBs (its retained
/// elastic modes near 2.9 kHz, modal stiffness about 1e9 N/m) softens the 9e5 N/m AMB supports
/// and their damping by about 1e-3 (measured: the frequency 2.5e-4 low, δ 4.0e-4 low at rest and
/// 6.7e-4 at Q_A, where the cross-coupling's own change of δ, 0.175, agrees to 2e-3); the
/// derivative filter adds 6e-5 of the mass. Hence δ to 1e-3 absolute, the frequency to 2e-3
/// relative, and Q_0 = c √(k/m) (where Re s = 0) to 3e-3 relative (that offset of δ over the
/// slope dδ/dQ, 9e-4, plus the bisection's 1e-3 bracket).
#[test]
fn single_mode_log_decrement_and_q0_match_closed_form() {
    let s = single_mode_rotor();
    let r = s
        .stability(&StabilityOptions {
            controller: Some(LoopController::Pid),
            curve_points: 2,
            ..StabilityOptions::default()
        })
        .unwrap();
    assert_eq!(r.loop_model, "continuous");
    let m = s.model().mass_properties().mass_kg;
    let (k, c) = (2.0 * (KI * KP - KS), 2.0 * KI * KD);
    for (q, mode) in [(0.0, r.mode_at_zero), (r.qa_n_per_m, r.mode_at_qa)] {
        let (f, delta) = closed_form(m, c, k, q);
        assert!(
            (mode.log_decrement - delta).abs() < 1e-3,
            "Q = {q}: δ {} vs closed form {delta}; {} Hz vs {f}",
            mode.log_decrement,
            mode.frequency_hz
        );
        assert!(
            (mode.frequency_hz / f - 1.0).abs() < 2e-3,
            "{} vs {f}",
            mode.frequency_hz
        );
    }
    let q0 = c * (k / m).sqrt();
    let got = r.q0_n_per_m.unwrap();
    assert!((got / q0 - 1.0).abs() < 3e-3, "Q0 {got} vs {q0}");
    let [lo, hi] = r.q0_bracket_n_per_m;
    assert!(hi - lo <= Q0_RELATIVE_TOLERANCE * hi && lo <= got && got <= hi);
}

/// The search on a known curve: δ = 1 − Q/Q* gives Q* to the bracket's 1e-3; a δ not positive
/// at rest gives 0; one positive everywhere gives None with the last damped Q as a lower bound.
#[test]
fn q0_search_brackets_the_zero() {
    let q_star = 3.7e6;
    let s = find_q0::<()>(1e5, |q| Ok(1.0 - q / q_star)).unwrap();
    let q0 = s.q0_n_per_m.unwrap();
    assert!((q0 / q_star - 1.0).abs() <= Q0_RELATIVE_TOLERANCE);
    let [lo, hi] = s.bracket_n_per_m;
    assert!(lo < q_star && q_star <= hi && hi - lo <= Q0_RELATIVE_TOLERANCE * hi);
    let z = find_q0::<()>(1e5, |q| Ok(-0.01 - q)).unwrap();
    assert_eq!(z.q0_n_per_m, Some(0.0));
    let n = find_q0::<()>(1e5, |_| Ok(0.5)).unwrap();
    assert_eq!(n.q0_n_per_m, None);
    assert!(n.bracket_n_per_m[0] >= 8192.0 * 1e5);
}

/// The criteria at their boundaries: Q0/QA = 2 and δ_A = 0.1 meet (a) and (b); just below
/// either fails; between 2 and 10 the CSR point decides (Region A passes, Region B and an
/// unknown point do not); from 10 on (c) does not apply.
#[test]
fn screening_criteria_at_their_boundaries() {
    let region_a = CsrPoint::new(2.0, 30.0);
    let region_b = CsrPoint::new(2.6, 10.0);
    assert!(!region_a.region_b && region_b.region_b);
    assert!(screen(2.0, 0.1, Some(&region_a)).pass);
    assert!(!screen(2.0 - 1e-9, 0.1, Some(&region_a)).pass);
    assert!(!screen(2.0, 0.1 - 1e-9, Some(&region_a)).pass);
    assert!(!screen(5.0, 0.5, Some(&region_b)).pass);
    let unknown = screen(5.0, 0.5, None);
    assert!(!unknown.pass && unknown.csr_met.is_none() && unknown.reasons.len() == 1);
    assert!(screen(10.0, 0.1, None).pass);
    assert!(screen(10.0, 0.1, Some(&region_b)).pass);
    assert!(!screen(9.999, 0.1, Some(&region_b)).pass);
    // The Region A/B boundary: 2.5 to 16.53 kg/m³, 2.0 from 60 kg/m³, continuous between.
    assert_eq!(csr_boundary(0.0), 2.5);
    assert!((csr_boundary(16.53) - 2.5).abs() < 1e-3);
    assert!((csr_boundary(16.53 + 1e-9) - 2.5).abs() < 1e-3);
    assert!((csr_boundary(60.0) - 2.0).abs() < 1e-12);
    assert_eq!(csr_boundary(100.0), 2.0);
}

const BASE: &str = r#"
[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3
[[shaft]]
length = 0.5
outer_diameter = 0.05
material = "steel"
elements = 10
"#;

/// A bad `[[impeller]]` is refused with file:line:col, the key and the reason.
#[test]
fn impeller_errors_name_the_line_key_and_reason() {
    let cases = [
        ("z = 0.6\nrated_power_kw = 10.0\ndiameter_m = 0.2\ndischarge_width_m = 0.01\ndensity_ratio = 1.2", "impeller[0].z", "outside the rotor"),
        ("z = 0.4\nrated_power_kw = 10.0\ndiameter_m = 0.2\ndischarge_width_m = 0.2\ndensity_ratio = 1.2", "impeller[0].discharge_width_m", "not below"),
        ("z = 0.4\nrated_power_kw = 10.0\ndiameter_m = 0.2\ndischarge_width_m = 0.01", "impeller[0].density_ratio", "missing"),
        ("z = 0.4\nrated_power_kw = 10.0\ndiameter_m = 0.2\ndischarge_width_m = 0.01\ndensity_ratio = 0.8", "impeller[0].density_ratio", "below 1"),
        ("z = 0.4\nrated_power_kw = -1.0\ndiameter_m = 0.2\ndischarge_width_m = 0.01\ndensity_ratio = 1.2", "impeller[0].rated_power_kw", "positive"),
        ("z = 0.4\nkind = \"radial\"\nrated_power_kw = 1.0\ndiameter_m = 0.2\ndischarge_width_m = 0.01\ndensity_ratio = 1.2", "impeller[0].kind", "unknown kind"),
    ];
    for (body, key, reason) in cases {
        let text = format!("{BASE}[[impeller]]\n{body}\n");
        let e = parse_rotor(&text, "r.toml").unwrap_err().to_string();
        assert!(e.starts_with("r.toml:1"), "{e}");
        assert!(e.contains(key) && e.contains(reason), "{e}");
    }
    let ok = parse_rotor(
        &format!("{BASE}[[impeller]]\nz = 0.45\nkind = \"axial\"\nrated_power_kw = 10.0\ndiameter_m = 0.2\ndischarge_width_m = 0.01\n"),
        "r.toml",
    )
    .unwrap();
    assert_eq!(ok.impellers[0].density_ratio, 1.0);
    assert_eq!(ok.impellers[0].rated_power_w, 1e4);
}

/// The compressor example (PID + LQG on its 10 kHz DSP loop at 180 Hz, the controller of the
/// design over `ambrotor design`'s speeds): Level I passed with Q0/QA between 2 and 10 and the
/// machine in Region A; the first forward mode is the one that loses its damping (the whole loop
/// is stable exactly while δ > 0 on the curve).
///
/// Without `--controller` the Level I takes the controller the design recommends: that design's
/// Kalman recovery misses its targets over 0-400 Hz, but its PID + LQG is stable as built, while
/// PID alone, which its whole-rotor verdict calls unstable at 160-400 Hz, is not: it recommends
/// PID + LQG, and the Level I without `--controller` is the one with it. The one design serves
/// both: the study computes it once, and the Level I alone only its synthesis.
#[test]
fn compressor_example_verdict() {
    let s = Study::load(std::path::Path::new("examples/compressor.toml")).unwrap();
    let recommended = s.stability(&StabilityOptions::default()).unwrap();
    // The Level I needs only the synthesis: no design's analyses before one is asked for.
    assert_eq!(
        (s.computations().synthesis, s.computations().design),
        (1, 0)
    );
    let design = s.design(&StabilityOptions::default().speeds_hz).unwrap();
    assert!(!design.synthesis.recovery.met);
    let whole = design.analyses.whole_rotor.as_ref().unwrap();
    assert!(
        whole.pid.unstable_speeds_hz.contains(&180.0),
        "{:?}",
        whole.pid
    );
    assert!(whole.lqg.stable, "{:?}", whole.lqg);
    assert_eq!(recommended.controller, LoopController::Lqg);
    let r = s
        .stability(&StabilityOptions {
            controller: Some(LoopController::Lqg),
            ..StabilityOptions::default()
        })
        .unwrap();
    assert_eq!(recommended.log_decrement, r.log_decrement);
    assert_eq!(s.computations().design, 1);
    assert_eq!(s.computations().synthesis, 1);
    assert_eq!(r.loop_model, "sampled");
    assert_eq!(r.speed_hz, 180.0);
    assert!(r.level1_pass, "{:?}", r.verdict);
    assert!(r.log_decrement >= 0.1);
    let ratio = r.screening.q_ratio;
    assert!((2.0..10.0).contains(&ratio), "{ratio}");
    assert_eq!(r.csr.map(|c| c.region_b), Some(false));
    for p in &r.curve {
        assert_eq!(p.loop_stable, p.log_decrement > 0.0, "{p:?}");
    }
}
