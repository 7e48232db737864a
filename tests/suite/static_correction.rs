//! The static correction of truncated plane modes (`modal/static_correction.rs`) against the
//! identity it is built on: the elastic compliance between the AMB stations of the kept modes
//! plus the correction equals that of every mode, `Σ_r φ_r(a) φ_r(b) / ω_r²` over all elastic
//! modes (the dense solve of the UFU rig's 106 plane DOF, a free rotor), and the correction is
//! `M_p`-orthonormal and `M_p`-orthogonal to the kept modes.

use ambrotor::fe::FeModel;
use ambrotor::modal::PlaneModes;
use faer::Mat;

/// The elastic compliance matrix of `modes` between the stations `z` (rigid modes skipped).
fn compliance(model: &FeModel, modes: &PlaneModes, skip_rigid: bool, z: &[f64]) -> Mat<f64> {
    let rows: Vec<Vec<(usize, f64)>> = z
        .iter()
        .map(|&z| model.mesh.translation_weights(z).unwrap())
        .collect();
    let at = |a: usize, r: usize| -> f64 {
        rows[a].iter().map(|&(i, c)| c * modes.shapes[(i, r)]).sum()
    };
    let first = if skip_rigid { modes.rigid } else { 0 };
    Mat::from_fn(z.len(), z.len(), |a, b| {
        (first..modes.omega.len())
            .map(|r| at(a, r) * at(b, r) / (modes.omega[r] * modes.omega[r]))
            .sum()
    })
}

/// 10 and 26 of the 106 plane modes kept: without the correction the compliance at the AMBs
/// is short by more than 1e-5 of its largest entry (found 8.8e-4 with 10 modes); with it,
/// equal to every mode's to 1e-8 (found 8.2e-11 with 10 modes; the
/// shifted solve's refinement leaves `(σ/ω_{m+1}²)⁴`, the dense solve's round-off about 1e-12).
/// The correction's shapes: `Ψᵀ M Ψ = I` and `Φᵀ M Ψ = 0` to 1e-10.
#[test]
fn corrected_modes_carry_the_whole_static_compliance_at_the_stations() {
    let spec = ambrotor::input::load("examples/ufu_amb_rig.toml").unwrap();
    let model = FeModel::new(&spec);
    let z: Vec<f64> = spec.ambs.iter().map(|a| a.z).collect();
    let all = PlaneModes::lowest(&model, 2 * model.n_nodes()).unwrap();
    let exact = compliance(&model, &all, true, &z);
    let scale = exact.norm_max();
    for count in [10, 26] {
        let kept = PlaneModes::lowest(&model, count).unwrap();
        let extra = kept.static_correction(&model, &z).unwrap();
        assert_eq!(extra.omega.len(), z.len());
        let short = (&exact - compliance(&model, &kept, true, &z)).norm_max() / scale;
        let corrected = compliance(&model, &kept, true, &z) + compliance(&model, &extra, false, &z);
        let err = (&exact - &corrected).norm_max() / scale;
        eprintln!("{count} modes: truncated {short:.3e}, corrected {err:.3e}");
        assert!(short > 1e-5, "{count} modes: truncation error {short:e}");
        assert!(err < 1e-8, "{count} modes: corrected {err:e}");
        assert!(extra.omega[0] >= *kept.omega.last().unwrap());
        let mpsi = model.mp.mul(&extra.shapes);
        let gram = extra.shapes.transpose() * &mpsi;
        let cross = kept.shapes.transpose() * &mpsi;
        let eye = Mat::<f64>::identity(z.len(), z.len());
        assert!((&gram - &eye).norm_max() < 1e-10, "{gram:?}");
        assert!(cross.norm_max() < 1e-10, "{cross:?}");
    }
}
