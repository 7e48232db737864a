//! The second example, the UFU AMB test rig (`examples/ufu_amb_rig.toml`), against ROSS.
//!
//! Reference values: ROSS 3.1.0 (`pip install ross-rotordynamics==3.1.0`, Python 3.13), script
//! `tests/suite/reference/ufu_free_free_ross.py`: ROSS's own
//! `rotor_example_amb_complex_controllers(ambs=False)` rebuilt without the shaft's proportional
//! damping; mass `rotor.m`; natural frequencies from `scipy.linalg.eigh(rotor.K(0), rotor.M(0))`
//! (undamped, at rest), lateral modes picked by eigenvector share (> 99 % in x, y and the tilts),
//! each a degenerate x/y pair of which one is listed. The example file itself is written by
//! `tests/suite/reference/ufu_amb_rig_toml.py` from the facts of ROSS's `amb_models.py`.

use ambrotor::closedloop::{design, Designer};
use ambrotor::control::{polynomial, Controller, LoopTransfer};
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::input::{load, ControllerLaw, Orientation, RotorSpec};
use ambrotor::modal::PlaneModes;
use ambrotor::plant::{rotor_plant, PlantKind};
use faer::c64;
use std::f64::consts::PI;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/ufu_amb_rig.toml");

/// The rig as ROSS models it: the file without its DSP chain (ROSS's loop is analog, with
/// ideal amplifier and sensor) and without the weight (ROSS's magnetic bearing element is
/// linearised at its bias current alone, with no static current: the centred `k_s`, `k_i`).
fn ross_rig() -> RotorSpec {
    let mut spec =
        ambrotor::input::parse_rotor(&crate::common::without_chain(FILE), "ufu_amb_rig_ross.toml")
            .unwrap();
    spec.orientation = ambrotor::input::Orientation::Vertical;
    spec
}

/// ROSS `rotor.m`, kg.
const ROSS_MASS: f64 = 5.9356333565629065;

/// ROSS free-free lateral natural frequencies, Hz (eigh of ROSS's K and M, printed to 1e-6 Hz).
const ROSS_FREE_FREE_HZ: [f64; 8] = [
    104.188326,
    400.282792,
    768.237052,
    1117.597697,
    2612.086150,
    3321.834670,
    3950.036084,
    7133.019278,
];

/// 52 elements, 19 disks, 2 AMBs with sensors, horizontal; the mass equals ROSS's to 1e-12
/// relative (the same geometric integrals of the same data).
#[test]
fn ufu_rig_is_read_as_ross_builds_it() {
    let spec = load(FILE).unwrap();
    assert_eq!(spec.sections.len(), 52);
    assert_eq!(spec.disks.len(), 19);
    assert_eq!((spec.ambs.len(), spec.sensors.len()), (2, 2));
    assert_eq!(spec.orientation, Orientation::Horizontal);
    let model = crate::common::model(&spec);
    let mass = model.mass_properties().mass_kg;
    assert!(
        (mass / ROSS_MASS - 1.0).abs() < 1e-12,
        "mass {mass} kg vs ROSS {ROSS_MASS}"
    );
    // k_i = μ0 N² A i0 cos α / g0² = 111.5 N/A and k_s = k_i i0/g0 = 258 kN/m: ROSS's formula,
    // with twice ROSS's N² A (ROSS 3.1.0: k_i = 55.73 N/A, k_s = −129.0 kN/m; the file's header).
    let amb = &spec.ambs[0];
    assert!(
        (amb.current_gain - 111.47).abs() < 0.01,
        "k_i = {}",
        amb.current_gain
    );
    assert!((amb.negative_stiffness / 258.0e3 - 1.0).abs() < 1e-3);
}

