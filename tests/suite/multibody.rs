//! The nonlinear multibody EROM (constraint addition, eq. 5-20) and its numerical
//! linearisation (eq. 24-26) against the analytic linear EROM, and physical invariants of the
//! nonlinear model (energy, angular momentum, spin-up, gyroscopic split).

use ambrotor::erom::{Direction, Erom, LinearErom, RigidElement};
use ambrotor::fe::{FeModel, MassProperties, Mesh};
use ambrotor::modal::Whirl;
use ambrotor::multibody::{linearize, MultibodyError, MultibodyModel, SpinDrive};
use faer::linalg::solvers::Solve;
use faer::Mat;
use std::f64::consts::PI;

const EXAMPLE: &str = "examples/seed_rotor.toml";
const INPUTS: [(f64, Direction); 4] = [
    (0.5582, Direction::X),
    (0.5582, Direction::Y),
    (0.19539, Direction::X),
    (0.19539, Direction::Y),
];
/// B1, B7 (the paper's sensors) and a point between nodes (0.301 m: Hermite interpolation).
const OUTPUTS: [(f64, Direction); 5] = [
    (0.6, Direction::X),
    (0.6, Direction::Y),
    (0.16749, Direction::X),
    (0.16749, Direction::Y),
    (0.301, Direction::Y),
];

fn seed() -> Erom {
    let spec = ambrotor::input::load(EXAMPLE).unwrap();
    let mut erom = Erom::identify(&spec, &FeModel::new(&spec)).unwrap();
    // Undamped: the conservation tests need it; the tests with damping set their own.
    erom.damping_ratio = 0.0;
    erom
}

/// `A = [[0, I], [−M⁻¹K, −M⁻¹(D + ΩG)]]`, `B = [0; M⁻¹ b]`, `C` rows `station_row`.
fn analytic(lin: &LinearErom, speed: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let d = lin.n_dof();
    let lu = lin.m.partial_piv_lu();
    let mk = lu.solve(&lin.k);
    let dg = Mat::from_fn(d, d, |i, j| lin.d[(i, j)] + speed * lin.g[(i, j)]);
    let md = lu.solve(&dg);
    let a = Mat::from_fn(2 * d, 2 * d, |i, j| match (i < d, j < d) {
        (true, true) => 0.0,
        (true, false) => f64::from(i == j - d),
        (false, true) => -mk[(i - d, j)],
        (false, false) => -md[(i - d, j - d)],
    });
    let bq = Mat::from_fn(d, INPUTS.len(), |i, k| {
        lin.station_row(INPUTS[k].0, INPUTS[k].1).unwrap()[i]
    });
    let mb = lu.solve(&bq);
    let b = Mat::from_fn(2 * d, INPUTS.len(), |i, k| {
        if i < d {
            0.0
        } else {
            mb[(i - d, k)]
        }
    });
    let c = Mat::from_fn(OUTPUTS.len(), 2 * d, |o, j| {
        if j < d {
            lin.station_row(OUTPUTS[o].0, OUTPUTS[o].1).unwrap()[j]
        } else {
            0.0
        }
    });
    (a, b, c)
}

/// Largest `|x − y|` relative to the largest `|y|`, and the largest entrywise relative error
/// over entries above 1e-9 of the largest.
fn compare(x: &Mat<f64>, y: &Mat<f64>) -> (f64, f64) {
    assert_eq!((x.nrows(), x.ncols()), (y.nrows(), y.ncols()));
    let big = y
        .col_iter()
        .flat_map(|c| c.iter().copied().collect::<Vec<_>>())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut abs, mut rel) = (0.0f64, 0.0f64);
    for i in 0..y.nrows() {
        for j in 0..y.ncols() {
            let e = (x[(i, j)] - y[(i, j)]).abs();
            abs = abs.max(e / big);
            if y[(i, j)].abs() > 1e-9 * big {
                rel = rel.max(e / y[(i, j)].abs());
            }
        }
    }
    (abs, rel)
}

