//! Block-diagram algebra, `connect`, and discretisation of `ambrotor::statespace::StateSpace`
//! against closed-form transfer functions.
//!
//! Tolerances: the closed forms and the state-space evaluations are each a few dozen
//! well-conditioned floating-point operations on O(1) data, so they agree to a few ulp; `1e-13`
//! relative leaves a margin of ~50× while still catching any wrong sign or term. Poles come from
//! faer's nonsymmetric eigensolver (backward stable; simple well-separated poles of O(1) matrices
//! are accurate to ~1e-15).

use ambrotor::statespace::{connect, SignalKind, StateSpace, StateSpaceError};
use faer::{c64, Mat};

fn mat(rows: usize, cols: usize, values: &[f64]) -> Mat<f64> {
    assert_eq!(values.len(), rows * cols);
    Mat::from_fn(rows, cols, |i, j| values[i * cols + j])
}

/// `c/(s + a) + d`.
fn first_order(a: f64, c: f64, d: f64) -> StateSpace {
    StateSpace::new(
        mat(1, 1, &[-a]),
        mat(1, 1, &[1.0]),
        mat(1, 1, &[c]),
        mat(1, 1, &[d]),
        None,
    )
    .unwrap()
}

fn scalar_gain(k: f64) -> StateSpace {
    StateSpace::gain(mat(1, 1, &[k])).unwrap()
}

const POINTS: [c64; 5] = [
    c64::new(0.3, 0.0),
    c64::new(0.0, 1.0),
    c64::new(2.0, 3.0),
    c64::new(-0.5, 10.0),
    c64::new(0.0, 250.0),
];

fn siso_at(sys: &StateSpace, s: c64) -> c64 {
    sys.evaluate(s).unwrap()[(0, 0)]
}

fn assert_close(got: c64, want: c64, tol: f64, what: &str) {
    let err = (got - want).norm() / want.norm();
    assert!(err <= tol, "{what}: {got} vs {want}, rel err {err:e}");
}

#[test]
fn feedback_of_first_order_plant_and_gain() {
    // G = 1/(s+1) with forward gain k and unity negative feedback: k/(s+1+k), pole −(1+k).
    // With k as the feedback gain instead: 1/(s+1+k).
    for k in [0.5, 3.0, 40.0] {
        let g = first_order(1.0, 1.0, 0.0);
        let forward = scalar_gain(k)
            .series(&g)
            .unwrap()
            .feedback_neg(&scalar_gain(1.0))
            .unwrap();
        let poles = forward.poles().unwrap();
        assert_eq!(poles.len(), 1);
        assert!((poles[0] - c64::new(-(1.0 + k), 0.0)).norm() <= 1e-14 * (1.0 + k));
        let back = g.feedback_neg(&scalar_gain(k)).unwrap();
        for s in POINTS {
            assert_close(siso_at(&forward, s), k / (s + 1.0 + k), 1e-13, "k G/(1+kG)");
            assert_close(siso_at(&back, s), 1.0 / (s + 1.0 + k), 1e-13, "G/(1+kG)");
        }
        // Positive feedback: 1/(s + 1 − k).
        let positive = g.feedback(&scalar_gain(k), 1.0).unwrap();
        assert!((positive.poles().unwrap()[0] - c64::new(k - 1.0, 0.0)).norm() <= 1e-14 * k);
    }
}

