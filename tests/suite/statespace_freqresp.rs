//! Frequency response (Hessenberg path) against a dense complex LU solve per frequency, and its
//! singular-point and phase handling. Also holds the one-off timing harness (`#[ignore]`).
//!
//! Tolerance `1e-10` relative per frequency (max-entry norm): both methods are backward stable,
//! so they differ by up to about `κ(sI − A) · ε`. The random system is well conditioned (seen:
//! 2e-15); the lightly damped chain has `κ ≈ 1e4..1e5` at its resonances (seen: 1.6e-12).

use std::time::Instant;

use ambrotor::statespace::{FrequencyResponse, StateSpace};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use rayon::prelude::*;

/// Deterministic uniform numbers in [−1, 1) (SplitMix64), so the tests need no `rand`.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn mat(&mut self, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| self.next())
    }
}

/// Random system; `A = R/√n − 1.2 I` puts the spectrum roughly in the disc |λ + 1.2| ≤ 1.
fn random_system(n: usize, m: usize, p: usize, seed: u64) -> StateSpace {
    let mut rng = Rng(seed);
    let scale = 1.0 / (n as f64).sqrt();
    let r = rng.mat(n, n);
    let a = Mat::from_fn(n, n, |i, j| {
        r[(i, j)] * scale - if i == j { 1.2 } else { 0.0 }
    });
    StateSpace::new(a, rng.mat(n, m), rng.mat(p, n), rng.mat(p, m), None).unwrap()
}

/// `G(s) = C (sI − A)⁻¹ B + D` by a dense complex LU (the reference).
fn dense_response(sys: &StateSpace, s: c64) -> Mat<c64> {
    let n = sys.nstates();
    let shifted = Mat::from_fn(n, n, |i, j| {
        let a = c64::new(-sys.a()[(i, j)], 0.0);
        if i == j {
            a + s
        } else {
            a
        }
    });
    let b = Mat::from_fn(n, sys.ninputs(), |i, j| c64::new(sys.b()[(i, j)], 0.0));
    let c = Mat::from_fn(sys.noutputs(), n, |i, j| c64::new(sys.c()[(i, j)], 0.0));
    let d = Mat::from_fn(sys.noutputs(), sys.ninputs(), |i, j| {
        c64::new(sys.d()[(i, j)], 0.0)
    });
    let x = shifted.partial_piv_lu().solve(&b);
    c * x + d
}

fn max_abs(m: &Mat<c64>) -> f64 {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)].norm())
        .fold(0.0, f64::max)
}

/// Largest per-frequency relative difference between `resp` and the dense reference.
fn worst_relative_error(sys: &StateSpace, resp: &FrequencyResponse) -> f64 {
    resp.omega
        .iter()
        .zip(&resp.data)
        .map(|(&w, g)| {
            let reference = dense_response(sys, c64::new(0.0, w));
            max_abs(&(g - &reference)) / max_abs(&reference)
        })
        .fold(0.0, f64::max)
}

fn logspace(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| lo * (hi / lo).powf(k as f64 / (count - 1) as f64))
        .collect()
}

/// Chain of `count` unit masses joined by springs `k` (the first also to ground), Rayleigh
/// damping `α I + β K` (ζ(ω) = α/(2ω) + βω/2): input force on mass 0, outputs the
/// displacements of mass 0 and of the last mass.
pub(crate) fn mass_spring_chain(count: usize, k: f64, alpha: f64, beta: f64) -> StateSpace {
    let n = 2 * count;
    let stiffness = |i: usize, j: usize| -> f64 {
        if i == j {
            if i + 1 == count {
                k
            } else {
                2.0 * k
            }
        } else if i.abs_diff(j) == 1 {
            -k
        } else {
            0.0
        }
    };
    let a = Mat::from_fn(n, n, |i, j| match (i < count, j < count) {
        (true, false) => f64::from(u8::from(j - count == i)),
        (false, true) => -stiffness(i - count, j),
        (false, false) => {
            -beta * stiffness(i - count, j - count) - if i == j { alpha } else { 0.0 }
        }
        _ => 0.0,
    });
    let b = Mat::from_fn(n, 1, |i, _| f64::from(u8::from(i == count)));
    let c = Mat::from_fn(2, n, |i, j| {
        f64::from(u8::from((i == 0 && j == 0) || (i == 1 && j == count - 1)))
    });
    StateSpace::new(a, b, c, Mat::zeros(2, 1), None).unwrap()
}

