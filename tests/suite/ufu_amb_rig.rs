//! The second example, the UFU AMB test rig (`examples/ufu_amb_rig.toml`), against ROSS.
//!
//! Reference values: ROSS 3.1.0 (`pip install ross-rotordynamics==3.1.0`, Python 3.13), script
//! `tests/suite/reference/ufu_free_free_ross.py`: ROSS's own
//! `rotor_example_amb_complex_controllers(ambs=False)` rebuilt without the shaft's proportional
//! damping; mass `rotor.m`; natural frequencies from `scipy.linalg.eigh(rotor.K(0), rotor.M(0))`
//! (undamped, at rest), lateral modes picked by eigenvector share (> 99 % in x, y and the tilts),
//! each a degenerate x/y pair of which one is listed. The example file itself is written by
//! `tests/suite/reference/ufu_amb_rig_toml.py` from the facts of ROSS's `amb_models.py`.

use ambrotor::closedloop::design;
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
pub(crate) fn ross_rig() -> RotorSpec {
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
