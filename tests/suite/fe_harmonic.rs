//! The receptance of the full FE model (`src/fe/harmonic.rs`) against a dense complex LU solve of
//! the same system, closed forms of a rigid rotor on springs, reciprocity, and the typed errors.

use crate::common::*;
use ambrotor::fe::{dof, Dof, DynamicStiffness, FeModel, HarmonicError};
use ambrotor::input::parse_rotor;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// A damped, gyroscopic rotor: 24 steel elements, a disk, two anisotropic bearings with
/// cross-coupled stiffness and damping.
fn damped_rotor() -> FeModel {
    let supports = "
[[disk]]
z = 0.4
mass = 10.0
polar_inertia = 0.08
diametral_inertia = 0.045

[[bearing]]
z = 0.05
kxx = 2e7
kyy = 1.2e7
kxy = 3e6
kyx = -1e6
cxx = 800.0
cyy = 500.0
cxy = 50.0
cyx = 20.0

[[bearing]]
z = 0.75
kxx = 1.5e7
kyy = 1.5e7
cxx = 300.0
cyy = 300.0
";
    model(&shaft(0.8, 0.04, 24, "", supports))
}

pub(crate) fn dense_dynamic_stiffness(m: &FeModel, speed: f64, w: f64) -> Mat<c64> {
    let (k, mm, c, g) = (
        m.stiffness_matrix(),
        m.mass_matrix(),
        m.damping_matrix(),
        m.gyroscopic_matrix(),
    );
    Mat::from_fn(k.nrows(), k.ncols(), |i, j| {
        c64::new(
            k[(i, j)] - w * w * mm[(i, j)],
            w * (c[(i, j)] + speed * g[(i, j)]),
        )
    })
}

fn rel(a: c64, b: c64) -> f64 {
    (a - b).norm() / b.norm()
}

/// Both sides are LU with partial pivoting of the same matrix (the band solver is `zgbtf2`'s
/// algorithm; faer's dense LU may pick other pivots on near-ties), so they agree to the
/// round-off of a backward-stable solve, `~cond(D) ε` in norm. Measured here: 4e-12 relative on
/// the whole solution vector at worst over a sweep across the first resonances; tolerance 1e-10,
/// as asked, leaving a factor 25 for other machines' rounding.
#[test]
fn banded_solve_matches_dense_lu() {
    let m = damped_rotor();
    let speed = 2.0 * PI * 150.0;
    let dk = DynamicStiffness::new(&m, speed).unwrap();
    assert_eq!(
        dk.bandwidth(),
        (7, 7),
        "4 DOF per node, nearest-neighbour elements"
    );
    let n = m.n_dof();
    let input = dof(12, Dof::X);
    // 5 Hz to 2345 Hz in 60 Hz steps (across the first resonances), and ω = 0.
    let mut omegas: Vec<f64> = (0..40)
        .map(|k| 2.0 * PI * (5.0 + 60.0 * k as f64))
        .collect();
    omegas.push(0.0);
    let mut worst = 0.0f64;
    for &w in &omegas {
        let mut x = vec![c64::new(0.0, 0.0); n];
        x[input] = c64::new(1.0, 0.0);
        dk.factor(w).unwrap().solve_in_place(&mut x);
        let d = dense_dynamic_stiffness(&m, speed, w);
        let mut f = Mat::<c64>::zeros(n, 1);
        f[(input, 0)] = c64::new(1.0, 0.0);
        let xd = d.partial_piv_lu().solve(&f);
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            num += (x[i] - xd[(i, 0)]).norm_sqr();
            den += xd[(i, 0)].norm_sqr();
        }
        let e = (num / den).sqrt();
        worst = worst.max(e);
        assert!(e < 1e-10, "ω = {w}: relative error {e:e}");
        // The entries of the band agree with the dense matrix.
        for (i, j) in [(0, 0), (5, 9), (9, 5), (47, 40), (40, 47), (3, 60)] {
            assert_eq!(dk.entry(w, i, j), d[(i, j)]);
        }
    }
    // The public receptance is the same solve, read at two DOF, in parallel.
    let outs = [dof(12, Dof::X), dof(20, Dof::Y)];
    let r = m.receptances(speed, input, &outs, &omegas).unwrap();
    for (k, &w) in omegas.iter().enumerate() {
        let d = dense_dynamic_stiffness(&m, speed, w);
        let mut f = Mat::<c64>::zeros(n, 1);
        f[(input, 0)] = c64::new(1.0, 0.0);
        let xd = d.partial_piv_lu().solve(&f);
        for (o, rec) in outs.iter().zip(&r) {
            assert_eq!(rec.omega_rad_s[k], w);
            let e = rel(rec.values[k], xd[(*o, 0)]);
            assert!(e < 1e-10, "ω = {w}, DOF {o}: {e:e}");
        }
    }
    let single = m.receptance(speed, input, outs[1], &omegas).unwrap();
    assert_eq!(single.values, r[1].values);
    eprintln!("worst relative difference banded vs dense: {worst:e}");
}