#[test]
fn random_mimo_40_states_matches_dense_lu() {
    let sys = random_system(40, 3, 2, 7);
    let omegas = logspace(1e-2, 1e3, 300);
    let resp = sys.freqresp(&omegas).unwrap();
    assert!(resp.singular.is_empty());
    assert_eq!((resp.data[0].nrows(), resp.data[0].ncols()), (2, 3));
    let err = worst_relative_error(&sys, &resp);
    eprintln!("worst relative error vs dense LU: {err:.2e}");
    assert!(err <= 1e-10, "worst relative error {err:e}");
}

#[test]
fn lightly_damped_chain_matches_dense_lu_at_resonances() {
    // k = 1: ω from 0.077 to 2 rad/s; α, β give ζ ≈ 2e-3 at both ends (poles 1.5e-4..4e-3 from
    // the axis), κ(jωI − A) ≈ ‖A‖/(ζω) ≲ 3e4 at the resonances. (With ζ ≈ 1e-6, κ ≈ 1e8, the
    // two methods were seen to differ by 9e-9: conditioning, not a defect of either.)
    let sys = mass_spring_chain(20, 1.0, 3e-4, 2e-3);
    // A grid plus the damped natural frequencies themselves (closest approach to the poles).
    let mut omegas = logspace(0.01, 10.0, 400);
    omegas.extend(
        sys.poles()
            .unwrap()
            .iter()
            .filter(|p| p.im > 0.0)
            .map(|p| p.im),
    );
    let resp = sys.freqresp(&omegas).unwrap();
    assert!(resp.singular.is_empty());
    let peak = resp.magnitude_db(0, 0).into_iter().fold(f64::MIN, f64::max);
    assert!(
        peak > 30.0,
        "resonance peaks should be sharp, got {peak} dB"
    );
    let err = worst_relative_error(&sys, &resp);
    eprintln!("worst relative error vs dense LU: {err:.2e}");
    assert!(err <= 1e-10, "worst relative error {err:e}");
}

#[test]
fn pole_on_the_axis_is_flagged_not_an_error() {
    // Undamped oscillator ẍ = −x + u: poles ±j, G(jω) = 1/(1 − ω²).
    let sys = StateSpace::new(
        Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-1.0, 0.0]][i][j]),
        Mat::from_fn(2, 1, |i, _| i as f64),
        Mat::from_fn(1, 2, |_, j| f64::from(u8::from(j == 0))),
        Mat::zeros(1, 1),
        None,
    )
    .unwrap();
    let resp = sys.freqresp(&[0.5, 1.0, 2.0]).unwrap();
    assert_eq!(resp.singular, vec![1]);
    assert!(resp.data[1][(0, 0)].re.is_nan());
    for k in [0, 2] {
        let w: f64 = resp.omega[k];
        let want = 1.0 / (1.0 - w * w);
        assert!((resp.data[k][(0, 0)] - want).norm() <= 1e-15 * want.abs());
    }
    assert!(sys.evaluate(c64::new(0.0, 1.0)).is_err());
    assert!(sys.freqresp(&[f64::NAN]).is_err());
}

