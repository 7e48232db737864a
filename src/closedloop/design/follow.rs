//! Following closed-loop poles from one speed of a Campbell grid to the next.
//!
//! A pole is a point `s = −ζ ω_n + j ω_d` of the complex plane (`ω_d = 2π f` its damped
//! frequency, `ω_n = ω_d / √(1 − ζ²)`): two poles of neighbouring speeds are one pole followed
//! when they are near in the plane, damping included (a heavily damped controller pole and a
//! lightly damped rotor pole of the same frequency are far apart). The pairing is one-to-one:
//! the candidate pairs are taken nearest first, each pole of the second speed gets at most one
//! pole of the first, and each pole of the first continues into at most its capacity of the
//! second (one; two for a repeated pole at rest, whose x and y copies split into a forward and
//! a backward branch as the rotor spins). No pole is then followed twice, so no crossing of
//! 1× is found twice; two distinct poles that cross a fraction of a hertz apart are two. A pole
//! is not followed into one beyond its reach ([`REACH`]): a pole that appears (a real pole of
//! the controller turned oscillating by the spin) continues no pole of the speed before.

use faer::c64;
use std::f64::consts::PI;

/// The pole of damped frequency `frequency_hz` and damping ratio `damping_ratio` in the
/// complex plane, rad/s (module doc; `|ζ|` held below 1 so an overdamped label stays finite).
pub fn s_plane(frequency_hz: f64, damping_ratio: f64) -> c64 {
    let wd = 2.0 * PI * frequency_hz;
    let z = damping_ratio.clamp(-0.999_999, 0.999_999);
    let wn = wd / (1.0 - z * z).sqrt();
    c64::new(-z * wn, wd)
}

/// A pole moves in the complex plane at most this many times `2π` times the change of speed
/// (the forward whirl of a thin disc rises at twice the speed; the loop's gains change more
/// slowly): two poles of neighbouring speeds farther apart than this are not one pole.
pub const REACH: f64 = 3.0;

/// Whether a pole at `a` may be the pole at `b` a speed step `step_hz` later ([`REACH`]).
pub fn within_reach(a: c64, b: c64, step_hz: f64) -> bool {
    (a - b).norm() <= 2.0 * PI * REACH * step_hz.abs()
}

/// A candidate pair's rank: its tier first (0: the labels agree; 1: they differ), then its
/// distance in the plane.
pub type PairKey = (u8, f64);

/// The one-to-one pairs `(i, j)` of `n0` poles of one speed and `n1` of the next (module doc):
/// the candidates (`key(i, j)`, None where `i` cannot continue into `j`) taken in increasing
/// key, pole `i` in at most `capacity[i]` pairs, pole `j` in at most one.
pub fn one_to_one(
    n0: usize,
    n1: usize,
    capacity: &[usize],
    key: impl Fn(usize, usize) -> Option<PairKey>,
) -> Vec<(usize, usize)> {
    let mut candidates: Vec<(PairKey, usize, usize)> = (0..n0)
        .flat_map(|i| (0..n1).map(move |j| (i, j)))
        .filter_map(|(i, j)| key(i, j).map(|k| (k, i, j)))
        .collect();
    candidates.sort_by(|a, b| a.0 .0.cmp(&b.0 .0).then(a.0 .1.total_cmp(&b.0 .1)));
    let mut left = capacity.to_vec();
    let mut taken = vec![false; n1];
    let mut out = Vec::new();
    for (_, i, j) in candidates {
        if left[i] > 0 && !taken[j] {
            left[i] -= 1;
            taken[j] = true;
            out.push((i, j));
        }
    }
    out.sort_unstable();
    out
}

/// The poles at rest `s` (complex plane) once each, with their capacity: the copies of a
/// repeated pole (within 1e-6 of its modulus) are one pole that continues into two branches.
pub fn at_rest(s: &[c64]) -> (Vec<usize>, Vec<usize>) {
    let mut kept: Vec<usize> = Vec::new();
    for (i, p) in s.iter().enumerate() {
        if !kept.iter().any(|&k| (s[k] - p).norm() <= 1e-6 * p.norm()) {
            kept.push(i);
        }
    }
    let capacity = vec![2; kept.len()];
    (kept, capacity)
}

/// The regula falsi with the Illinois modification on `g(Ω) = f(Ω) − Ω` of one pole between
/// speeds where `g` changes sign: the bracket's two ends (speed, `g`), and the weight that
/// halves the `g` of an end kept twice in a row (so the method converges superlinearly even
/// when one end lies far from the root).
#[derive(Clone, Copy, Debug)]
pub struct Falsi {
    pub ends: [(f64, f64); 2],
    weights: [f64; 2],
    last: Option<usize>,
}

impl Falsi {
    /// The bracket `(s_0, g_0 > 0)`, `(s_1, g_1 ≤ 0)`.
    pub fn new(ends: [(f64, f64); 2]) -> Self {
        Self {
            ends,
            weights: [1.0; 2],
            last: None,
        }
    }

    /// The next estimate of the root and its place `t` in `[0, 1]` between the ends.
    pub fn next(&self) -> (f64, f64) {
        let [(s0, g0), (s1, g1)] = self.ends;
        let (w0, w1) = (g0 * self.weights[0], g1 * self.weights[1]);
        let t = if w0 == w1 { 0.5 } else { w0 / (w0 - w1) };
        (s0 + t * (s1 - s0), t)
    }

    /// The bracket after `g(s)` was found: `s` replaces the end of the same sign.
    pub fn update(&mut self, s: f64, g: f64) {
        let side = if g > 0.0 { 0 } else { 1 };
        self.ends[side] = (s, g);
        self.weights[side] = 1.0;
        if self.last == Some(side) {
            self.weights[1 - side] *= 0.5;
        }
        self.last = Some(side);
    }
}