/// A state far from equilibrium: axis tilted by 30° about (cos 20°, sin 20°, 0), tumbling
/// (Ω_x = 4, Ω_y = −3 rad/s), translating, and vibrating in both modes and planes.
fn perturbed(model: &MultibodyModel, spin_hz: f64) -> Vec<f64> {
    let (mut x, _) = model.equilibrium(2.0 * PI * spin_hz).unwrap();
    let o = model.q_offset();
    let n = model.n_modes();
    let (half, dir) = (15f64.to_radians(), 20f64.to_radians());
    x[o + 3] = half.cos();
    x[o + 4] = half.sin() * dir.cos();
    x[o + 5] = half.sin() * dir.sin();
    x[0..5].copy_from_slice(&[0.1, -0.2, 0.05, 4.0, -3.0]);
    x[6] = 0.3;
    x[6 + n] = -0.2;
    x[7] = 0.1;
    x[o + 8] = 1e-3;
    x[o + 8 + n + 1] = -5e-4;
    x
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// A rigid rotor: the reference body alone (no elements, no modes), J = 0.3, P = 0.06 kg m².
fn rigid_rotor() -> Erom {
    let (mass, j, p, zg) = (8.0, 0.3, 0.06, 0.25);
    Erom {
        rotor: "rigid".into(),
        elements: Vec::new(),
        reference: RigidElement {
            name: "A".into(),
            z_m: zg,
            distance_m: 0.0,
            mass_kg: mass,
            inertia_x_kg_m2: j,
            inertia_y_kg_m2: j,
            inertia_z_kg_m2: p,
        },
        modes: Vec::new(),
        target: MassProperties {
            mass_kg: mass,
            cg_z_m: zg,
            diametral_inertia_kg_m2: j,
            polar_inertia_kg_m2: p,
        },
        gyroscopic_fe: Mat::zeros(1, 1),
        residual: 0.0,
        residuals: Vec::new(),
        warnings: Vec::new(),
        springs: Mat::zeros(0, 0),
        damping_ratio: 0.0,
        mesh: Mesh {
            nodes: vec![0.0, 0.5],
            element_section: vec![0],
        },
    }
}

/// Eq. 24-26 by central differences equal the analytic linear EROM at 0, 30 and 300 Hz, without
/// and with modal damping (ζ = 0.02), entry by entry to 1e-6 relative (every entry within
/// 1e-6 of the matrix's largest, and 1e-6 of itself where it is above 1e-9 of the largest).
/// Measured: A and B ~3e-16 (the model is at most quadratic in the velocities, the steps are
/// exact), C ~4e-11 (the O(h²) truncation of the quaternion normalisation). The dropped axial,
/// spin, heading and spin-angle states decouple exactly (measured 0; asserted 1e-12), and the
/// equilibrium residual is 0 (asserted 1e-12).
#[test]
fn linearisation_equals_the_analytic_erom() {
    let mut erom = seed();
    for zeta in [0.0, 0.02] {
        erom.damping_ratio = zeta;
        let lin = LinearErom::new(&erom);
        for hz in [0.0, 30.0, 300.0] {
            let w = 2.0 * PI * hz;
            let m = linearize(&erom, w, &INPUTS, &OUTPUTS).unwrap();
            assert_eq!(m.state_names.len(), 16);
            assert_eq!(m.a_full.nrows(), 22);
            for (k, name) in lin.coordinates.iter().enumerate() {
                assert_eq!(&m.state_names[k], name);
            }
            let (a, b, c) = analytic(&lin, w);
            for (what, x, y) in [("A", &m.a, &a), ("B", &m.b, &b), ("C", &m.c, &c)] {
                let (abs, rel) = compare(x, y);
                assert!(
                    abs < 1e-6 && rel < 1e-6,
                    "{what} at {hz} Hz, ζ {zeta}: {abs:e} of the largest, {rel:e} entrywise"
                );
            }
            assert!(m.coupling.max() < 1e-12, "{:?}", m.coupling);
            assert!(m.equilibrium_residual < 1e-12);
        }
    }
}

/// The eigenvalues of the linearised model are the EROM's (`LinearErom::frequencies`) to 1e-6
/// relative (measured ≤ 2e-9: the eigen-solver on entries up to 1e7), with the same whirl
/// labels at 30 and 300 Hz (at rest the two whirls of a mode coincide).
#[test]
fn eigenvalues_equal_the_eroms() {
    let erom = seed();
    let lin = LinearErom::new(&erom);
    for hz in [0.0, 30.0, 300.0] {
        let w = 2.0 * PI * hz;
        let mb = linearize(&erom, w, &INPUTS, &OUTPUTS)
            .unwrap()
            .frequencies()
            .unwrap();
        let an = lin.frequencies(w).unwrap();
        assert_eq!(mb.len(), an.len(), "{hz} Hz: {mb:?} vs {an:?}");
        for (x, y) in mb.iter().zip(&an) {
            assert!((x.0 / y.0 - 1.0).abs() < 1e-6, "{hz} Hz: {mb:?} vs {an:?}");
            if hz > 0.0 {
                assert_eq!(x.1, y.1, "{hz} Hz: {mb:?} vs {an:?}");
            }
        }
    }
}

/// Without forces and damping, a free nonlinear simulation far from equilibrium (30° tilt,
/// tumbling, 50 Hz spin, both modes excited; the axis turns by more than 0.1 rad) conserves
/// the total energy and the angular momentum about the origin to 1e-10 relative (RK4, h = 4 µs
/// = 1/70 of the period of the fastest mode at 50 Hz, 0.05 s; measured ~1e-13 and ~1e-14).
/// A kinematic error in `dH_S/dt S` shows at 1e-3, a Cardan elastic tilt (nonholonomic, see
/// `body`) at 6e-9 in the angular momentum. Linear momentum and uniform motion of the CG hold
/// to the same tolerance.
#[test]
fn free_motion_conserves_energy_and_angular_momentum() {
    let erom = seed();
    let model = MultibodyModel::new(&erom, &INPUTS, &OUTPUTS).unwrap();
    let x0 = perturbed(&model, 50.0);
    let (h, steps) = (4e-6, 12_500);
    let tr = model
        .simulate(&x0, |_, _| vec![0.0; 6], h, steps, 500)
        .unwrap();
    let e0 = model.energy(&x0);
    assert!(e0.strain > 1.0 && e0.kinetic > 1.0);
    let (p0, l0) = model.momentum(&x0);
    let o = model.q_offset();
    let axis = |x: &[f64]| {
        let (w, a, b, c) = (x[o + 3], x[o + 4], x[o + 5], x[o + 6]);
        let n = (w * w + a * a + b * b + c * c).sqrt();
        let (w, a, b, c) = (w / n, a / n, b / n, c / n);
        [
            2.0 * (a * c + w * b),
            2.0 * (b * c - w * a),
            1.0 - 2.0 * (a * a + b * b),
        ]
    };
    let mut turned = 0.0f64;
    for (t, x) in tr.time.iter().zip(&tr.states) {
        let de = (model.energy(x).total() / e0.total() - 1.0).abs();
        let (p, l) = model.momentum(x);
        let dl = norm([l[0] - l0[0], l[1] - l0[1], l[2] - l0[2]]) / norm(l0);
        let dp = norm([p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]]) / norm(p0);
        assert!(
            de < 1e-10 && dl < 1e-10 && dp < 1e-10,
            "t {t}: dE {de:e}, dL {dl:e}, dp {dp:e}"
        );
        let (n0, n) = (axis(&x0), axis(x));
        let d = [n[0] - n0[0], n[1] - n0[1], n[2] - n0[2]];
        turned = turned.max(norm(d));
        // The CG (at r_O when ℓ_A = 0 and the first moment vanishes) moves uniformly.
        for i in 0..3 {
            let drift = x[o + i] - x0[o + i] - t * p0[i] / model.total_mass();
            assert!(drift.abs() < 1e-9, "t {t}: CG drift {drift:e}");
        }
    }
    assert!(turned > 0.1, "the axis only turned by {turned}");
    assert!((tr.time.last().unwrap() - 0.05).abs() < 1e-12);
}