#[test]
fn second_order_plant_with_filtered_pd_matches_characteristic_polynomial() {
    // P = 1/(m s² + c s + k), C = kp + kd s/(τ s + 1) = ((kp τ + kd) s + kp)/(τ s + 1).
    // Closed loop CP/(1+CP), characteristic polynomial
    //   χ(s) = (m s² + c s + k)(τ s + 1) + (kp τ + kd) s + kp.
    let (m, c, k) = (2.0, 0.4, 50.0);
    let (kp, kd, tau) = (120.0, 9.0, 0.01);
    let plant = StateSpace::new(
        mat(2, 2, &[0.0, 1.0, -k / m, -c / m]),
        mat(2, 1, &[0.0, 1.0 / m]),
        mat(1, 2, &[1.0, 0.0]),
        mat(1, 1, &[0.0]),
        None,
    )
    .unwrap();
    // kd s/(τs+1) = kd/τ − (kd/τ²)/(s + 1/τ).
    let pd = StateSpace::new(
        mat(1, 1, &[-1.0 / tau]),
        mat(1, 1, &[1.0]),
        mat(1, 1, &[-kd / (tau * tau)]),
        mat(1, 1, &[kp + kd / tau]),
        None,
    )
    .unwrap();
    let closed = pd
        .series(&plant)
        .unwrap()
        .feedback_neg(&scalar_gain(1.0))
        .unwrap();
    let chi = |s: c64| (s * s * m + s * c + k) * (s * tau + 1.0) + s * (kp * tau + kd) + kp;
    let num = |s: c64| s * (kp * tau + kd) + kp;
    for s in POINTS {
        assert_close(siso_at(&closed, s), num(s) / chi(s), 1e-13, "CP/(1+CP)");
    }
    // Every closed-loop pole is a root of χ: |χ(λ)| relative to the size of its terms
    // (m τ |λ|³ dominates), 1e-12 for eigenvalue error ~1e-15 |λ| times |χ'(λ)|/|χ terms| ≲ 10.
    let poles = closed.poles().unwrap();
    assert_eq!(poles.len(), 3);
    for p in poles {
        let scale = m * tau * p.norm().powi(3) + (m + c * tau) * p.norm_sqr() + kp;
        assert!(chi(p).norm() <= 1e-12 * scale, "χ({p}) = {}", chi(p));
    }
    assert!(closed.is_stable().unwrap());
}

#[test]
fn series_and_parallel_match_product_and_sum() {
    // G1 = 2/(s+1), G2 = (s+3)/(s+5) = 1 − 2/(s+5).
    let g1 = first_order(1.0, 2.0, 0.0);
    let g2 = first_order(5.0, -2.0, 1.0);
    let t1 = |s: c64| 2.0 / (s + 1.0);
    let t2 = |s: c64| (s + 3.0) / (s + 5.0);
    let ser = g1.series(&g2).unwrap();
    let par = g1.parallel(&g2).unwrap();
    assert_eq!(ser.states(), ["s0.x0", "s1.x0"]);
    for s in POINTS {
        assert_close(siso_at(&ser, s), t2(s) * t1(s), 1e-13, "series");
        assert_close(siso_at(&par, s), t1(s) + t2(s), 1e-13, "parallel");
    }
    // MIMO: G1 (2 in → 3 out) then G2 (3 in → 1 out): G2(s) G1(s).
    let a = StateSpace::new(
        mat(2, 2, &[-1.0, 0.5, -0.2, -2.0]),
        mat(2, 2, &[1.0, 0.0, 0.3, 1.0]),
        mat(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.5, 0.5]),
        mat(3, 2, &[0.0, 0.1, 0.0, 0.0, 0.2, 0.0]),
        None,
    )
    .unwrap();
    let b = StateSpace::new(
        mat(1, 1, &[-3.0]),
        mat(1, 3, &[1.0, 2.0, 3.0]),
        mat(1, 1, &[1.0]),
        mat(1, 3, &[0.0, 0.0, 0.5]),
        None,
    )
    .unwrap();
    let ab = a.series(&b).unwrap();
    for s in POINTS {
        let want = b.evaluate(s).unwrap() * a.evaluate(s).unwrap();
        let got = ab.evaluate(s).unwrap();
        for j in 0..2 {
            assert_close(got[(0, j)], want[(0, j)], 1e-13, "MIMO series");
        }
    }
    assert!(matches!(
        b.series(&b),
        Err(StateSpaceError::Dimension { .. })
    ));
    assert!(matches!(
        a.parallel(&b),
        Err(StateSpaceError::Dimension { .. })
    ));
}

#[test]
fn append_is_block_diagonal() {
    let g1 = first_order(1.0, 2.0, 0.0);
    let g2 = first_order(5.0, -2.0, 1.0);
    let both = g1.append(&g2).unwrap();
    assert_eq!(both.inputs(), ["s0.u0", "s1.u0"]);
    for s in POINTS {
        let g = both.evaluate(s).unwrap();
        assert_close(g[(0, 0)], siso_at(&g1, s), 1e-15, "block 0");
        assert_close(g[(1, 1)], siso_at(&g2, s), 1e-15, "block 1");
        assert_eq!(g[(0, 1)], c64::new(0.0, 0.0));
        assert_eq!(g[(1, 0)], c64::new(0.0, 0.0));
    }
}

