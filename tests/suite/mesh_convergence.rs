//! Mesh convergence: refining a mesh converges to the right answer and never flips to a
//! false verdict.

use crate::common::*;
use ambrotor::modal::{Campbell, ModalOptions, PlaneModes};
use std::f64::consts::PI;

const E: f64 = 2.1e11;
const RHO: f64 = 7850.0;
const NU: f64 = 0.3;
const L: f64 = 1.0;
const D: f64 = 0.05;
const BETA_L: [f64; 3] = [
    4.730_040_744_862_704,
    7.853_204_624_095_838,
    10.995_607_838_001_671,
];

fn eb_free_free(k: usize) -> f64 {
    let a = PI * D * D / 4.0;
    let i = PI * D.powi(4) / 64.0;
    BETA_L[k].powi(2) * (E * i / (RHO * a * L.powi(4))).sqrt()
}

/// The first three elastic plane modes, rad/s (the rigid ones skipped).
fn elastic3(model: &str, elements: usize, extra: &str) -> Vec<f64> {
    let m = model_of(&shaft(L, D, elements, model, extra));
    let pm = PlaneModes::lowest(&m, 8).unwrap();
    pm.omega[pm.rigid..pm.rigid + 3].to_vec()
}

fn model_of(spec: &ambrotor::input::RotorSpec) -> ambrotor::fe::FeModel {
    crate::common::model(spec)
}

const EB: &str = "shear = false\nrotary_inertia = false\ngyroscopic = false";

/// Euler-Bernoulli free-free beam against βL (the roots of `cos βL cosh βL = 1` to 16 digits):
/// the first three elastic modes within 1e-6 from 50 to 5000 elements.
///
/// The plane modes' frequencies are the Rayleigh quotients of their shapes in the elements'
/// chord rotations (`modal/energy.rs`), so the round-off of the assembled stiffness (`ε λ_max`,
/// `λ_max/λ_1 ∝ N⁴`), which put a dense or shift-invert solve 2.2e-6 off at 500, 1.7e-5 at 1000,
/// 2.6e-5 at 2000 and 3.8e-4 at 5000 elements, is gone; what is left at 5000 is the square of the
/// shape's error (measured 1.1e-7 on mode 1). Measured errors, modes 1-3:
///
/// ```text
///   N    mode 1    mode 2    mode 3
///   50   5.6e-8    4.2e-7    1.62e-6
///  100   3.5e-9    2.6e-8    1.01e-7
///  200   2.2e-10   1.7e-9    6.3e-9
///  500   5.6e-12   4.2e-11   1.6e-10
/// 1000   3.6e-13   2.6e-12   1.0e-11
/// 2000   1.0e-12   9.4e-14   6.3e-13
/// 5000   1.1e-7    1.2e-8    1.1e-10
/// ```
///
/// The one bound above 1e-6 is mode 3 at 50 elements: 1.62e-6 is the cubic element's own
/// discretisation error, not round-off: it falls as h⁴ (factor 2.5⁴ = 39 from 20 to 50 elements,
/// 16.0 from 50 to 100 and from 100 to 200, on every mode), which is asserted (15 to 17) along
/// with the bounds: 2e-6 for that mode, 1e-6 for every other.
#[test]
fn euler_bernoulli_free_free_mesh_convergence() {
    let error = |n: usize| -> Vec<f64> {
        let w = elastic3(EB, n, "");
        (0..3)
            .map(|k| (w[k] / eb_free_free(k) - 1.0).abs())
            .collect()
    };
    for (n, tol) in [(10, [2e-3; 3]), (20, [1e-4; 3]), (50, [1e-6, 1e-6, 2e-6])] {
        for (k, err) in error(n).iter().enumerate() {
            assert!(*err < tol[k], "{n} elements, mode {k}: error {err:e}");
        }
    }
    let (e50, e100, e200) = (error(50), error(100), error(200));
    for k in 0..3 {
        for rate in [e50[k] / e100[k], e100[k] / e200[k]] {
            assert!((15.0..17.0).contains(&rate), "mode {k}: h⁴ rate {rate}");
        }
    }
    for n in [100, 200, 500, 1000, 2000, 5000] {
        for (k, err) in error(n).iter().enumerate() {
            assert!(*err < 1e-6, "{n} elements, mode {k}: error {err:e}");
        }
    }
}