/// Free-free lateral natural frequencies against ROSS: both are Timoshenko beams with rotary
/// inertia on the same 52 elements with the same rigid disks, and the first eight agree to the
/// 1e-6 Hz the reference was printed with (measured 2e-9 relative at worst); tolerance 1e-8
/// relative (the printing's 5e-9 at 104 Hz, doubled).
#[test]
fn ufu_rig_free_free_modes_match_ross() {
    let spec = load(FILE).unwrap();
    let pm = PlaneModes::new(&crate::common::model(&spec)).unwrap();
    assert_eq!(pm.rigid, 2);
    for (k, ross) in ROSS_FREE_FREE_HZ.iter().enumerate() {
        let ours = pm.omega[2 + k] / (2.0 * PI);
        assert!(
            (ours / ross - 1.0).abs() < 1e-8,
            "mode {k}: {ours} Hz vs ROSS {ross} Hz ({:e})",
            ours / ross - 1.0
        );
    }
}

fn first_order(s: c64, zero: f64, pole: f64) -> c64 {
    (s + zero) / (s + pole)
}

fn biquad(s: c64, n: [f64; 2], d: [f64; 2]) -> c64 {
    (s * s + s * n[0] + n[1]) / (s * s + s * d[0] + d[1])
}

/// The expanded controllers of the file equal ROSS's factored c_13 and c_24 (PI, two lead-lags,
/// two biquads, in A/m) to 1e-12 relative from 1 Hz to 5 kHz, both as the parsed polynomials
/// and through the "transfer" realisation (7 states each).
#[test]
fn ufu_rig_controllers_equal_ross_factored_forms() {
    let spec = load(FILE).unwrap();
    let w = |hz: f64| 2.0 * PI * hz;
    let c13 = |s: c64| {
        first_order(s, 46.0, 0.0)
            * 1e6
            * 0.0062
            * 0.4
            * (400.0 / 77.0)
            * first_order(s, w(77.0), w(400.0))
            * (409.0 / 124.0)
            * first_order(s, w(124.0), w(409.0))
            * biquad(
                s,
                [371.964570185032, 5404595.37003653],
                [1301.87599564761, 3095107.94018162],
            )
            * biquad(
                s,
                [282.743338823081, 22206609.9024511],
                [1337.06183336782, 17458343.225087],
            )
    };
    let c24 = |s: c64| {
        first_order(s, 35.0, 0.0)
            * 1e6
            * 0.0046
            * 2.0
            * (75.0 / 25.0)
            * first_order(s, w(25.0), w(75.0))
            * (1690.0 / 260.0)
            * first_order(s, w(260.0), w(1690.0))
            * biquad(
                s,
                [1468.38040628787, 3206634.46991393],
                [931.168062524015, 3206634.46991393],
            )
            * biquad(
                s,
                [1357.16802635079, 6316546.81669719],
                [1240.30077963725, 8720782.44880256],
            )
    };
    let factored: [(&str, &dyn Fn(c64) -> c64); 2] = [("AMB1", &c13), ("AMB2", &c24)];
    for (amb, exact) in factored {
        let law = spec.controller.radial.for_amb(amb).law;
        let ControllerLaw::Transfer {
            numerator,
            denominator,
            gain,
        } = &law
        else {
            panic!("{amb}: {law:?}");
        };
        let ctl = Controller::new(&law, &spec.controller.pid, 0.0).unwrap();
        let sys = ctl.state_space(amb).unwrap();
        assert_eq!(sys.nstates(), 7);
        for k in 0..=40 {
            let s = c64::new(0.0, w(10f64.powf(k as f64 * 3.7 / 40.0)));
            let e = exact(s);
            let p = polynomial(numerator, s) / polynomial(denominator, s) * *gain;
            let r = sys.evaluate(s).unwrap()[(0, 0)];
            assert!(
                (p - e).norm() / e.norm() < 1e-12,
                "{amb} at {s}: {p} vs {e}"
            );
            assert!(
                (r - e).norm() / e.norm() < 1e-12,
                "{amb} realised at {s}: {r} vs {e}"
            );
        }
    }
}

