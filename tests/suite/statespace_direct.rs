//! The transfer matrix at a single point by one balanced LU solve (`StateSpace::evaluate`, and
//! `PreparedResponse::freqresp` at one frequency before any grid), against the closed form of a
//! stiff AMB-like mass and against the Hessenberg route on a grid.
//!
//! Tolerances: both routes are backward stable, so each is within about `κ(sI − A) ε` of the
//! exact value. The mass (k = 1e7 N/m next to 1 m displacements: the scaling balancing exists
//! for) has `κ ≈ 1/(2ζ) ≈ 90` at its resonance, so 1e-12 against its closed form leaves two
//! orders of room. The lightly damped chain has `κ ≈ 3e4` at its resonances: 1e-10 between the
//! two routes, as in `statespace_freqresp`.

use ambrotor::statespace::{PreparedResponse, StateSpace};
use faer::{c64, Mat};

/// `m ẍ + c ẋ + k x = f`, output `x`: `G(s) = 1/(m s² + c s + k)`.
fn stiff_mass(m: f64, c: f64, k: f64) -> StateSpace {
    StateSpace::new(
        Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-k / m, -c / m]][i][j]),
        Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 / m } else { 0.0 }),
        Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
        Mat::zeros(1, 1),
        None,
    )
    .unwrap()
}

#[test]
fn one_point_equals_the_closed_form_of_a_stiff_mass() {
    let (m, c, k) = (2.0, 50.0, 1e7);
    let sys = stiff_mass(m, c, k);
    let wn = (k / m).sqrt();
    for w in [0.0, 0.3 * wn, 0.999 * wn, wn, 1.001 * wn, 7.0 * wn] {
        let s = c64::new(0.0, w);
        let want = c64::new(1.0, 0.0) / (s * s * m + s * c + k);
        let got = sys.evaluate(s).unwrap()[(0, 0)];
        assert!(
            (got - want).norm() <= 1e-12 * want.norm(),
            "ω = {w}: {got} vs {want}"
        );
        let once = PreparedResponse::new(&sys).freqresp(&[w]).unwrap();
        assert!(once.singular.is_empty());
        let g = once.data[0][(0, 0)];
        assert!((g - want).norm() <= 1e-12 * want.norm(), "ω = {w}: {g}");
    }
}

#[test]
fn one_point_before_a_grid_agrees_with_the_grid() {
    // Twenty unit masses in a chain, springs 1, Rayleigh damping ζ ≈ 2e-3 (the chain of
    // `statespace_freqresp`), force on the first, displacements of the first and the last.
    let sys = crate::statespace_freqresp::mass_spring_chain(20, 1.0, 3e-4, 2e-3);
    let resonances: Vec<f64> = sys
        .poles()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.im)
        .collect();
    let grid = PreparedResponse::new(&sys).freqresp(&resonances).unwrap();
    let mut worst = 0.0f64;
    for (k, &w) in resonances.iter().enumerate() {
        let once = PreparedResponse::new(&sys).freqresp(&[w]).unwrap().data[0].clone();
        let direct = sys.evaluate(c64::new(0.0, w)).unwrap();
        let reference = &grid.data[k];
        let size = (0..2).map(|i| reference[(i, 0)].norm()).fold(0.0, f64::max);
        for g in [&once, &direct] {
            let diff = (0..2)
                .map(|i| (g[(i, 0)] - reference[(i, 0)]).norm())
                .fold(0.0, f64::max);
            worst = worst.max(diff / size);
        }
    }
    eprintln!("worst relative difference, one point vs grid: {worst:.2e}");
    assert!(worst <= 1e-10, "{worst:e}");
}

#[test]
fn a_pole_at_one_point_is_flagged() {
    // Undamped: a pole at ±j ω_n exactly, so `jω_n I − A` is singular to working precision.
    let sys = stiff_mass(1.0, 0.0, 4.0);
    assert!(sys.evaluate(c64::new(0.0, 2.0)).is_err());
    let once = PreparedResponse::new(&sys).freqresp(&[2.0]).unwrap();
    assert_eq!(once.singular, vec![0]);
    assert!(once.data[0][(0, 0)].re.is_nan());
}