/// Spin-up under a constant motor torque: from rest, `P_real Ω̇ = T` with `P_real` the FE
/// rotor's polar inertia, and `θ = T t²/2P_real`, to 1e-12 relative (RK4 is exact on these
/// polynomials), every other state stays exactly where it was, and `B_c` has `1/P_real` in
/// the spin row. From the perturbed state, the energy gained equals the motor's work
/// `∫ T Ω_z dt` to 1e-10 of the energy (work integrated along with the state).
#[test]
fn spin_up_under_constant_torque() {
    let erom = seed();
    let p_real = erom.target.polar_inertia_kg_m2;
    let model = MultibodyModel::new(&erom, &INPUTS, &OUTPUTS).unwrap();
    assert!((model.polar_inertia() / p_real - 1.0).abs() < 1e-12);
    let torque = 0.2;
    let (x0, _) = model.equilibrium(0.0).unwrap();
    let u = |_: f64, _: &[f64]| vec![0.0, 0.0, 0.0, 0.0, 0.0, torque];
    let tr = model.simulate(&x0, u, 1e-4, 1000, 100).unwrap();
    let theta = model.q_offset() + 7;
    for (t, x) in tr.time.iter().zip(&tr.states) {
        let expect = torque * t / p_real;
        assert!(
            (x[5] - expect).abs() <= 1e-12 * expect.max(1e-300),
            "t {t}: Ω {} vs {expect}",
            x[5]
        );
        let angle = 0.5 * expect * t;
        assert!((x[theta] - angle).abs() <= 1e-12 * angle.max(1e-300));
        for (k, v) in x.iter().enumerate() {
            if k != 5 && k != theta {
                assert_eq!(*v, x0[k], "state {} moved", model.state_names()[k]);
            }
        }
    }
    let lm = model.linearize(2.0 * PI * 30.0).unwrap();
    assert!((lm.b_full[(5, 5)] * p_real - 1.0).abs() < 1e-12);

    let torque = 2.0;
    let x0 = perturbed(&model, 50.0);
    let mut xw = x0.clone();
    xw.push(0.0);
    let n = x0.len();
    let tr = ambrotor::multibody::rk4(
        |_, x| {
            let mut d = model.rhs(&x[..n], &[0.0, 0.0, 0.0, 0.0, 0.0, torque]);
            d.push(torque * x[5]);
            d
        },
        &xw,
        4e-6,
        5000,
        1000,
    )
    .unwrap();
    let e0 = model.energy(&x0).total();
    for x in &tr.states {
        let gained = model.energy(&x[..n]).total() - e0;
        assert!(
            (gained - x[n]).abs() < 1e-10 * e0,
            "{gained} vs work {}",
            x[n]
        );
    }
    assert!(tr.states.last().unwrap()[n] > 1.0, "the motor did work");
}

