//! Fig. 4-5 of the paper: the rotor on the equivalent springs of its AMBs peaks where
//! the paper's Fig. 4-5 do, and the closed loop with the paper's lead-lag cannot (its damping).

use ambrotor::closedloop::analysis::{log_grid, ClosedLoopMode};
use ambrotor::closedloop::design;
use ambrotor::closedloop::equivalent::{peaks_hz, EquivalentBearings};
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::fe::{dof, Dof, FeModel};
use ambrotor::input::RotorSpec;
use std::f64::consts::PI;

fn example() -> (RotorSpec, FeModel, LinearErom) {
    let spec = ambrotor::input::load(std::path::Path::new("examples/seed_rotor.toml")).unwrap();
    let model = FeModel::new(&spec);
    let erom = Erom::identify_checked(&spec, &model).unwrap();
    let lin = LinearErom::new(&erom);
    (spec, model, lin)
}

const SENSORS_Z: [f64; 2] = [0.6, 0.16749];

fn modes(pairs: [(f64, f64); 2]) -> Vec<ClosedLoopMode> {
    pairs
        .iter()
        .map(|&(f, z)| ClosedLoopMode {
            frequency_hz: f,
            damping_ratio: z,
        })
        .collect()
}

/// The fit reproduces the poles it is given (an identity: Newton's residual, 1e-10 relative),
/// and the springs model with the loop's rigid frequencies and 1 % damping peaks within 1 % of
/// Fig. 4's 35 and 85 Hz at rest; at 30 Hz spin every peak splits in two (Fig. 5: "the
/// gyroscopic effect act to split the natural frequency of each mode into two"), the pair
/// around each rest peak.
#[test]
fn springs_model_peaks_where_fig4_does() {
    let (spec, _, lin) = example();
    let rigid = modes([(35.0, 0.01), (85.0, 0.01)]);
    let b = EquivalentBearings::fit(&lin, &spec, &SENSORS_Z, &rigid).unwrap();
    let m = b.modes(&lin, &spec, 0.0).unwrap();
    for (got, want) in m.iter().zip(&rigid) {
        assert!((got.frequency_hz / want.frequency_hz - 1.0).abs() < 1e-10);
        assert!((got.damping_ratio / want.damping_ratio - 1.0).abs() < 1e-8);
    }
    let hz = log_grid(1.0, 1000.0, 4000);
    let rest = peaks_hz(
        &hz,
        &b.response(&lin, &spec, 0.0, 0.5582, 0.6, &hz).unwrap(),
    );
    assert_eq!(rest.len(), 4, "{rest:?}");
    for (p, paper) in rest.iter().zip([35.0, 85.0]) {
        assert!((p / paper - 1.0).abs() < 0.01, "{p} vs {paper}");
    }
    // The elastic peaks: the 2nd within 2 % of the paper's 390 Hz; the 1st is the free-free
    // 158.8 Hz mode stiffened by the supports (paper: "around 160 Hz").
    assert!((rest[3] / 390.0 - 1.0).abs() < 0.02, "{rest:?}");
    assert!(rest[2] > 158.8 && rest[2] < 200.0, "{rest:?}");
    let spin = peaks_hz(
        &hz,
        &b.response(&lin, &spec, 30.0, 0.5582, 0.6, &hz).unwrap(),
    );
    assert_eq!(spin.len(), 8, "{spin:?}");
    for (k, p) in rest.iter().enumerate() {
        let (lo, hi) = (spin[2 * k], spin[2 * k + 1]);
        assert!(lo < *p && *p < hi, "mode {k}: {lo} < {p} < {hi}");
    }
}