/// Timoshenko shaft (shear by Cowper's κ, rotary inertia) pinned at both ends by stiff springs
/// against the closed form of the simply supported Timoshenko beam, `k = nπ/L`:
/// `(κGA k² − ρAω²)(EI k² + κGA − ρIω²) = (κGA k)²`. The 1e16 N/m springs shift the frequencies
/// by under 1e-9. This element converges as h² once `Φ = 12EI/(κGAℓ²) ≫ 1` (measured on the
/// third mode: 1.4e-5, 3.5e-6, 5.7e-7, 1.4e-7, 3.4e-8, 4.6e-9 at 100, 200, 500, 1000, 2000, 5000
/// elements, i.e. `0.14/N²`), so: the error quarters (factor 3.5 to 4.5) from 100 to 200
/// elements, and is under `0.15/N² + 1e-9` (the springs) on modes 1-3 from 500 to 5000 elements:
/// convergence to the right answer with no round-off floor in sight (before the accurate
/// quotient of `modal/energy.rs`, mode 1 was 5.1e-8 off at 5000, over this bound's 7e-9).
#[test]
fn timoshenko_pinned_pinned_closed_form() {
    let supports = "
[[bearing]]
z = 0.0
kxx = 1e16
kyy = 1e16
[[bearing]]
z = 1.0
kxx = 1e16
kyy = 1e16
";
    let a = PI * D * D / 4.0;
    let i = PI * D.powi(4) / 64.0;
    let g = E / (2.0 * (1.0 + NU));
    let kappa = 6.0 * (1.0 + NU) / (7.0 + 6.0 * NU);
    let exact = |n: usize| {
        let k = n as f64 * PI / L;
        let s = kappa * g * a;
        // (s k² − ρA x)(EI k² + s − ρI x) − s² k² = 0 in x = ω²: the lower root.
        let (qa, qb, qc) = (
            RHO * a * RHO * i,
            -(RHO * a * (E * i * k * k + s) + RHO * i * s * k * k),
            s * k * k * (E * i * k * k + s) - s * s * k * k,
        );
        ((-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa)).sqrt()
    };
    let errors = |n_el: usize| -> Vec<f64> {
        let m = model_of(&shaft(L, D, n_el, "gyroscopic = false", supports));
        let pm = PlaneModes::lowest(&m, 6).unwrap();
        assert_eq!(pm.rigid, 0);
        (1..=3)
            .map(|n| (pm.omega[n - 1] / exact(n) - 1.0).abs())
            .collect()
    };
    let (e100, e200) = (errors(100), errors(200));
    for k in 0..3 {
        let rate = e100[k] / e200[k];
        assert!((3.5..4.5).contains(&rate), "mode {k}: h² rate {rate}");
    }
    for n_el in [500, 1000, 2000, 5000] {
        let tol = 0.15 / (n_el * n_el) as f64 + 1e-9;
        for (k, err) in errors(n_el).iter().enumerate() {
            assert!(*err < tol, "{n_el} elements, mode {k}: error {err:e}");
        }
    }
}