/// The rig's loop with its own controllers (c_13 on AMB1 x and y, c_24 on AMB2), a 2 kHz
/// amplifier and a 10 kHz sensor, on the EROM AMB plant at 50 Hz spin (4 axes, gyroscopically
/// coupled): closed-loop stable, and each axis' sensitivity `S_kk` from `(I + L)⁻¹` equals an
/// independent state-space closed loop (`StateSpace::feedback` of the block-diagonal controller
/// and the analog plant, `S = I − G K (I + G K)⁻¹`) over 1 Hz-2 kHz to 1e-8 of `1 + |G T|`
/// (two exact routes; where `|S|` dips near a mode the second one cancels `1 − G T`, so the
/// error is measured against the size of the terms, not of `S`).
#[test]
fn ufu_rig_mimo_sensitivity_equals_state_space_closed_loop() {
    use ambrotor::control::{analog_plant, block_diagonal, AxisChain, SignalChain};
    use faer::Mat;
    let spec = ross_rig();
    let model = crate::common::model(&spec);
    let lin = LinearErom::new(&Erom::identify(&spec, &model).unwrap());
    let full = rotor_plant(&lin, &spec, 2.0 * PI * 50.0, PlantKind::Amb).unwrap();
    let plant = full
        .subsystem(
            &["i_AMB1_x", "i_AMB1_y", "i_AMB2_x", "i_AMB2_y"],
            &["S1_x", "S1_y", "S2_x", "S2_y"],
        )
        .unwrap();
    let axes = [("AMB1", "x"), ("AMB1", "y"), ("AMB2", "x"), ("AMB2", "y")];
    let controllers: Vec<_> = axes
        .iter()
        .map(|(amb, d)| {
            let law = spec.controller.radial.for_amb(amb).law;
            Controller::new(&law, &spec.controller.pid, 0.0)
                .unwrap()
                .state_space(&format!("{amb}_{d}"))
                .unwrap()
        })
        .collect();
    let axis = AxisChain {
        amplifier_bandwidth_hz: Some(2000.0),
        sensor_bandwidth_hz: Some(10000.0),
        ..AxisChain::default()
    };
    let chains = SignalChain::analog_loop(vec![axis; 4]);
    let lt = LoopTransfer::per_axis(&plant, &controllers, &chains).unwrap();
    let g = analog_plant(&plant, &chains, false).unwrap();
    let k = block_diagonal(&controllers).unwrap();
    // e = y + d, i = −K e: the closed loop from d to e is G-fed-back K with unit feed-through.
    // T = K (I + G K)⁻¹: from the excitation d to −i.
    let closed_e = k.feedback(&g, -1.0).unwrap();
    assert!(
        closed_e.is_stable().unwrap(),
        "the rig's own controllers levitate it"
    );
    let hz: Vec<f64> = (0..80).map(|i| 10f64.powf(3.3 * i as f64 / 79.0)).collect();
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    let t = closed_e.freqresp(&w).unwrap();
    let gr = g.freqresp(&w).unwrap();
    for axis in 0..4 {
        let s = lt.axis_sensitivity(axis, &w).unwrap();
        for (i, f) in hz.iter().enumerate() {
            // e = d − G K (I + G K)⁻¹ d  ⇒  S = I − G · [K (I + G K)⁻¹] = I − G T.
            let gt: Mat<c64> = &gr.data[i] * &t.data[i];
            let want = c64::new(1.0, 0.0) - gt[(axis, axis)];
            assert!(
                (s[i] - want).norm() < 1e-8 * (1.0 + gt[(axis, axis)].norm()),
                "axis {axis} at {f} Hz: {} vs {want}",
                s[i]
            );
        }
    }
}