#[test]
fn connect_by_names_reproduces_feedback_and_series() {
    let plant = first_order(1.0, 3.0, 0.0)
        .with_input_names(&["u"])
        .unwrap()
        .with_output_names(&["y"])
        .unwrap();
    let ctrl = first_order(10.0, 20.0, 2.0)
        .with_input_names(&["e"])
        .unwrap()
        .with_output_names(&["uc"])
        .unwrap();
    // e = r − y, u = uc: y = PK/(1+PK) r.
    let closed = connect(
        &[plant.clone(), ctrl.clone()],
        &[("uc", "u"), ("-y", "e")],
        &["e"],
        &["y"],
    )
    .unwrap();
    let reference = ctrl
        .series(&plant)
        .unwrap()
        .feedback_neg(&scalar_gain(1.0))
        .unwrap();
    assert_eq!(closed.inputs(), ["e"]);
    assert_eq!(closed.outputs(), ["y"]);
    for s in POINTS {
        assert_close(
            siso_at(&closed, s),
            siso_at(&reference, s),
            1e-13,
            "connect feedback",
        );
    }
    // Series: same state order as `series`, so the matrices agree (the loop matrix I − D K is
    // unit lower triangular here and the solve is exact up to rounding).
    let chain = connect(
        &[ctrl.clone(), plant.clone()],
        &[("uc", "u")],
        &["e"],
        &["y"],
    )
    .unwrap();
    let ser = ctrl.series(&plant).unwrap();
    for (x, y) in [
        (chain.a(), ser.a()),
        (chain.b(), ser.b()),
        (chain.c(), ser.c()),
    ] {
        assert!((x - y).norm_max() <= 1e-14 * y.norm_max());
    }
    assert_eq!(chain.d()[(0, 0)], ser.d()[(0, 0)]);
}

#[test]
fn connect_reports_unknown_ambiguous_names_and_algebraic_loops() {
    let g = first_order(1.0, 1.0, 0.0);
    let err = connect(&[g.clone(), g.clone()], &[("y0", "u0")], &[], &[]).unwrap_err();
    assert_eq!(
        err,
        StateSpaceError::AmbiguousName {
            kind: SignalKind::Output,
            name: "y0".into(),
            systems: vec![0, 1]
        }
    );
    // Qualified names resolve: s0 feeds s1.
    let ok = connect(
        &[g.clone(), g.clone()],
        &[("s0.y0", "s1.u0")],
        &["s0.u0"],
        &["s1.y0"],
    )
    .unwrap();
    assert_close(
        siso_at(&ok, c64::new(0.0, 2.0)),
        1.0 / (c64::new(1.0, 2.0).powi(2)),
        1e-13,
        "qualified",
    );
    assert_eq!(ok.states(), ["s0.x0", "s1.x0"]);
    assert!(matches!(
        connect(std::slice::from_ref(&g), &[("zz", "u0")], &[], &[]),
        Err(StateSpaceError::UnknownName {
            kind: SignalKind::Output,
            ..
        })
    ));
    assert!(matches!(
        connect(std::slice::from_ref(&g), &[], &["s3.u0"], &[]),
        Err(StateSpaceError::UnknownName {
            kind: SignalKind::Input,
            ..
        })
    ));
    assert_eq!(
        connect(&[], &[], &[], &[]).unwrap_err(),
        StateSpaceError::NoSystems
    );
    // y = u + y (positive unity loop around a unit gain) has no solution.
    assert_eq!(
        connect(&[scalar_gain(1.0)], &[("y0", "u0")], &["u0"], &["y0"]).unwrap_err(),
        StateSpaceError::AlgebraicLoop
    );
    assert_eq!(
        scalar_gain(1.0)
            .feedback(&scalar_gain(1.0), 1.0)
            .unwrap_err(),
        StateSpaceError::AlgebraicLoop
    );
    // A solvable loop: 2/(1 + 2) = 2/3, to 2 ulp (one LU solve).
    let solved = scalar_gain(2.0).feedback_neg(&scalar_gain(1.0)).unwrap();
    assert!((solved.d()[(0, 0)] - 2.0 / 3.0).abs() <= 2.0 * f64::EPSILON);
}

#[test]
fn sample_times_must_agree_except_for_static_gains() {
    let cont = first_order(1.0, 1.0, 0.0);
    let disc = cont.c2d_zoh(0.1).unwrap();
    assert_eq!(
        cont.series(&disc).unwrap_err(),
        StateSpaceError::SampleTimeMismatch(None, Some(0.1))
    );
    let k = scalar_gain(2.0);
    assert_eq!(disc.series(&k).unwrap().dt(), Some(0.1));
    assert_eq!(k.parallel(&disc).unwrap().dt(), Some(0.1));
}

