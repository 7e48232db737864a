//! The control design of the example rotor: the numbers the paper's method must give.

use ambrotor::closedloop::design;
use ambrotor::fe::FeModel;

/// PID tuned to the 35 / 85 Hz rigid modes (Newton to 1e-9 in log frequency: 1e-6 here), PID
/// alone stable over 0-400 Hz, PID+LQ stable and every elastic resonance at each critical speed
/// cut by at least 10 dB while the rigid-mode band changes by under 3 dB, Riccati residual below
/// 1e-10, sensitivity in ISO zone A or B with LQ.
#[test]
fn example_rotor_design() {
    let spec = crate::common::paper_example();
    let model = FeModel::new(&spec);
    let speeds: Vec<f64> = (0..=20).map(|i| 20.0 * i as f64).collect();
    let d = design(&spec, &model, &speeds).unwrap();
    assert!(d.synthesis.gains_tuned);
    assert_eq!(d.analyses.rigid_modes_hz.len(), 2);
    assert!(
        (d.analyses.rigid_modes_hz[0] / 35.0 - 1.0).abs() < 1e-6,
        "{:?}",
        d.analyses.rigid_modes_hz
    );
    assert!(
        (d.analyses.rigid_modes_hz[1] / 85.0 - 1.0).abs() < 1e-6,
        "{:?}",
        d.analyses.rigid_modes_hz
    );
    assert_eq!(
        d.synthesis.critical_speeds_hz.len(),
        3,
        "{:?}",
        d.synthesis.critical_speeds_hz
    );
    let unstable = |p: &[ambrotor::closedloop::SpeedPoint]| {
        p.iter()
            .filter(|s| !s.stable)
            .map(|s| s.speed_hz)
            .collect::<Vec<_>>()
    };
    assert!(
        unstable(&d.analyses.campbell_pid).is_empty(),
        "PID unstable at {:?}",
        unstable(&d.analyses.campbell_pid)
    );
    assert!(
        unstable(&d.analyses.campbell_lq).is_empty(),
        "PID+LQ unstable at {:?}",
        unstable(&d.analyses.campbell_lq)
    );
    assert!(
        unstable(&d.analyses.campbell_lqg).is_empty(),
        "PID+LQG unstable at {:?}",
        unstable(&d.analyses.campbell_lqg)
    );
    assert!(d.synthesis.weight.met);
    for r in &d.analyses.reductions {
        assert!(r.reduction_db >= 10.0, "{r:?}");
    }
    assert!(
        d.synthesis.lq.residual < 1e-10,
        "{}",
        d.synthesis.lq.residual
    );
    // Fig. 4-5: eq. 27 has no integral (the example sets none), so nothing peaks at a few Hz;
    // the responses at 0 and 30 Hz peak at the conical rigid mode (85 Hz, within 5 %; measured
    // 83.1 and 82.5 Hz). The parallel mode (35 Hz) is damped by the lead-lag's 44° of phase
    // lead and shows no peak of its own (measured).
    assert_eq!(spec.controller.pid.integral_time, None);
    for r in d
        .analyses
        .responses
        .iter()
        .filter(|r| r.speed_hz == 0.0 || r.speed_hz == 30.0)
    {
        let (f, p) = (&r.frequency_hz, &r.pid);
        let peaks: Vec<f64> = (1..p.len() - 1)
            .filter(|&i| p[i] > p[i - 1] && p[i] > p[i + 1])
            .map(|i| f[i])
            .collect();
        assert!(
            peaks.iter().any(|v| (v / 85.0 - 1.0).abs() < 0.05),
            "{} Hz: peaks {peaks:?}",
            r.speed_hz
        );
        assert!(
            peaks.iter().all(|v| *v > 20.0),
            "{} Hz: peaks {peaks:?}",
            r.speed_hz
        );
    }
    // The LQ does not degrade the rigid modes: their response over the rigid-mode band rises
    // by under 3 dB (measured: it falls, by 0.3, 1.4 and 4.1 dB) and falls by under 10 dB.
    assert_eq!(d.analyses.rigid_change_db.len(), 3);
    for (s, c) in &d.analyses.rigid_change_db {
        assert!(
            *c < 3.0 && *c > -10.0,
            "rigid band changes by {c} dB at {s} Hz"
        );
    }
    assert!(
        d.analyses.zones().iter().all(|z| *z == 'A' || *z == 'B'),
        "{:?} {:?}",
        d.analyses.zones(),
        d.analyses.sensitivity_lq
    );
}