/// Timoshenko free-free: the Richardson extrapolation of the 500- and 1000-element values
/// (h² convergence, as on supports) is the converged value, and `N² × error` is one constant per
/// mode from 50 to 5000 elements: measured 0.00939, 0.0693, 0.256 on modes 1-3, the same to
/// 1.3 % at 50 elements (the h⁴ term) and to 0.3 % from 100 up; asserted within 3 % of the
/// 1000-element value. No loss to round-off at the finest mesh (before the accurate quotient of
/// `modal/energy.rs`, mode 1 was 25 times this constant at 5000 elements, 1.7 times at 2000).
#[test]
fn timoshenko_free_free_converges() {
    let (w500, w1000) = (
        elastic3("gyroscopic = false", 500, ""),
        elastic3("gyroscopic = false", 1000, ""),
    );
    let reference: Vec<f64> = (0..3).map(|k| (4.0 * w1000[k] - w500[k]) / 3.0).collect();
    let constant = |w: &[f64], n: usize| -> Vec<f64> {
        (0..3)
            .map(|k| (w[k] / reference[k] - 1.0) * (n * n) as f64)
            .collect()
    };
    let c1000 = constant(&w1000, 1000);
    for (k, c) in c1000.iter().enumerate() {
        assert!(*c > 0.005 && *c < 0.4, "mode {k}: h² constant {c}");
    }
    for n in [50, 100, 200, 500, 2000, 5000] {
        let c = constant(&elastic3("gyroscopic = false", n, ""), n);
        for k in 0..3 {
            assert!(
                (c[k] / c1000[k] - 1.0).abs() < 0.03,
                "{n} elements, mode {k}: N² error {} against {}",
                c[k],
                c1000[k]
            );
        }
    }
}

/// A fine mesh on soft supports is never declared statically unstable: the 1e7 N/m end bearings
/// of the issue, 80 to 1000 elements.
#[test]
fn fine_mesh_on_supports_is_not_unstable() {
    let supports = "
[[bearing]]
z = 0.0
kxx = 1e7
kyy = 1e7
[[bearing]]
z = 1.0
kxx = 1e7
kyy = 1e7
";
    let w80 = elastic3(EB, 80, supports);
    for n in [100, 400, 1000] {
        let w = elastic3(EB, n, supports);
        for k in 0..3 {
            assert!((w[k] / w80[k] - 1.0).abs() < 1e-5, "{n} elements, mode {k}");
        }
    }
}

/// A rotor whose supports really have negative stiffness is reported as statically unstable,
/// with the negative eigenvalue, confirmed by the inertia (Sturm count).
#[test]
fn negative_stiffness_is_unstable() {
    let supports = "
[[bearing]]
z = 0.0
kxx = -1e6
kyy = -1e6
[[bearing]]
z = 1.0
kxx = -1e6
kyy = -1e6
";
    for n in [20, 600] {
        let m = model_of(&shaft(L, D, n, EB, supports));
        let err = PlaneModes::lowest(&m, 6).unwrap_err();
        match err {
            ambrotor::modal::ModalError::UnstableSupports { omega2: w2, .. } => {
                // Rigid tilt on two −1e6 springs: ω² = −(k L²/2) / (m L²/12) = −6 k / m
                // (m = ρ A L = 15.4 kg); the tilt is a trial vector, so the lowest eigenvalue is
                // at or below it, and the bending it excites lowers it by a few per cent.
                let tilt = -6e6 / (RHO * PI * D * D / 4.0 * L);
                assert!(
                    w2 <= tilt * (1.0 - 1e-9) && w2 > 1.1 * tilt,
                    "{w2} vs {tilt}"
                );
            }
            e => panic!("{n} elements: expected Unstable, got {e}"),
        }
    }
}