/// `Dᵀ(Ω) = D(−Ω)` for symmetric `K`, `M`, `C` and skew `G`, so `H_kj(Ω) = H_jk(−Ω)`
/// (Maxwell–Betti with the spin reversed). The two sides are different solves (different right-hand
/// sides and pivots), agreeing to round-off: 1e-9 relative, with the rotor 10 % off resonance.
#[test]
fn reciprocity_with_reversed_spin() {
    let supports = "
[[bearing]]
z = 0.0
kxx = 1e7
kyy = 6e6
cxx = 400.0
cyy = 200.0
[[bearing]]
z = 0.6
kxx = 1e7
kyy = 6e6
cxx = 400.0
cyy = 200.0
";
    let m = model(&shaft(0.6, 0.05, 20, "", supports));
    let (a, b) = (dof(3, Dof::X), dof(15, Dof::Psi));
    let omegas = [2.0 * PI * 37.0, 2.0 * PI * 410.0, 2.0 * PI * 1500.0];
    let speed = 2.0 * PI * 300.0;
    let hab = m.receptance(speed, b, a, &omegas).unwrap();
    let hba = m.receptance(-speed, a, b, &omegas).unwrap();
    let hba_same = m.receptance(speed, a, b, &omegas).unwrap();
    for (k, w) in omegas.iter().enumerate() {
        let e = rel(hab.values[k], hba.values[k]);
        assert!(e < 1e-9, "ω = {w}: {e:e}");
        // ... and the spin matters: with the same spin the cross receptances differ.
        assert!(rel(hab.values[k], hba_same.values[k]) > 1e-3);
    }
}

/// A rigid rotor (shaft E 100× steel) on two equal springs `k`, `L = 0.5 m`, `d = 0.1 m`.
fn rigid_rotor(k: f64) -> FeModel {
    let text = format!(
        r#"
[[material]]
name = "stiff"
density = 7850.0
youngs_modulus = 2.1e13
poisson_ratio = 0.3

[[shaft]]
length = 0.5
outer_diameter = 0.1
material = "stiff"
elements = 10

[[bearing]]
z = 0.0
kxx = {k}
kyy = {k}
[[bearing]]
z = 0.5
kxx = {k}
kyy = {k}
"#
    );
    FeModel::new(&parse_rotor(&text, "rigid.toml").unwrap())
}

/// Shaft compliance at midspan relative to the springs', `2k (L³/(48 E I) + L/(4 κ G A))`:
/// the accuracy to which the shaft is rigid.
fn flexibility_ratio(k: f64) -> f64 {
    let (l, d, e, nu) = (0.5f64, 0.1f64, 2.1e13, 0.3);
    let (a, i) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
    let kappa = 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu);
    let g = e / (2.0 * (1.0 + nu));
    2.0 * k * (l.powi(3) / (48.0 * e * i) + l / (4.0 * kappa * g * a))
}

/// Static: a central force on a rigid rotor on two springs moves it by `F / (2k)`. The shaft adds
/// its own compliance, `flexibility_ratio` ≈ 5e-7 of it, and inertia `(ω/ω_n)² = 1e-8` at
/// `ω = 1e-4 ω_n`: tolerance twice their sum, 1.1e-6. With the shaft's compliance added as well
/// (Timoshenko beam elements are exact for nodal point loads) the rest is inertia (1e-8) and the
/// round-off of a solve whose element stiffness is ~1e9 k (up to ~1e9 ε = 2e-7; measured 3e-8):
/// 1e-7.
#[test]
fn rigid_rotor_central_static_compliance() {
    let k = 1e4;
    let m = rigid_rotor(k);
    let mass = m.mass_properties().mass_kg;
    let wn = (2.0 * k / mass).sqrt();
    let centre = m.mesh.node_at(0.25).unwrap();
    let w = 1e-4 * wn;
    let r = m
        .receptance(0.0, dof(centre, Dof::X), dof(centre, Dof::X), &[w])
        .unwrap();
    let h = r.values[0];
    let ratio = flexibility_ratio(k);
    assert!(ratio < 1e-6 && ratio > 1e-7, "ratio {ratio:e}");
    let e = (h.re * 2.0 * k - 1.0).abs();
    assert!(
        e < 2.0 * (ratio + 1e-8),
        "2k H − 1 = {e:e}, ratio {ratio:e}"
    );
    let e_flex = (h.re * 2.0 * k / (1.0 + ratio) - 1.0).abs();
    assert!(e_flex < 1e-7, "with the shaft compliance: {e_flex:e}");
    assert!(h.im.abs() < 1e-12 * h.re, "undamped: real receptance");
}