/// With the speed prescribed (`SpinDrive::Speed`), the spin follows the prescribed acceleration
/// exactly (1e-12) during large lateral motion, and the radial linear model is the same as the
/// torque-driven one (spin decoupled; 1e-12 of the largest entry).
#[test]
fn prescribed_speed() {
    let erom = seed();
    let model = MultibodyModel::new(&erom, &INPUTS, &OUTPUTS)
        .unwrap()
        .with_drive(SpinDrive::Speed);
    let x0 = perturbed(&model, 50.0);
    let acc = 150.0;
    let tr = model
        .simulate(
            &x0,
            |_, _| vec![0.0, 0.0, 0.0, 0.0, 0.0, acc],
            4e-6,
            2500,
            500,
        )
        .unwrap();
    for (t, x) in tr.time.iter().zip(&tr.states) {
        let expect = x0[5] + acc * t;
        assert!(
            (x[5] / expect - 1.0).abs() < 1e-12,
            "t {t}: {} vs {expect}",
            x[5]
        );
    }
    let w = 2.0 * PI * 100.0;
    let speed = model.linearize(w).unwrap();
    let torque = linearize(&erom, w, &INPUTS, &OUTPUTS).unwrap();
    let (abs, _) = compare(&speed.a, &torque.a);
    assert!(abs < 1e-12, "{abs:e}");
}

/// Gravity along −z, carried by the axial force at the equilibrium, changes nothing in the
/// radial model when the EROM's constraints hold (the momentum constraint `Σ m_j u_r = 0` and
/// the first moment cancel every gravity stiffness): 1e-12 of the largest entry (measured
/// 1e-21), and the equilibrium residual stays below 1e-12.
#[test]
fn gravity_decouples_from_the_radial_model() {
    let erom = seed();
    let plain = MultibodyModel::new(&erom, &INPUTS, &OUTPUTS).unwrap();
    let heavy = plain.clone().with_gravity(9.81).unwrap();
    let (_, u) = heavy.equilibrium(0.0).unwrap();
    assert!((u[4] / (9.81 * erom.target.mass_kg) - 1.0).abs() < 1e-12);
    let w = 2.0 * PI * 100.0;
    let (a, b) = (plain.linearize(w).unwrap(), heavy.linearize(w).unwrap());
    assert!(b.equilibrium_residual < 1e-12);
    assert!(compare(&b.a, &a.a).0 < 1e-12);
    assert!(b.coupling.max() < 1e-12, "{:?}", b.coupling);
}

