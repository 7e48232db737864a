//! The UFU AMB test rig's closed-loop sensitivity against ROSS (`examples/ufu_amb_rig.toml`; the
//! rig read as ROSS builds it, [`super::ufu_amb_rig::ross_rig`]).

use super::ufu_amb_rig::ross_rig;
use ambrotor::closedloop::{design, Designer};
use ambrotor::control::LoopTransfer;
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::input::{ControllerLaw, RotorSpec};
use ambrotor::plant::{rotor_plant, PlantKind};
use std::f64::consts::PI;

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