/// At a bearing: a static force at the spring of end 0 is carried by that spring alone (moment
/// balance about the other one), so `H_00 = 1/k` and the far end stays put, `|H_L0| ≪ 1/k`: the
/// 1-DOF spring. The y plane is the same, and at rest x and y do not couple. Tolerance: twice the
/// shaft's relative compliance plus inertia, as above.
#[test]
fn rigid_rotor_force_at_a_bearing_is_one_spring() {
    let k = 1e4;
    let m = rigid_rotor(k);
    let wn = (2.0 * k / m.mass_properties().mass_kg).sqrt();
    let last = m.n_nodes() - 1;
    let w = [1e-4 * wn];
    let tol = 2.0 * (flexibility_ratio(k) + 1e-8) * 4.0;
    let h = m
        .receptances(
            0.0,
            dof(0, Dof::X),
            &[dof(0, Dof::X), dof(last, Dof::X), dof(0, Dof::Y)],
            &w,
        )
        .unwrap();
    assert!(
        (h[0].values[0].re * k - 1.0).abs() < tol,
        "{:e}",
        h[0].values[0].re * k - 1.0
    );
    assert!(
        h[1].values[0].norm() * k < tol,
        "far end {:e}",
        h[1].values[0].norm() * k
    );
    assert_eq!(h[2].values[0].norm(), 0.0, "no x–y coupling at rest");
    let hy = m
        .receptance(0.0, dof(0, Dof::Y), dof(0, Dof::Y), &w)
        .unwrap();
    assert!((hy.values[0].re * k - 1.0).abs() < tol);
}

/// Dynamic 1-DOF: by symmetry a central force excites only the bounce mode of the rigid rotor, so
/// `H = 1 / (2k − ω² m)` below the first bending mode (here ~10 kHz against ω_n ≈ 2.8 Hz). The
/// shaft's compliance enters as `flexibility_ratio` times the dynamic amplification
/// `|2k H| ≤ 3.4` at the frequencies used: tolerance 1e-5.
#[test]
fn rigid_rotor_bounce_is_one_dof() {
    let k = 1e4;
    let m = rigid_rotor(k);
    let mass = m.mass_properties().mass_kg;
    let wn = (2.0 * k / mass).sqrt();
    let c = m.mesh.node_at(0.25).unwrap();
    let omegas: Vec<f64> = [0.3, 0.7, 1.3, 2.0, 5.0].iter().map(|f| f * wn).collect();
    let h = m
        .receptance(2.0 * PI * 50.0, dof(c, Dof::X), dof(c, Dof::X), &omegas)
        .unwrap();
    for (w, v) in omegas.iter().zip(&h.values) {
        let exact = 1.0 / (2.0 * k - w * w * mass);
        let e = (v - c64::new(exact, 0.0)).norm() / exact.abs();
        assert!(e < 1e-5, "ω/ω_n = {}: {e:e}", w / wn);
    }
}

#[test]
fn typed_errors() {
    let m = damped_rotor();
    let n = m.n_dof();
    assert_eq!(
        m.receptance(0.0, n, 0, &[1.0]),
        Err(HarmonicError::DofOutOfRange { dof: n, n_dof: n })
    );
    assert_eq!(
        m.receptance(0.0, 0, n + 3, &[1.0]),
        Err(HarmonicError::DofOutOfRange {
            dof: n + 3,
            n_dof: n
        })
    );
    assert!(matches!(
        m.receptance(0.0, 0, 0, &[1.0, f64::NAN]),
        Err(HarmonicError::NonFinite {
            what: "excitation frequency",
            ..
        })
    ));
    assert!(matches!(
        m.receptance(f64::INFINITY, 0, 0, &[1.0]),
        Err(HarmonicError::NonFinite { what: "speed", .. })
    ));
    assert_eq!(m.receptance(0.0, 0, 0, &[]).unwrap().values.len(), 0);
}

/// A free-free shaft at ω = 0 is exactly singular (rigid-body motions have no stiffness); the
/// error names that frequency, also when it is not the first one asked for. The undamped
/// free-free shaft is also singular at its first bending frequency from the dense plane modes
/// (to their rounding, ~1e-15 relative), and not 1e-6 away from it.
#[test]
fn singular_dynamic_stiffness_names_the_frequency() {
    let m = model(&shaft(0.6, 0.05, 12, "", ""));
    let i = dof(0, Dof::X);
    assert_eq!(
        m.receptance(0.0, i, i, &[100.0, 0.0, 200.0]),
        Err(HarmonicError::Singular { omega_rad_s: 0.0 })
    );
    let msg = HarmonicError::Singular {
        omega_rad_s: 2.0 * PI * 10.0,
    }
    .to_string();
    assert!(msg.contains("10 Hz"), "{msg}");
    let modes = ambrotor::modal::PlaneModes::new(&m).unwrap();
    let w1 = modes.omega[modes.rigid];
    assert_eq!(
        m.receptance(0.0, i, i, &[w1]),
        Err(HarmonicError::Singular { omega_rad_s: w1 })
    );
    let near = m.receptance(0.0, i, i, &[w1 * (1.0 + 1e-6)]).unwrap();
    assert!(
        near.values[0].norm()
            > 1e3 * m.receptance(0.0, i, i, &[0.5 * w1]).unwrap().values[0].norm()
    );
}