/// Gyroscopic split of the rigid conical mode, free-free: the forward branch is `(P/J) Ω` and
/// the backward one 0 (left out as a zero root). Exactly (1e-9) for a rigid rotor; for the
/// seed rotor the elastic modes' gyroscopic coupling lowers it by a relative `O(Ω²)`:
/// measured 1.7e-6 at 1 Hz and 1.5e-5 at 3 Hz spin (asserted 1e-5 at 1 Hz, and the ratio of
/// the two deviations 9 ± 1).
#[test]
fn forward_conical_branch_is_polar_over_diametral_times_speed() {
    let rigid = rigid_rotor();
    for hz in [10.0, 100.0] {
        let f = linearize(&rigid, 2.0 * PI * hz, &[], &[])
            .unwrap()
            .frequencies()
            .unwrap();
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(f[0].1, Whirl::Forward);
        assert!((f[0].0 / (0.2 * hz) - 1.0).abs() < 1e-9, "{f:?}");
    }
    let erom = seed();
    let ratio = erom.target.polar_inertia_kg_m2 / erom.target.diametral_inertia_kg_m2;
    let dev = |hz: f64| {
        let f = linearize(&erom, 2.0 * PI * hz, &INPUTS, &OUTPUTS)
            .unwrap()
            .frequencies()
            .unwrap();
        assert_eq!(f[0].1, Whirl::Forward);
        f[0].0 / (ratio * hz) - 1.0
    };
    let (d1, d3) = (dev(1.0), dev(3.0));
    assert!(d1.abs() < 1e-5, "{d1:e}");
    assert!((d3 / d1 - 9.0).abs() < 1.0, "{d1:e} {d3:e}");
}

/// Bad input is a typed error: a station outside the rotor or not finite, a non-finite speed
/// or gravity, a bad time step or initial state.
#[test]
fn bad_input_is_an_error() {
    let erom = seed();
    let e = linearize(&erom, 1.0, &[(0.7, Direction::X)], &[]).unwrap_err();
    assert!(
        matches!(e, MultibodyError::Outside { z, .. } if z == 0.7),
        "{e}"
    );
    let e = linearize(&erom, 1.0, &[], &[(-0.01, Direction::Y)]).unwrap_err();
    assert!(matches!(e, MultibodyError::Outside { .. }), "{e}");
    let e = linearize(&erom, 1.0, &[(f64::NAN, Direction::X)], &[]).unwrap_err();
    assert!(matches!(e, MultibodyError::NonFinite { .. }), "{e}");
    let e = linearize(&erom, f64::INFINITY, &[], &[]).unwrap_err();
    assert!(matches!(e, MultibodyError::NonFinite { .. }), "{e}");
    let model = MultibodyModel::new(&erom, &[], &[]).unwrap();
    assert!(matches!(
        model.clone().with_gravity(f64::NAN),
        Err(MultibodyError::NonFinite { .. })
    ));
    let (x0, u0) = model.equilibrium(10.0).unwrap();
    let u = move |_: f64, _: &[f64]| u0.clone();
    assert!(matches!(
        model.simulate(&x0, u.clone(), 0.0, 10, 1),
        Err(MultibodyError::TimeStep(_))
    ));
    assert!(matches!(
        model.simulate(&x0[1..], u.clone(), 1e-5, 10, 1),
        Err(MultibodyError::Length { .. })
    ));
    let mut bad = x0.clone();
    bad[3] = f64::NAN;
    assert!(matches!(
        model.simulate(&bad, u, 1e-5, 10, 1),
        Err(MultibodyError::NonFinite { .. })
    ));
    assert!(matches!(
        model.simulate(&x0, |_, _| vec![0.0], 1e-5, 10, 1),
        Err(MultibodyError::Length { .. })
    ));
}
