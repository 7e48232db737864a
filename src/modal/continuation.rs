//! The roots along the speed axis by continuation: each root at a speed is the start of Newton's
//! method (`refine.rs`) at the next, from its frequency extrapolated over the last four speeds
//! (the cubic through them, `ω(Ω) ≈ Σ_a ω_a Π_{b≠a} (Ω − Ω_b)/(Ω_a − Ω_b)`; lower degree over
//! fewer at the start) and its vector, so that a speed costs about one banded factorisation a
//! root instead of a dense eigen-solve; following a root from speed to speed is also its
//! tracking.
//!
//! Conservative rotors only (no damping, symmetric supports), where the symmetric form of
//! `Q(ω)` has an inertia that counts the roots: the number of roots in `(0, ω)` (plane form: per
//! whirl direction, `ω < 0` backward) is the number of negative pivots of `Q(ω)` (each root twice
//! in the Hermitian form of both planes, each once). This holds because `μ(ω)`, the eigenvalue of `Q(ω)` through
//! zero at a root, has `dμ/dω = −k/ω − ω m < 0` there (`k = vᴴ K v ≥ 0`, `m = vᴴ M v > 0`, from
//! `vᴴ Q v = 0`; plane form backward: `d/d|ω|` of it `= −Ω vᵀ G_p v − 2 |ω| m < 0`, `G_p ⪰ 0`), so
//! every crossing adds one negative pivot. At each speed the followed roots are checked against
//! that count between the cut-off and the highest wanted root; a mismatch (a root entering the
//! window from above, a jump to a neighbour), a failed Newton run or an untrusted factorisation
//! re-seeds that speed from the reduced rotor's eigenvalues. Other rotors are solved speed by
//! speed ([`ReducedRotor::roots`]).

use super::basis::ModalError;
use super::refine::{Refiner, Root, Seeded};
use super::solver::{ReducedRotor, Whirl};
use crate::fe::FeModel;
use faer::c64;
use rayon::prelude::*;
use std::f64::consts::PI;

mod along;

/// Roots followed beyond the wanted ones (a crossing inside the window keeps them all).
const SPARE: usize = 2;

/// A followed root: `(speed, signed frequency)` (rad/s) at up to the last three speeds, the
/// latest last, and its vector.
pub(super) struct Followed {
    pub(super) history: Vec<(f64, f64)>,
    pub(super) x: Vec<c64>,
}

impl Followed {
    /// The root at `speed` with signed frequency `w` and vector `x`, after `history`.
    pub(super) fn at(mut history: Vec<(f64, f64)>, speed: f64, w: f64, x: Vec<c64>) -> Self {
        if history.len() == HISTORY {
            history.remove(0);
        }
        history.push((speed, w));
        Self { history, x }
    }

    /// The latest signed frequency.
    pub(super) fn w(&self) -> f64 {
        self.history.last().map_or(0.0, |h| h.1)
    }

    /// The frequency at `speed` extrapolated by the polynomial (Lagrange) through the history.
    pub(super) fn predict(&self, speed: f64) -> f64 {
        lagrange(&self.history, speed)
    }

    /// As [`Followed::predict`] for a root about proportional to the speed (a rigid-body
    /// whirl, `ω ≈ Ω I_p / I_d`): `Ω` times the extrapolated `ω / Ω` (plain extrapolation when
    /// the history holds a zero speed).
    pub(super) fn predict_proportional(&self, speed: f64) -> f64 {
        if self.history.iter().any(|h| h.0 == 0.0) {
            return self.predict(speed);
        }
        let ratios: Vec<(f64, f64)> = self.history.iter().map(|h| (h.0, h.1 / h.0)).collect();
        speed * lagrange(&ratios, speed)
    }
}

/// The polynomial through the points `h` (Lagrange form) at `x`.
fn lagrange(h: &[(f64, f64)], x: f64) -> f64 {
    (0..h.len())
        .map(|a| {
            let basis: f64 = (0..h.len())
                .filter(|&b| b != a)
                .map(|b| (x - h[b].0) / (h[a].0 - h[b].0))
                .product();
            basis * h[a].1
        })
        .sum()
}

/// Speeds of history kept per followed root (4: cubic extrapolation; against the quadratic it
/// cuts ross_example's Campbell, 101 speeds, from 2101 to 1933 factorisations).
const HISTORY: usize = 4;

impl ReducedRotor {
    /// [`ReducedRotor::roots`] at each of `speeds_rad_s` (increasing): by continuation for a
    /// conservative rotor (module doc), speed by speed (in parallel) otherwise.
    pub fn roots_along(
        &self,
        model: &FeModel,
        speeds_rad_s: &[f64],
        count: usize,
        min_frequency_hz: f64,
    ) -> Result<Vec<Vec<Root>>, ModalError> {
        if speeds_rad_s
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(ModalError::SpeedsNotIncreasing);
        }
        if !self.is_conservative() {
            return speeds_rad_s
                .par_iter()
                .map(|&s| self.roots(model, s, count, min_frequency_hz))
                .collect();
        }
        let mut out = Vec::with_capacity(speeds_rad_s.len());
        let mut followed: Vec<Followed> = Vec::new();
        let mut refiner = Refiner::new(self, model)?;
        for (k, &speed) in speeds_rad_s.iter().enumerate() {
            refiner.set_speed(speed);
            let (roots, signed, fresh) =
                match follow(&refiner, &followed, speed, count, min_frequency_hz) {
                    Some((r, w)) => (r, w, false),
                    None => {
                        // Vectors only where a next speed follows them.
                        let vectors = k + 1 < speeds_rad_s.len();
                        let seeded =
                            refiner.seed(self, count + SPARE, min_frequency_hz, vectors)?;
                        let signed = signed_of(&refiner, &seeded);
                        (seeded, signed, true)
                    }
                };
            // Kept in the followed order (so that the extrapolation pairs the same root).
            let mut next: Vec<Followed> = Vec::with_capacity(roots.len());
            for (i, ((_, x), &w)) in roots.iter().zip(&signed).enumerate() {
                match x {
                    Some(x) => {
                        let history = if fresh {
                            Vec::with_capacity(HISTORY)
                        } else {
                            std::mem::take(&mut followed[i].history)
                        };
                        next.push(Followed::at(history, speed, w, x.clone()));
                    }
                    None => {
                        next.clear(); // a root without a vector: re-seed at the next speed
                        break;
                    }
                }
            }
            followed = next;
            let mut roots: Vec<Root> = roots.into_iter().map(|(r, _)| r).collect();
            roots.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
            roots.retain(|r| r.frequency_hz >= min_frequency_hz);
            roots.truncate(count);
            out.push(roots);
        }
        Ok(out)
    }
}