#[test]
fn phase_is_unwrapped_and_magnitude_in_db() {
    // 1/(s+1)³: phase −3 atan ω goes below −180°; |G| = (1 + ω²)^(−3/2). 1e-10 absolute in
    // degrees and dB (the closed forms and the response agree to ~1e-14 relative).
    let g = StateSpace::new(
        Mat::from_fn(3, 3, |i, j| match (i, j) {
            _ if i == j => -1.0,
            _ if j == i + 1 => 1.0,
            _ => 0.0,
        }),
        Mat::from_fn(3, 1, |i, _| f64::from(u8::from(i == 2))),
        Mat::from_fn(1, 3, |_, j| f64::from(u8::from(j == 0))),
        Mat::zeros(1, 1),
        None,
    )
    .unwrap();
    let omegas = logspace(0.01, 1e3, 200);
    let resp = g.freqresp(&omegas).unwrap();
    let phase = resp.phase_deg(0, 0);
    let mag = resp.magnitude_db(0, 0);
    for ((w, ph), db) in omegas.iter().zip(&phase).zip(&mag) {
        assert!(
            (ph + 3.0 * w.atan().to_degrees()).abs() <= 1e-10,
            "phase at {w}: {ph}"
        );
        assert!(
            (db + 30.0 * (1.0 + w * w).log10()).abs() <= 1e-10,
            "dB at {w}: {db}"
        );
    }
    assert!(phase.last().unwrap() < &-260.0);
}

#[test]
fn discrete_response_uses_unit_circle() {
    // ZOH of 1/(s + a): G_d(z) = Γ/(z − Φ) at z = e^{jωT}; 1e-13 relative (a few operations).
    let (a, t) = (2.0, 0.05);
    let cont = StateSpace::new(
        Mat::from_fn(1, 1, |_, _| -a),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 1),
        None,
    )
    .unwrap();
    let disc = cont.c2d_zoh(t).unwrap();
    let (phi, gamma) = (disc.a()[(0, 0)], disc.b()[(0, 0)]);
    let omegas = [0.1, 1.0, 10.0, 60.0];
    let resp = disc.freqresp(&omegas).unwrap();
    for (w, g) in omegas.iter().zip(resp.siso(0, 0)) {
        let want = gamma / (c64::from_polar(1.0, w * t) - phi);
        assert!((g - want).norm() <= 1e-13 * want.norm());
    }
}

fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

/// One-off measurement, not a regression test:
/// `cargo test --test statespace_freqresp -- --ignored --nocapture measure_freqresp`.
/// Both paths run over the frequencies in parallel with rayon; faer is set to `Par::Seq` so
/// the dense LU path does not nest threads. Fails if the two paths disagree beyond 1e-8.
#[test]
#[ignore = "timing harness; run on demand"]
fn measure_freqresp_hessenberg_vs_dense() {
    faer::set_global_parallelism(faer::Par::Seq);
    for (n, count, runs) in [(16, 10_000, 7), (400, 1_000, 3)] {
        let sys = random_system(n, 1, 1, 11);
        let omegas = logspace(1e-2, 1e3, count);
        let mut fast = None;
        let t_fast = median_seconds(runs, || fast = Some(sys.freqresp(&omegas).unwrap()));
        let mut dense = Vec::new();
        let t_dense = median_seconds(runs, || {
            dense = omegas
                .par_iter()
                .map(|&w| dense_response(&sys, c64::new(0.0, w)))
                .collect();
        });
        let fast = fast.unwrap();
        let err = fast
            .data
            .iter()
            .zip(&dense)
            .map(|(g, r)| max_abs(&(g - r)) / max_abs(r))
            .fold(0.0, f64::max);
        println!(
            "n = {n:4}, {count:6} frequencies: Hessenberg {:9.3} ms, dense LU {:9.3} ms, \
             ratio {:6.1}, max rel diff {err:.1e} (median of {runs}, {} rayon threads)",
            t_fast * 1e3,
            t_dense * 1e3,
            t_dense / t_fast,
            rayon::current_num_threads()
        );
        assert!(err <= 1e-8);
    }
}