// Closed-loop sensitivity against ROSS (reference: `tests/suite/reference/ufu_sensitivity_ross.py`,
// ROSS 3.1.0, python-control 0.10.2, numpy 2): ROSS's own M, K, G of the rig (shaft damping
// removed, as for the free-free modes), the AMB force `f = k_i i + k_f x` on the x and y DOF of
// nodes 12 and 43, collocated sensors, `i = −C(s) e`, `e = y + d`, every loop closed, and
// `S_kk = [(I + P K_c)⁻¹]_kk` by numpy (`P = k_i Bᵀ (K − k_f B Bᵀ − ω² M + jω Ω G)⁻¹ B`)
// on the rigid modes plus the first two elastic modes per plane of ROSS's free-free model
// ("modal2", what the default EROM retains). The break point is ROSS's (its
// `apply_sensitivity_disturbance` adds the chirp to the sensor signal before the controller and
// divides the disturbed signal by it) and ISO 14839-3's, which ambrotor uses; ROSS's 45° sensor
// frame leaves `S_kk` unchanged (the script checks it: 4e-12).

/// The spot frequencies of the reference, Hz.
const SPOT_HZ: [f64; 7] = [10.0, 50.0, 100.0, 206.5, 300.0, 607.4, 1000.0];

/// `(spin Hz, |S| of AMB1_x, |S| of AMB2_x at SPOT_HZ)` for the file's own parameters
/// (k_i = 111.47 N/A, k_s = 258.0 kN/m destabilising, its c_13 and c_24), "modal2".
const FILE_MODAL2: [(f64, [f64; 7], [f64; 7]); 2] = [
    (
        0.0,
        [
            0.491723007967,
            1.490198592933,
            1.252759444948,
            1.699952640904,
            1.121616042836,
            1.143741656597,
            1.019701385693,
        ],
        [
            0.410810393191,
            0.478145321924,
            0.089160279254,
            0.908990567335,
            1.084344695337,
            1.252749309899,
            1.134427317236,
        ],
    ),
    (
        100.0,
        [
            0.491733830537,
            1.490328408779,
            1.250917249674,
            1.699615098769,
            1.117996304384,
            1.145647651122,
            1.019730707436,
        ],
        [
            0.410820407599,
            0.478243446139,
            0.092457270845,
            0.909044085113,
            1.084426311032,
            1.252855077788,
            1.134443469070,
        ],
    ),
];

/// The same for ROSS's own AMB parameters as its time simulation uses them (k_i = 55.7335 N/A,
/// ROSS's c_13 and c_24 with their 0.0062² and 0.0046², and `F = k_i u + k_s x` with ROSS's
/// k_s = −129.0 kN/m, a restoring spring), "modal2".
const ROSS_MODAL2: [(f64, [f64; 7], [f64; 7]); 2] = [
    (
        0.0,
        [
            0.982431910643,
            1.015631219637,
            1.002197023474,
            1.001497977056,
            1.000346877610,
            1.000396535466,
            1.000061565582,
        ],
        [
            0.983260968621,
            1.025719692799,
            0.994117884737,
            1.001252228573,
            1.000873894399,
            1.000610910977,
            1.000291131765,
        ],
    ),
    (
        100.0,
        [
            0.982428842562,
            1.015767377389,
            1.002163537613,
            1.001497477100,
            1.000336888418,
            1.000400963321,
            1.000061659807,
        ],
        [
            0.983258110728,
            1.025995325575,
            0.993761378294,
            1.001251965852,
            1.000873535497,
            1.000611255329,
            1.000291165848,
        ],
    ),
];

/// Peak `|S|` at rest and its frequency (Hz) for AMB1_x and AMB2_x, file parameters, "modal2"
/// (1500-point grid 1 Hz-2 kHz, refined by scipy's bounded search).
const FILE_MODAL2_PEAKS: [(f64, f64); 2] = [
    (1.699952643964318, 206.49514100232787),
    (1.2527507865820475, 606.9302278057405),
];