#[test]
fn zoh_of_first_order_matches_closed_form() {
    // ẋ = −a x + u: Φ = e^{−aT}, Γ = (1 − e^{−aT})/a = −expm1(−aT)/a. 1e-14 relative: the
    // augmented 2×2 exponential is computed to a few ulp (Padé branch, no squaring for aT ≤ 2).
    for (a, t) in [(3.0, 0.1), (0.5, 1e-3), (20.0, 0.05)] {
        let d = first_order(a, 1.0, 0.0).c2d_zoh(t).unwrap();
        let phi = (-a * t).exp();
        let gamma = -(-a * t).exp_m1() / a;
        assert!((d.a()[(0, 0)] - phi).abs() <= 1e-14 * phi, "Φ for a = {a}");
        assert!(
            (d.b()[(0, 0)] - gamma).abs() <= 1e-14 * gamma,
            "Γ for a = {a}"
        );
        assert_eq!(d.dt(), Some(t));
    }
    // Double integrator (A singular): Φ = [[1, T], [0, 1]], Γ = [T²/2; T], exact polynomial.
    let t = 0.01;
    let di = StateSpace::new(
        mat(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        mat(2, 1, &[0.0, 1.0]),
        mat(1, 2, &[1.0, 0.0]),
        mat(1, 1, &[0.0]),
        None,
    )
    .unwrap()
    .c2d_zoh(t)
    .unwrap();
    let want_a = mat(2, 2, &[1.0, t, 0.0, 1.0]);
    let want_b = mat(2, 1, &[t * t / 2.0, t]);
    assert!((di.a() - want_a.as_ref()).norm_max() <= 1e-15);
    assert!((di.b() - want_b.as_ref()).norm_max() <= 1e-15 * t);
    // Errors.
    assert_eq!(
        di.c2d_zoh(t).unwrap_err(),
        StateSpaceError::NotContinuous(t)
    );
    assert!(matches!(
        first_order(1.0, 1.0, 0.0).c2d_zoh(-1.0),
        Err(StateSpaceError::InvalidSampleTime(_))
    ));
}

#[test]
fn tustin_of_first_order_matches_bilinear_formula() {
    // G = c/(s + a) + d, s = (2/T)(z − 1)/(z + 1):
    //   A_d = (1 − aT/2)/(1 + aT/2), B_d = T/(1 + aT/2), C_d = c/(1 + aT/2), D_d = d + c B_d/2.
    let (a, c, d, t) = (4.0, 3.0, 0.5, 0.05);
    let g = first_order(a, c, d);
    let disc = g.c2d_tustin(t, None).unwrap();
    let den = 1.0 + a * t / 2.0;
    for (got, want) in [
        (disc.a()[(0, 0)], (1.0 - a * t / 2.0) / den),
        (disc.b()[(0, 0)], t / den),
        (disc.c()[(0, 0)], c / den),
        (disc.d()[(0, 0)], d + c * t / den / 2.0),
    ] {
        assert!((got - want).abs() <= 1e-15 * want.abs(), "{got} vs {want}");
    }
    let gs = |s: c64| c / (s + a) + d;
    for z in [
        c64::new(0.5, 0.2),
        c64::from_polar(1.0, 0.7),
        c64::new(-0.3, 1.5),
    ] {
        let s = (z - 1.0) / (z + 1.0) * (2.0 / t);
        assert_close(siso_at(&disc, z), gs(s), 1e-13, "G_d(z) = G(s(z))");
    }
    // Prewarping at ω_p makes G_d(e^{jω_p T}) = G(jω_p); without it they differ.
    let wp = 40.0;
    let warped = g.c2d_tustin(t, Some(wp)).unwrap();
    let z = c64::from_polar(1.0, wp * t);
    let exact = gs(c64::new(0.0, wp));
    assert_close(siso_at(&warped, z), exact, 1e-13, "prewarp");
    assert!((siso_at(&disc, z) - exact).norm() > 1e-3 * exact.norm());
    assert!(matches!(
        g.c2d_tustin(t, Some(100.0)),
        Err(StateSpaceError::InvalidFrequency(_))
    ));
    // 2/T is an eigenvalue of A: I − A T/2 singular.
    assert!(matches!(
        first_order(-2.0 / t, 1.0, 0.0).c2d_tustin(t, None),
        Err(StateSpaceError::Singular(_))
    ));
}