/// The signed frequencies of roots (negative: backward whirl in the plane form).
fn signed_of(refiner: &Refiner, roots: &[Seeded]) -> Vec<f64> {
    let plane = refiner.sym.as_ref().is_some_and(|p| !p.is_both_planes());
    roots
        .iter()
        .map(|(r, _)| {
            let w = r.eigenvalue.im;
            if plane && r.whirl == Some(Whirl::Backward) {
                -w
            } else {
                w
            }
        })
        .collect()
}

/// The followed roots at the next speed, in the order of `followed`, with their signed
/// frequencies; None when a root is lost or the inertia count disagrees.
fn follow(
    refiner: &Refiner,
    followed: &[Followed],
    speed: f64,
    count: usize,
    min_frequency_hz: f64,
) -> Option<(Vec<Seeded>, Vec<f64>)> {
    let p = refiner.sym.as_ref()?;
    if followed.len() < count {
        return None;
    }
    let mut next: Vec<(Seeded, f64)> = Vec::with_capacity(followed.len());
    for f in followed {
        let w0 = f.predict(speed);
        // A bounded step; a jump to a neighbour is caught by the distinctness and inertia checks.
        let reach = 0.25 * w0.abs();
        let seeded = refiner.refine_sym(w0, f.x.clone(), reach)?;
        let w = if p.is_both_planes() || seeded.0.whirl == Some(Whirl::Forward) {
            seeded.0.eigenvalue.im
        } else {
            -seeded.0.eigenvalue.im
        };
        // A root that changed whirl or sign has met another: re-seed.
        if w * f.w() < 0.0 {
            return None;
        }
        next.push((seeded, w));
    }
    if two_coincide(next.iter().map(|r| r.1).collect()) {
        return None; // two followed roots converged to one
    }
    // The window [cut-off, count-th wanted root]: the followed roots in it against the inertia.
    let mut wanted: Vec<f64> = next
        .iter()
        .map(|r| r.0 .0.eigenvalue.im)
        .filter(|&w| w >= 2.0 * PI * min_frequency_hz)
        .collect();
    wanted.sort_by(f64::total_cmp);
    let top = wanted.get(count.max(1) - 1)? * (1.0 + 1e-7);
    let bottom = (2.0 * PI * min_frequency_hz * (1.0 - 1e-7)).max(1e-9 * top);
    let directions: &[f64] = if p.is_both_planes() {
        &[1.0]
    } else {
        &[1.0, -1.0]
    };
    for &d in directions {
        let counted = p.count_below(d * top)? as i64 - p.count_below(d * bottom)? as i64;
        let found = next
            .iter()
            .filter(|r| r.1 * d > 0.0 && (bottom..=top).contains(&r.0 .0.eigenvalue.im))
            .count() as i64;
        if counted != found {
            return None;
        }
    }
    Some(next.into_iter().unzip())
}

/// True when two of the signed frequencies `ws` agree to 1e-9 relative (two followed roots
/// converged to one).
fn two_coincide(mut ws: Vec<f64>) -> bool {
    ws.sort_by(f64::total_cmp);
    ws.windows(2)
        .any(|p| (p[1] - p[0]).abs() <= 1e-9 * p[1].abs().max(p[0].abs()))
}

/// Relative distance below which a seeded root is one already followed.
pub(super) const SAME_ROOT: f64 = 1e-7;

/// True when the inertia (`count_below(ω)`: roots in `(0, |ω|)`, of the sign's whirl direction
/// unless `both_planes`) counts as many roots in `[bottom, cutoff]` (per whirl direction in the
/// plane form) as are followed there.
pub(super) fn complete(
    count_below: &dyn Fn(f64) -> Option<usize>,
    both_planes: bool,
    followed: &[Followed],
    bottom: f64,
    cutoff: f64,
) -> bool {
    let directions: &[f64] = if both_planes { &[1.0] } else { &[1.0, -1.0] };
    for &d in directions {
        // From 0 (a rotor without rigid-body modes): `Q(0) = K ≻ 0` has no negative pivot.
        let lo = if bottom == 0.0 {
            Some(0)
        } else {
            count_below(d * bottom)
        };
        let (Some(hi), Some(lo)) = (count_below(d * cutoff), lo) else {
            return false;
        };
        let found = followed
            .iter()
            .filter(|f| f.w() * d > 0.0 && (bottom..=cutoff).contains(&f.w().abs()))
            .count();
        if hi.saturating_sub(lo) != found {
            return false;
        }
    }
    true
}