/// `|S_kk|` of the four axes (AMB1 x, y, AMB2 x, y) of ambrotor's PID loop as `design` builds
/// it (the `Designer`'s axis loops, the EROM AMB plant at `speed_hz`, `LoopTransfer`) at `hz`.
fn ambrotor_sensitivity(spec: &RotorSpec, speed_hz: f64, hz: &[f64]) -> Vec<Vec<f64>> {
    let model = crate::common::model(spec);
    let erom = Erom::identify(spec, &model).unwrap();
    let d = Designer::new(spec, &erom, &spec.controller.design).unwrap();
    let names: Vec<String> = d.axes.iter().map(|a| a.name.clone()).collect();
    assert_eq!(names, ["AMB1_x", "AMB1_y", "AMB2_x", "AMB2_y"]);
    let lin = LinearErom::new(&erom);
    let plant = rotor_plant(&lin, spec, 2.0 * PI * speed_hz, PlantKind::Amb)
        .unwrap()
        .subsystem(
            &["i_AMB1_x", "i_AMB1_y", "i_AMB2_x", "i_AMB2_y"],
            &["S1_x", "S1_y", "S2_x", "S2_y"],
        )
        .unwrap();
    let ctl: Vec<_> = d.loops.iter().map(|l| l.controller().unwrap()).collect();
    let lt = LoopTransfer::per_axis(&plant, &ctl, &d.chain).unwrap();
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    (0..4)
        .map(|k| {
            lt.axis_sensitivity(k, &w)
                .unwrap()
                .iter()
                .map(|s| s.norm())
                .collect()
        })
        .collect()
}

/// Largest `| |S|_ours − |S|_ref |` over the spot frequencies, both speeds, all four axes (y
/// against the x reference: the rig is axisymmetric and both axes of an AMB share a controller).
fn worst_error(spec: &RotorSpec, reference: &[(f64, [f64; 7], [f64; 7])]) -> f64 {
    let mut worst = 0.0f64;
    for (speed, amb1, amb2) in reference {
        let ours = ambrotor_sensitivity(spec, *speed, &SPOT_HZ);
        for (k, want) in [amb1, amb1, amb2, amb2].iter().enumerate() {
            for (o, r) in ours[k].iter().zip(want.iter()) {
                worst = worst.max((o - r).abs());
            }
        }
    }
    worst
}

/// Tolerance on `|S|`: the structures agree to 2e-9 in frequency (free-free test) and the
/// reference is printed to 1e-12; measured 1.9e-11 for the file's parameters and 2.2e-12 for
/// ROSS's. 1e-9 leaves room for the platform's round-off and still fails on a 1e-6 relative
/// change of one controller coefficient (asserted below: it moves |S| by 1.3e-7).
const SENSITIVITY_TOL: f64 = 1e-9;

/// The UFU rig's closed-loop sensitivity, at rest and at 100 Hz spin, equals the reference
/// computed from ROSS's model with the file's AMB parameters; and the test notices a change of
/// one controller coefficient.
#[test]
fn ufu_rig_sensitivity_matches_ross_model() {
    let spec = ross_rig();
    let err = worst_error(&spec, &FILE_MODAL2);
    assert!(
        err < SENSITIVITY_TOL,
        "|S| differs from the reference by {err:e}"
    );
    // One coefficient of c_13 changed by 1e-6 relative: the comparison must see it.
    let mut bent = spec.clone();
    let amb1 = bent
        .controller
        .radial
        .overrides
        .iter_mut()
        .find(|o| o.amb == "AMB1")
        .unwrap();
    let ControllerLaw::Transfer { numerator, .. } = &mut amb1.law else {
        panic!("AMB1 law {:?}", amb1.law);
    };
    numerator[1] *= 1.0 + 1e-6;
    let bent_err = worst_error(&bent, &FILE_MODAL2);
    assert!(
        bent_err > 10.0 * SENSITIVITY_TOL,
        "a 1e-6 change of c_13 moves |S| by only {bent_err:e}"
    );
}

