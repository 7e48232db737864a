//! Riccati and Lyapunov solvers on random, badly scaled and reference (scipy) problems, and their
//! typed errors. Residuals here are recomputed independently of the library's own figure.

use ambrotor::linalg::balance::balanced_eigenvalues;
use ambrotor::linalg::care::Care;
use ambrotor::linalg::lyapunov::{controllability_gramian, solve_lyapunov};
use ambrotor::linalg::{CareError, LinalgError};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};

/// SplitMix64: a seeded generator so that every run sees the same matrices.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn mat(&mut self, rows: usize, cols: usize) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| self.uniform())
    }
}

/// ‖Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q‖_F / ‖Q‖_F, computed from scratch.
fn care_residual(
    a: MatRef<f64>,
    b: MatRef<f64>,
    q: MatRef<f64>,
    r: MatRef<f64>,
    x: &Mat<f64>,
) -> f64 {
    let rinv_bt = r.llt(Side::Lower).unwrap().solve(b.transpose());
    let res = a.transpose() * x + x * a - x * b * rinv_bt * x + q;
    res.norm_l2() / q.norm_l2()
}

/// Largest real part of the eigenvalues of A − B K.
fn closed_loop_abscissa(a: MatRef<f64>, b: MatRef<f64>, k: &Mat<f64>) -> f64 {
    let closed = a - b * k;
    balanced_eigenvalues(closed.as_ref())
        .unwrap()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Asserts the properties every solution must have: residual (library and recomputed) below
/// `tol`, A − B K strictly stable, X symmetric and positive semi-definite.
fn assert_solution(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, care: &Care, tol: f64) {
    let own = care_residual(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &care.x);
    assert!(care.residual < tol, "reported residual {:e}", care.residual);
    assert!(own < tol, "recomputed residual {own:e}");
    let abscissa = closed_loop_abscissa(a.as_ref(), b.as_ref(), &care.k);
    assert!(
        abscissa < 0.0,
        "closed loop not stable: max Re λ = {abscissa:e}"
    );
    assert_eq!(
        care.x,
        care.x.transpose().to_owned(),
        "X not exactly symmetric"
    );
    let ev = care.x.self_adjoint_eigenvalues(Side::Lower).unwrap();
    let max = ev.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(ev.iter().all(|&e| e >= -1e-10 * max), "X not PSD: {ev:?}");
}

/// A random stabilisable, detectable problem: A with spectrum in a unit disc centred at −0.3
/// (about a third of the eigenvalues unstable), m = n/4 inputs, Q = Cᵀ C of rank n/2,
/// R = Mᵀ M + I.
fn random_problem(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let mut rng = Rng(seed);
    let (m, p) = ((n / 4).max(1), (n / 2).max(1));
    let scale = (3.0 / n as f64).sqrt();
    let a = Mat::from_fn(n, n, |i, j| {
        scale * rng.uniform() - if i == j { 0.3 } else { 0.0 }
    });
    let b = rng.mat(n, m);
    let c = rng.mat(p, n);
    let q = c.transpose() * &c;
    let q = Mat::from_fn(n, n, |i, j| 0.5 * (q[(i, j)] + q[(j, i)]));
    let mm = rng.mat(m, m);
    let r = mm.transpose() * &mm + Mat::<f64>::identity(m, m);
    let r = Mat::from_fn(m, m, |i, j| 0.5 * (r[(i, j)] + r[(j, i)]));
    (a, b, q, r)
}

#[test]
fn random_systems_5_50_200() {
    // Tolerance 1e-10 on the relative residual: the brief's target; after Newton–Kleinman the
    // residual is at rounding level (~1e-14) for these well-conditioned problems, so 1e-10
    // fails only on a real loss of accuracy.
    for (n, seed) in [(5, 1), (50, 2), (200, 3)] {
        let (a, b, q, r) = random_problem(n, seed);
        let unstable = balanced_eigenvalues(a.as_ref())
            .unwrap()
            .iter()
            .filter(|l| l.re > 0.0)
            .count();
        assert!(unstable > 0, "n = {n}: open loop should be unstable");
        let care = Care::solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        assert_solution(&a, &b, &q, &r, &care, 1e-10);
    }
}

/// An AMB-like plant in SI units: `masses` lumped masses (0.2 … 40 kg) on a chain of springs
/// 1e5 … 1e7 N/m with light damping, magnetic bearings at both ends with negative stiffness
/// −2e6 N/m (open-loop unstable) and force/current gain 100 N/A. State [q (m); q̇ (m/s)],
/// inputs in A. Q weights displacements as (1/1e-6 m)² = 1e12 and velocities as 1e6, R = I.
fn amb_plant(masses: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = 2 * masses;
    let mass: Vec<f64> = (0..masses)
        .map(|i| 0.2 * 200f64.powf(((i * 7) % masses) as f64 / (masses - 1) as f64))
        .collect();
    let mut k = Mat::<f64>::zeros(masses, masses);
    for i in 0..masses - 1 {
        let s = 1e5 * 100f64.powf(((i * 3) % (masses - 1)) as f64 / (masses - 2).max(1) as f64);
        k[(i, i)] += s;
        k[(i + 1, i + 1)] += s;
        k[(i, i + 1)] -= s;
        k[(i + 1, i)] -= s;
    }
    let bearings = [0, masses - 1];
    for &i in &bearings {
        k[(i, i)] -= 2e6;
    }
    let a = Mat::from_fn(n, n, |i, j| match (i < masses, j < masses) {
        (true, false) => {
            if i == j - masses {
                1.0
            } else {
                0.0
            }
        }
        (false, true) => -k[(i - masses, j)] / mass[i - masses],
        // Damping 1e-4 s × stiffness (stiffness-proportional).
        (false, false) => -1e-4 * k[(i - masses, j - masses)].max(0.0) / mass[i - masses],
        (true, true) => 0.0,
    });
    let b = Mat::from_fn(n, 2, |i, j| {
        if i >= masses && i - masses == bearings[j] {
            100.0 / mass[i - masses]
        } else {
            0.0
        }
    });
    let q = Mat::from_fn(n, n, |i, j| {
        if i != j {
            0.0
        } else if i < masses {
            1e12
        } else {
            1e6
        }
    });
    (a, b, q, Mat::<f64>::identity(2, 2))
}

#[test]
fn badly_scaled_amb_plant() {
    // Tolerance 1e-10 relative residual, as for the random systems: the state/input/solution
    // scaling makes this plant as benign as they are (reached: ~3e-15). Measured once with the
    // scaling switched off: the sign function then miscounts the stable eigenvalues and the
    // solver fails, and scipy with balanced=False returns a non-stabilising X (residual 1e2).
    let (a, b, q, r) = amb_plant(8);
    let unstable = balanced_eigenvalues(a.as_ref())
        .unwrap()
        .iter()
        .filter(|l| l.re > 0.0)
        .count();
    assert!(unstable > 0, "plant should be open-loop unstable");
    let care = Care::solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    assert_solution(&a, &b, &q, &r, &care, 1e-10);
}

fn json_mat(v: &serde_json::Value) -> Mat<f64> {
    let rows = v.as_array().unwrap();
    let cols = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    Mat::from_fn(rows.len(), cols, |i, j| rows[i][j].as_f64().unwrap())
}

#[test]
fn matches_scipy_solve_continuous_are() {
    // Fixtures written by tests/fixtures/care/generate.py with scipy.linalg.solve_continuous_are.
    // Tolerance 1e-10 on ‖X − X_scipy‖_F / ‖X_scipy‖_F: both solvers reach residuals ~1e-15 and
    // these problems have Riccati condition numbers below 1e3, so the two X agree to ~1e-12;
    // 1e-10 still catches any wrong digit that matters.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/care");
    let mut count = 0;
    for name in ["unstable4.json", "coupled6.json", "lightly_damped8.json"] {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let f: serde_json::Value = serde_json::from_str(&text).unwrap();
        let (a, b, q, r, x_ref) = (
            json_mat(&f["a"]),
            json_mat(&f["b"]),
            json_mat(&f["q"]),
            json_mat(&f["r"]),
            json_mat(&f["x"]),
        );
        let care = Care::solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let diff = (&care.x - &x_ref).norm_l2() / x_ref.norm_l2();
        assert!(diff < 1e-10, "{name}: ‖X − X_scipy‖/‖X_scipy‖ = {diff:e}");
        assert_solution(&a, &b, &q, &r, &care, 1e-12);
        count += 1;
    }
    assert_eq!(count, 3);
}

fn m<const R: usize, const C: usize>(rows: [[f64; C]; R]) -> Mat<f64> {
    Mat::from_fn(R, C, |i, j| rows[i][j])
}

#[test]
fn unstabilisable_pair_is_reported_with_its_mode() {
    // Mode +1 has no input: (A, B) is not stabilisable; the PBH test names λ = 1 (to 1e-12).
    let a = m([[1.0, 0.0], [0.0, -1.0]]);
    let b = m([[0.0], [1.0]]);
    let err = Care::solve(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        m([[1.0]]).as_ref(),
    )
    .unwrap_err();
    match err {
        CareError::Unstabilisable { eigenvalue } => {
            assert!((eigenvalue.re - 1.0).abs() < 1e-12 && eigenvalue.im.abs() < 1e-12)
        }
        other => panic!("expected Unstabilisable, got {other:?}"),
    }
}

#[test]
fn undetectable_pair_is_reported_with_its_mode() {
    // Undamped oscillator (λ = ±i) with Q = 0: the mode is unobservable on the imaginary axis,
    // so the Hamiltonian has eigenvalues ±i. The PBH test names λ = i (to 1e-12).
    let a = m([[0.0, 1.0], [-1.0, 0.0]]);
    let b = m([[0.0], [1.0]]);
    let err = Care::solve(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::zeros(2, 2).as_ref(),
        m([[1.0]]).as_ref(),
    )
    .unwrap_err();
    match err {
        CareError::Undetectable { eigenvalue } => {
            assert!(eigenvalue.re.abs() < 1e-12 && (eigenvalue.im - 1.0).abs() < 1e-12)
        }
        other => panic!("expected Undetectable, got {other:?}"),
    }
}

#[test]
fn bad_weights_and_inputs_are_typed_errors() {
    let a = m([[0.0, 1.0], [0.0, 0.0]]);
    let b = m([[0.0], [1.0]]);
    let q = Mat::<f64>::identity(2, 2);
    let solve = |a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>| {
        Care::solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
    };
    assert_eq!(
        solve(&a, &b, &q, &m([[-1.0]])).unwrap_err(),
        CareError::RNotPositiveDefinite
    );
    let b2 = m([[0.0, 1.0], [1.0, 0.0]]);
    assert_eq!(
        solve(&a, &b2, &q, &m([[1.0, 2.0], [2.0, 1.0]])).unwrap_err(),
        CareError::RNotPositiveDefinite
    );
    assert!(matches!(
        solve(&a, &b, &m([[1.0, 0.0], [0.0, -1.0]]), &m([[1.0]])),
        Err(CareError::QNotPsd { .. })
    ));
    let mut nan = a.clone();
    nan[(1, 0)] = f64::NAN;
    assert_eq!(
        solve(&nan, &b, &q, &m([[1.0]])).unwrap_err(),
        CareError::Linalg(LinalgError::NonFinite { what: "A" })
    );
    let mut inf = b.clone();
    inf[(0, 0)] = f64::INFINITY;
    assert_eq!(
        solve(&a, &inf, &q, &m([[1.0]])).unwrap_err(),
        CareError::Linalg(LinalgError::NonFinite { what: "B" })
    );
    assert!(matches!(
        solve(&a, &b, &q, &Mat::<f64>::identity(2, 2)),
        Err(CareError::Linalg(LinalgError::DimensionMismatch {
            what: "R",
            ..
        }))
    ));
    assert!(matches!(
        solve(&a, &b, &m([[1.0, 1.0], [0.0, 1.0]]), &m([[1.0]])),
        Err(CareError::Linalg(LinalgError::NotSymmetric {
            what: "Q",
            ..
        }))
    ));
}

#[test]
fn lyapunov_random_stable_systems() {
    // Aᵀ X + X A + Q = 0 for A shifted to be stable (spectral abscissa ≈ −0.2). Tolerance 1e-11
    // on ‖res‖_F / (2‖A‖_F‖X‖_F + ‖Q‖_F): the sign iteration is not backward stable in theory but
    // reaches ~1e-14 here; the Lyapunov condition numbers of these A are below 1e3.
    for (n, seed) in [(10, 11), (60, 12), (150, 13)] {
        let mut rng = Rng(seed);
        let scale = (3.0 / n as f64).sqrt();
        let a = Mat::from_fn(n, n, |i, j| {
            scale * rng.uniform() - if i == j { 1.2 } else { 0.0 }
        });
        let c = rng.mat(n, n);
        let q = c.transpose() * &c;
        let q = Mat::from_fn(n, n, |i, j| 0.5 * (q[(i, j)] + q[(j, i)]));
        let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
        let res = a.transpose() * &x + &x * &a + &q;
        let rel = res.norm_l2() / (2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2());
        assert!(rel < 1e-11, "n = {n}: relative residual {rel:e}");
        // Gramian of (A, B): A W + W Aᵀ + B Bᵀ = 0, same tolerance.
        let bm = rng.mat(n, 3);
        let w = controllability_gramian(a.as_ref(), bm.as_ref()).unwrap();
        let res = &a * &w + &w * a.transpose() + &bm * bm.transpose();
        let rel =
            res.norm_l2() / (2.0 * a.norm_l2() * w.norm_l2() + (&bm * bm.transpose()).norm_l2());
        assert!(rel < 1e-11, "n = {n}: Gramian relative residual {rel:e}");
    }
}
