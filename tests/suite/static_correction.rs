//! The residual flexibility of truncated plane modes (`modal/static_correction.rs`) against the
//! identity it is built on, and the truncated whole-rotor plant that carries it
//! (`closedloop/modal_plant.rs`) against the plant with every mode kept, on the UFU rig (106
//! plane DOF, a free rotor: every mode from the dense solve).

use ambrotor::closedloop::modal_plant::ModalRotor;
use ambrotor::fe::FeModel;
use ambrotor::modal::PlaneModes;
use faer::{c64, Mat};

/// The elastic compliance of `modes` (rigid ones skipped) between the stations `rows` and the
/// load stations `cols`: `Σ_r φ_r(a) φ_r(b) / ω_r²`.
fn compliance(model: &FeModel, modes: &PlaneModes, rows: &[f64], cols: &[f64]) -> Mat<f64> {
    let at = |z: f64, r: usize| -> f64 {
        let w = model.mesh.translation_weights(z).unwrap();
        w.iter().map(|&(i, c)| c * modes.shapes[(i, r)]).sum()
    };
    Mat::from_fn(rows.len(), cols.len(), |a, b| {
        (modes.rigid..modes.omega.len())
            .map(|r| at(rows[a], r) * at(cols[b], r) / (modes.omega[r] * modes.omega[r]))
            .sum()
    })
}

/// 10 and 26 of the 106 plane modes kept: the residual flexibility between the AMB and sensor
/// stations (rows) and the AMBs (loads) equals the static compliance of the modes left out,
/// `Σ_{r > m} φ_r(a) φ_r(b) / ω_r²` over the dense solve's modes, to 1e-8 of the whole elastic
/// compliance's largest entry (the shifted solve's refinement leaves `(σ/ω_{m+1}²)⁴ ≤ 1e-8` of
/// it, the dense solve's round-off about 1e-12), where the kept modes alone fall short by more
/// than 1e-5 of it (so the identity is not met by a residual of zero). Every mode kept: no
/// residual.
#[test]
fn residual_flexibility_is_the_static_compliance_of_the_modes_left_out() {
    let spec = ambrotor::input::load("examples/ufu_amb_rig.toml").unwrap();
    let model = FeModel::new(&spec);
    let ambs: Vec<f64> = spec.ambs.iter().map(|a| a.z).collect();
    let rows: Vec<f64> = ambs
        .iter()
        .copied()
        .chain(spec.sensors.iter().map(|s| s.z))
        .collect();
    let all = PlaneModes::lowest(&model, 2 * model.n_nodes()).unwrap();
    let exact = compliance(&model, &all, &rows, &ambs);
    let scale = exact.norm_max();
    for count in [10, 26] {
        let kept = PlaneModes::lowest(&model, count).unwrap();
        let residual = kept.residual_flexibility(&model, &ambs).unwrap();
        let kept_part = compliance(&model, &kept, &rows, &ambs);
        let ours = Mat::from_fn(rows.len(), ambs.len(), |a, b| {
            residual.at(&model.mesh, rows[a]).unwrap()[b]
        });
        let short = (&exact - &kept_part).norm_max() / scale;
        let err = (&exact - &kept_part - &ours).norm_max() / scale;
        eprintln!("{count} modes: kept modes short by {short:.3e}, with the residual {err:.3e}");
        assert!(short > 1e-5, "{count} modes: truncation error {short:e}");
        assert!(err < 1e-8, "{count} modes: with the residual {err:e}");
    }
    let none = all.residual_flexibility(&model, &ambs).unwrap();
    assert!(none.is_empty());
    assert_eq!(
        none.at(&model.mesh, ambs[0]).unwrap(),
        vec![0.0; ambs.len()]
    );
}

/// The plant of the 26 lowest plane modes with the residual condensed (its feed-through from
/// the currents and AMB forces to the sensors) against the plant with every mode kept (the FE
/// rotor itself) at 50 and 500 Hz, each entry of the frequency response relative to the
/// largest. The feed-through carries more than 1e-5 of it (leaving it out moves the response
/// that much). At rest what is left is the left-out modes' inertia, under `(ω / ω_27)²` of what
/// the feed-through carries. At 400 Hz spin the truncated model also lacks the gyroscopic
/// coupling of the kept modes' motion into the left-out ones (`Ω ω / ω_27²` of the kept modes'
/// response, with or without the residual, and amplified near a whirl resonance): there the
/// residual must still bring the response closer than leaving the feed-through out.
#[test]
fn truncated_plant_with_the_residual_equals_the_full_fe_plant_below_its_modes() {
    let spec = ambrotor::input::load("examples/ufu_amb_rig.toml").unwrap();
    let model = FeModel::new(&spec);
    let zeta = spec.erom.damping_ratio;
    let truncated = ModalRotor::new(&model, 26, zeta).unwrap();
    let all = ModalRotor::new(&model, 2 * model.n_nodes(), zeta).unwrap();
    for spin_hz in [0.0, 400.0] {
        let omega = 2.0 * std::f64::consts::PI * spin_hz;
        let g = truncated.plant(&spec, omega).unwrap();
        let full = all.plant(&spec, omega).unwrap();
        assert_eq!(full.d().norm_max(), 0.0, "every mode kept: no feed-through");
        assert!(g.d().norm_max() > 0.0);
        for f_hz in [50.0, 500.0] {
            let s = c64::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
            let (h, h_full) = (g.evaluate(s).unwrap(), full.evaluate(s).unwrap());
            let scale = (0..h.nrows())
                .flat_map(|i| (0..h.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| h_full[(i, j)].norm())
                .fold(0.0, f64::max);
            let (mut err, mut feed) = (0.0f64, 0.0f64);
            for i in 0..h.nrows() {
                for j in 0..h.ncols() {
                    err = err.max((h[(i, j)] - h_full[(i, j)]).norm() / scale);
                    let without = h[(i, j)] - c64::new(g.d()[(i, j)], 0.0);
                    feed = feed.max((without - h_full[(i, j)]).norm() / scale);
                }
            }
            eprintln!(
                "spin {spin_hz} Hz, {f_hz} Hz: with the residual {err:.3e}, without {feed:.3e}, \
                 ω_27 {:.0} Hz",
                all.omega[26] / (2.0 * std::f64::consts::PI)
            );
            assert!(
                feed > 1e-5,
                "spin {spin_hz} Hz at {f_hz} Hz: without {feed:e}"
            );
            let w27 = all.omega[26];
            let bound = if spin_hz == 0.0 {
                (s.im / w27).powi(2) * feed
            } else {
                feed
            };
            assert!(
                err < bound,
                "spin {spin_hz} Hz at {f_hz} Hz: {err:e} vs {bound:e}"
            );
        }
    }
}