/// With ROSS's own AMB parameters and its time simulation's sign of `k_s` (a restoring
/// −129 kN/m: `F = k_i u + k_s x`, `k_s < 0`), ambrotor's loop gives ROSS's sensitivity.
#[test]
fn ufu_rig_sensitivity_with_ross_parameters() {
    let mut spec = ross_rig();
    for amb in &mut spec.ambs {
        amb.current_gain = 55.733523704962195;
        amb.negative_stiffness = -129012.78635407916;
        amb.circuit = None;
    }
    for o in &mut spec.controller.radial.overrides {
        let ControllerLaw::Transfer { gain, .. } = &mut o.law else {
            panic!("{} law {:?}", o.amb, o.law);
        };
        *gain *= if o.amb == "AMB1" { 0.0062 } else { 0.0046 };
    }
    let err = worst_error(&spec, &ROSS_MODAL2);
    assert!(
        err < SENSITIVITY_TOL,
        "|S| differs from the reference by {err:e}"
    );
}

/// `design`'s own PID verdict at rest (the values `ambrotor design --json` reports as
/// `sensitivity_peaks_pid` and `sensitivity_peak_hz_pid` when the worst speed is rest): the
/// reference's peak to 1e-10 (both refined, ambrotor by golden section, the script by scipy's
/// bounded search; measured 2e-12) and its frequency to 1e-6 relative (measured 1e-7: the top
/// of the peak is flat, |S| changes by 1e-12 over 2e-5 Hz there, so neither search locates it
/// better).
#[test]
fn ufu_rig_design_sensitivity_peaks_match_ross_model() {
    let spec = ross_rig();
    let model = crate::common::model(&spec);
    let d = design(&spec, &model, &[0.0, 100.0]).unwrap();
    assert!(d.synthesis.critical_speeds_hz.iter().all(|&s| s > 100.0));
    for (k, (peak, hz)) in [(0, FILE_MODAL2_PEAKS[0]), (2, FILE_MODAL2_PEAKS[1])] {
        let v = d.analyses.acceptance.pid.axes[k].as_ref().unwrap();
        assert_eq!(v.speed_hz, 0.0);
        let st = &v.stability;
        assert!(
            (st.sensitivity_peak - peak).abs() < 1e-10,
            "axis {k}: peak {} vs {peak}",
            st.sensitivity_peak
        );
        assert!(
            (st.sensitivity_peak_hz / hz - 1.0).abs() < 1e-6,
            "axis {k}: at {} Hz vs {hz} Hz",
            st.sensitivity_peak_hz
        );
    }
}

/// `(spin Hz, |S| of AMB1_x, |S| of AMB2_x at SPOT_HZ)`, file parameters, rigid modes plus the
/// first four elastic modes per plane of ROSS's free-free model ("modal4").
const FILE_MODAL4: [(f64, [f64; 7], [f64; 7]); 2] = [
    (
        0.0,
        [
            0.491725532904,
            1.493254106010,
            1.255199518895,
            1.662081078327,
            1.103588698118,
            1.073886964010,
            1.029323234684,
        ],
        [
            0.410811192279,
            0.478511263002,
            0.089877342922,
            0.913661042168,
            1.090411215374,
            1.214937667546,
            1.060177398250,
        ],
    ),
    (
        100.0,
        [
            0.491739991915,
            1.493542515208,
            1.253326553023,
            1.661990097570,
            1.100838836234,
            1.074672066202,
            1.028987763201,
        ],
        [
            0.410824325063,
            0.478651632205,
            0.093162683994,
            0.913803383367,
            1.090511373421,
            1.214866729785,
            1.042822432976,
        ],
    ),
];