/// Independent check of the springs model: with collocated springs (each reacting at its own
/// AMB station) it is the EROM on `[[bearing]]` supports, so its receptance equals the full FE
/// model's with those bearings (`FeModel::receptance`, band LU of the FE dynamic stiffness) to
/// the EROM's truncation and its 1 % modal damping (the FE shaft has none): measured 5e-6 at
/// 5 Hz, growing as the rigid and first elastic resonances are approached, 7e-3 at 90 Hz; so 1 %
/// from 5 to 90 Hz (above, the antiresonance near 125 Hz makes relative errors meaningless).
#[test]
fn collocated_springs_equal_fe_bearings() {
    let (spec, _, lin) = example();
    let amb_z: Vec<f64> = spec.ambs.iter().map(|a| a.z).collect();
    let b =
        EquivalentBearings::fit(&lin, &spec, &amb_z, &modes([(35.0, 0.2), (85.0, 0.2)])).unwrap();
    let mut with = spec.clone();
    for (j, a) in spec.ambs.iter().enumerate() {
        let (k, c) = (b.stiffness_n_m[j], b.damping_n_s_m[j]);
        with.bearings.push(ambrotor::input::Bearing {
            name: format!("eq_{}", a.name),
            z: a.z,
            k: [[k, 0.0], [0.0, k]],
            c: [[c, 0.0], [0.0, c]],
        });
    }
    let fe = FeModel::new(&with);
    let node = |z: f64| fe.mesh.node_at(z).unwrap();
    let hz = log_grid(5.0, 90.0, 60);
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    let h_fe = fe
        .receptance(0.0, dof(node(0.5582), Dof::X), dof(node(0.6), Dof::X), &w)
        .unwrap();
    let h = b.response(&lin, &spec, 0.0, 0.5582, 0.6, &hz).unwrap();
    for (i, f) in hz.iter().enumerate() {
        let fe_v = h_fe.values[i].norm();
        assert!(
            (h[i] / fe_v - 1.0).abs() < 0.01,
            "{f} Hz: EROM springs {} vs FE bearings {fe_v}",
            h[i]
        );
    }
}

/// Why the closed loop shows no 35 Hz peak: its damping. The paper's lead-lag
/// damps the parallel mode to ζ ≈ 0.36 (measured on the design). Supports with the loop's rigid
/// frequencies peak near 35 Hz only for ζ ≤ 0.15 (the conical mode at its loop value 0.115),
/// and not from 0.2 up; and the closed loop itself has no local maximum from 20 to 60 Hz, its
/// response there staying under its static compliance at 1 Hz.
#[test]
fn no_35_hz_peak_is_the_loops_damping() {
    let (spec, model, lin) = example();
    let hz = log_grid(1.0, 1000.0, 4000);
    let near_35 = |zp: f64| {
        let b =
            EquivalentBearings::fit(&lin, &spec, &SENSORS_Z, &modes([(35.0, zp), (85.0, 0.115)]))
                .unwrap();
        let h = b.response(&lin, &spec, 0.0, 0.5582, 0.6, &hz).unwrap();
        peaks_hz(&hz, &h).iter().any(|p| (28.0..40.0).contains(p))
    };
    for zp in [0.05, 0.1, 0.15] {
        assert!(near_35(zp), "ζ {zp}: a peak near 35 Hz expected");
    }
    for zp in [0.2, 0.3, 0.3642] {
        assert!(!near_35(zp), "ζ {zp}: no peak near 35 Hz expected");
    }
    let d = design(&spec, &model, &[0.0, 30.0]).unwrap();
    let rest = &d.analyses.campbell_pid[0].modes;
    let parallel = rest
        .iter()
        .find(|m| (m.frequency_hz - 35.0).abs() < 0.5)
        .unwrap();
    assert!(parallel.damping_ratio > 0.3, "{parallel:?}");
    let r = d
        .analyses
        .responses
        .iter()
        .find(|r| r.speed_hz == 0.0)
        .unwrap();
    let band: Vec<usize> = (0..r.frequency_hz.len())
        .filter(|&i| (20.0..60.0).contains(&r.frequency_hz[i]))
        .collect();
    let inner = &band[1..band.len() - 1];
    assert!(inner
        .iter()
        .all(|&i| !(r.pid[i] > r.pid[i - 1] && r.pid[i] >= r.pid[i + 1])));
    assert!(band.iter().all(|&i| r.pid[i] < r.pid[0]));
}