/// A stepped rotor with a disk meshed at 1×, 5× and 20× its elements: the plane modes, the
/// Campbell branches and the critical speeds agree to 1e-5 (the 1× mesh has 120 elements, whose
/// h² error on these modes is a few 1e-6).
#[test]
fn stepped_rotor_refinement() {
    let rotor = |f: usize| {
        format!(
            r#"
[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3
[[shaft]]
length = 0.2
outer_diameter = 0.04
material = "steel"
elements = {a}
[[shaft]]
length = 0.3
outer_diameter = 0.06
material = "steel"
elements = {b}
[[shaft]]
length = 0.25
outer_diameter = 0.035
inner_diameter = 0.01
material = "steel"
elements = {c}
[[disk]]
z = 0.35
mass = 8.0
polar_inertia = 0.05
[[bearing]]
z = 0.05
kxx = 2e7
kyy = 2e7
[[bearing]]
z = 0.7
kxx = 2e7
kyy = 2e7
"#,
            a = 30 * f,
            b = 50 * f,
            c = 40 * f
        )
    };
    let speeds: Vec<f64> = (0..=40).map(|i| 10.0 * i as f64).collect();
    let opts = ModalOptions {
        count: 4,
        basis: None,
    };
    let solve = |f: usize| {
        let spec = ambrotor::input::parse_rotor(&rotor(f), "stepped.toml").unwrap();
        let m = model_of(&spec);
        let pm = PlaneModes::lowest(&m, 6).unwrap();
        let c = Campbell::compute(&m, &speeds, &opts, None).unwrap();
        (pm.omega, c)
    };
    let (w1, c1) = solve(1);
    for f in [5, 20] {
        let (wf, cf) = solve(f);
        for k in 0..4 {
            assert!((wf[k] / w1[k] - 1.0).abs() < 1e-5, "{f}×: plane mode {k}");
        }
        assert_eq!(cf.branches.len(), c1.branches.len());
        for (a, b) in cf.branches.iter().zip(&c1.branches) {
            assert_eq!(a.label, b.label);
            for (x, y) in a.frequency_hz.iter().zip(&b.frequency_hz) {
                assert!((x / y - 1.0).abs() < 1e-5, "{f}×: branch {}", a.label);
            }
        }
        assert_eq!(cf.critical_speeds.len(), c1.critical_speeds.len());
        for (a, b) in cf.critical_speeds.iter().zip(&c1.critical_speeds) {
            assert!(
                (a.speed_hz / b.speed_hz - 1.0).abs() < 1e-5,
                "{f}×: critical speed {} vs {}",
                a.speed_hz,
                b.speed_hz
            );
        }
    }
}

/// The partial (shift-invert) solver equals the dense one on the existing models to 1e-10 in
/// frequency and 1e-8 in MAC, for as many modes as its subspace (2 count + 8 vectors)
/// leaves under half the DOF (the 14-DOF `ross_example` is too small for it: dense only).
#[test]
fn partial_equals_dense() {
    let spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
    let cases = [
        model_of(&spec),
        model_of(&shaft(0.6, 0.05, 30, "", "")),
        model_of(&shaft(0.6, 0.05, 30, EB, "")),
    ];
    for m in &cases {
        let dense = PlaneModes::new(m).unwrap();
        let want = 12.min((dense.len() / 2 - 8) / 2);
        assert!(want >= 6);
        let part = PlaneModes::lowest_partial(m, want).unwrap();
        assert_eq!(dense.rigid, part.rigid);
        let mp = m.mp.to_dense();
        for k in part.rigid..want {
            let (wd, wp) = (dense.omega[k], part.omega[k]);
            assert!((wp / wd - 1.0).abs() < 1e-10, "mode {k}: {wp} vs {wd}");
            let (a, b) = (dense.shapes.col(k), part.shapes.col(k));
            let ab = a.transpose() * &mp * b;
            let (aa, bb) = (a.transpose() * &mp * a, b.transpose() * &mp * b);
            let mac = ab * ab / (aa * bb);
            assert!(1.0 - mac < 1e-8, "mode {k}: MAC {mac}");
        }
    }
}

/// The partial solver with a subspace of over a quarter of the DOF on a spread spectrum: 24 to
/// 30 modes of the 100-element free-free beam (202 DOF; 28 is `ambrotor modes`' default basis),
/// which did not converge (its refilled vectors were dropped and refilled at every step), equal
/// the dense solve to 1e-10, with the Sturm count of the partial solve's own check.
#[test]
fn partial_solver_large_subspace() {
    let m = model_of(&shaft(L, D, 100, EB, ""));
    let dense = PlaneModes::new(&m).unwrap();
    for count in [24, 28, 30] {
        let part = PlaneModes::lowest_partial(&m, count).unwrap();
        assert_eq!(part.len(), count);
        for k in part.rigid..count {
            let (wd, wp) = (dense.omega[k], part.omega[k]);
            assert!(
                (wp / wd - 1.0).abs() < 1e-10,
                "{count} modes, mode {k}: {wp} vs {wd}"
            );
        }
    }
}

/// A mesh fine enough for round-off to matter is named in a warning: the
/// 2000-element beam is, the 200-element one is not. The warning's estimate is that of the
/// assembled stiffness (2.6e-5 measured on the first mode at 2000 elements); the plane modes'
/// frequencies no longer carry it (1e-12 there: `euler_bernoulli_free_free_mesh_convergence`),
/// but results computed from the assembled matrices, such as the forced response (receptance),
/// still may.
#[test]
fn round_off_warning_names_the_section() {
    let fine = model_of(&shaft(L, D, 2000, EB, ""));
    let w = fine.accuracy_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("shaft[0]: elements of 0.500 mm"),
        "{}",
        w[0]
    );
    assert!(model_of(&shaft(L, D, 200, EB, ""))
        .accuracy_warnings()
        .is_empty());
}