/// The same on ROSS's full FE model (212 lateral DOF, no truncation).
const FILE_FULL: [(f64, [f64; 7], [f64; 7]); 2] = [
    (
        0.0,
        [
            0.491725754477,
            1.493518070922,
            1.255541545072,
            1.658832509508,
            1.102154025879,
            1.071405932857,
            1.028245106888,
        ],
        [
            0.410811291600,
            0.478554504970,
            0.089925245496,
            0.914356047518,
            1.091200885080,
            1.211727817447,
            1.054922386486,
        ],
    ),
    (
        100.0,
        [
            0.491740247364,
            1.493807577418,
            1.253674602325,
            1.658736533535,
            1.099374503441,
            1.072115838582,
            1.027930453264,
        ],
        [
            0.410824454018,
            0.478695243475,
            0.093207790190,
            0.914496901654,
            1.091297064722,
            1.211653543741,
            1.037603893075,
        ],
    ),
];

/// The default EROM (2 elastic modes per plane) is a modal truncation: against ROSS's full FE
/// model its `|S|` is off by up to 0.08 (AMB2 at 1 kHz, where the truncated 768 Hz and 1118 Hz
/// modes act). With 4 modes per plane (14 stations: the shaft ends, the AMBs and the disks'
/// neighbourhood, reference body mass positive, constraint residual 2e-15) ambrotor equals the
/// "modal4" reference to the same 1e-9 (measured 1.9e-11) and the full model to 6e-3 (the
/// modes above 1.2 kHz; measured 5.3e-3, AMB2 at 1 kHz).
#[test]
fn ufu_rig_sensitivity_converges_to_ross_full_model() {
    let two = ross_rig();
    assert!(worst_error(&two, &FILE_FULL) > 0.05);
    let mut four = two.clone();
    four.erom.modes = 4;
    four.erom.stations = Some(vec![
        0.0, 0.072, 0.153, 0.1905, 0.2379, 0.2853, 0.3243, 0.364, 0.4147, 0.463, 0.5113, 0.5669,
        0.6141, 0.6461,
    ]);
    four.erom.names = None;
    let err4 = worst_error(&four, &FILE_MODAL4);
    assert!(
        err4 < SENSITIVITY_TOL,
        "4-mode EROM vs modal4 reference: {err4:e}"
    );
    let full = worst_error(&four, &FILE_FULL);
    assert!(full < 6e-3, "4-mode EROM vs full FE: {full:e}");
}

/// PID + LQG on the UFU rig as ROSS models it (analog, ideal chain; its own PI / lead-lag /
/// biquad controllers, PID + LQ on top): with
/// the filter's degree of stability (`closedloop::lqg`, α = the lowest closed-loop rigid mode's
/// ω here) the recovery search meets the targets at the three critical speeds: every elastic
/// peak cut by ≥ 10 dB (measured 12.7-34.4 dB) and the rigid band changed by ≤ 3 dB (measured
/// +0.4 to +0.8 dB). Without α no recovery current met them (smallest cut −1.1 dB, rigid band
/// +4.7 dB) and the filter modes crossing 1× near 89-90 Hz had ζ 0.003; now the least damped
/// PID + LQG crossing has ζ 0.079 (asserted ≥ 0.05).
#[test]
fn ufu_rig_lqg_meets_the_targets_with_a_well_damped_filter() {
    let spec = ross_rig();
    let model = crate::common::model(&spec);
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let d = design(&spec, &model, &speeds).unwrap();
    assert!(d.synthesis.recovery.met, "{:?}", d.synthesis.recovery.unmet);
    assert!(d.synthesis.recovery.estimator.min_decay_per_s > 0.0);
    for f in &d.synthesis.recovery.figures {
        assert!(f.reduction_db.iter().all(|r| *r >= 10.0), "{f:?}");
        assert!(f.rigid_band_change_db.abs() <= 3.0, "{f:?}");
    }
    let lqg = &d.analyses.acceptance.closed_loop_critical_speeds[2];
    assert!(!lqg.is_empty());
    for c in lqg {
        assert!(c.damping_ratio >= 0.05, "{c:?}");
    }
}