/// The example rotor with every section's element count multiplied by 10: the EROM (Table 1),
/// the plant and the design figures change by less than 1e-4 relative.
#[test]
fn example_rotor_refined_tenfold() {
    use ambrotor::closedloop::design;
    use ambrotor::erom::Erom;
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    let mut fine = String::new();
    for line in text.lines() {
        match line.trim_start().strip_prefix("elements = ") {
            Some(n) => {
                let n: usize = n.trim().parse().unwrap();
                fine.push_str(&format!("elements = {}\n", 10 * n));
            }
            None => {
                fine.push_str(line);
                fine.push('\n');
            }
        }
    }
    let specs = [
        ambrotor::input::parse_rotor(&text, "seed.toml").unwrap(),
        ambrotor::input::parse_rotor(&fine, "seed10.toml").unwrap(),
    ];
    let models: Vec<_> = specs.iter().map(model_of).collect();
    assert!(models[1].elements.len() > 8 * models[0].elements.len());
    let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
    let eroms: Vec<Erom> = (0..2)
        .map(|i| Erom::identify(&specs[i], &models[i]).unwrap())
        .collect();
    let total = models[0].mass_properties();
    for (a, b) in eroms[0].elements.iter().zip(&eroms[1].elements) {
        assert!(
            rel(a.mass_kg, b.mass_kg, total.mass_kg) < 1e-4,
            "{} mass",
            a.name
        );
        assert!(
            rel(
                a.inertia_x_kg_m2,
                b.inertia_x_kg_m2,
                total.diametral_inertia_kg_m2
            ) < 1e-4,
            "{} inertia",
            a.name
        );
    }
    for (a, b) in eroms[0].modes.iter().zip(&eroms[1].modes) {
        assert!(
            rel(a.omega_rad_s, b.omega_rad_s, a.omega_rad_s) < 1e-4,
            "EROM mode"
        );
    }
    let speeds: Vec<f64> = (0..=20).map(|i| 20.0 * i as f64).collect();
    let d: Vec<_> = (0..2)
        .map(|i| design(&specs[i], &models[i], &speeds).unwrap())
        .collect();
    for (a, b) in d[0]
        .synthesis
        .critical_speeds_hz
        .iter()
        .zip(&d[1].synthesis.critical_speeds_hz)
    {
        assert!(rel(*a, *b, *a) < 1e-4, "critical speed {a} vs {b}");
    }
    for (a, b) in d[0]
        .analyses
        .rigid_modes_hz
        .iter()
        .zip(&d[1].analyses.rigid_modes_hz)
    {
        assert!(rel(*a, *b, *a) < 1e-4, "rigid mode {a} vs {b}");
    }
    for (a, b) in d[0].synthesis.pids.iter().zip(&d[1].synthesis.pids) {
        assert!(
            rel(a.gain, b.gain, a.gain) < 1e-4,
            "PID gain {} vs {}",
            a.gain,
            b.gain
        );
    }
}
