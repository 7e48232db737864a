//! The roots along the speed axis by continuation: each root at a speed is the start of Newton's
//! method (`refine.rs`) at the next, from its frequency extrapolated linearly over the last two
//! speeds and its vector, so that a speed costs a few banded factorisations a root instead of a
//! dense eigen-solve; following a root from speed to speed is also its tracking.
//!
//! Conservative rotors only (no damping, symmetric supports), where the symmetric form of
//! `Q(ω)` has an inertia that counts the roots: the number of roots in `(0, ω)` (plane form: per
//! whirl direction, `ω < 0` backward) is the number of negative pivots of `Q(ω)` (each root twice
//! in the real form of both planes). This holds because `μ(ω)`, the eigenvalue of `Q(ω)` through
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
use rayon::prelude::*;
use std::f64::consts::PI;

/// Roots followed beyond the wanted ones (a crossing inside the window keeps them all).
const SPARE: usize = 2;

/// A followed root: signed frequency (rad/s) at the last two speeds and its vector.
struct Followed {
    w: f64,
    w_prev: Option<f64>,
    x: Vec<f64>,
}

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
            return Err(ModalError::Invalid("speeds must increase".into()));
        }
        if !self.is_conservative() {
            return speeds_rad_s
                .par_iter()
                .map(|&s| self.roots(model, s, count, min_frequency_hz))
                .collect();
        }
        let mut out = Vec::with_capacity(speeds_rad_s.len());
        let mut followed: Vec<Followed> = Vec::new();
        for (k, &speed) in speeds_rad_s.iter().enumerate() {
            let refiner = Refiner::new(self, model, speed)?;
            let step = (k >= 2).then(|| {
                (speed - speeds_rad_s[k - 1]) / (speeds_rad_s[k - 1] - speeds_rad_s[k - 2])
            });
            let (roots, signed, fresh) =
                match follow(&refiner, &followed, step, count, min_frequency_hz) {
                    Some((r, w)) => (r, w, false),
                    None => {
                        let seeded = refiner.seed(self, count + SPARE, min_frequency_hz, true)?;
                        let signed = signed_of(&refiner, &seeded);
                        (seeded, signed, true)
                    }
                };
            // Kept in the followed order (so that the extrapolation pairs the same root).
            let mut next: Vec<Followed> = Vec::with_capacity(roots.len());
            for (i, ((_, x), &w)) in roots.iter().zip(&signed).enumerate() {
                match x {
                    Some(x) => next.push(Followed {
                        w,
                        w_prev: (!fresh).then(|| followed[i].w),
                        x: x.clone(),
                    }),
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
    let plane = refiner.sym.as_ref().is_some_and(|p| !p.is_real_form());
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
    step: Option<f64>,
    count: usize,
    min_frequency_hz: f64,
) -> Option<(Vec<Seeded>, Vec<f64>)> {
    let p = refiner.sym.as_ref()?;
    if followed.len() < count {
        return None;
    }
    let predicted: Vec<f64> = followed
        .iter()
        .map(|f| match (f.w_prev, step) {
            (Some(wp), Some(s)) => f.w + s * (f.w - wp),
            _ => f.w,
        })
        .collect();
    let mut next: Vec<(Seeded, f64)> = Vec::with_capacity(followed.len());
    for (i, f) in followed.iter().enumerate() {
        let w0 = predicted[i];
        // A bounded step; a jump to a neighbour is caught by the distinctness and inertia checks.
        let reach = 0.25 * w0.abs();
        let seeded = refiner.refine_sym(w0, f.x.clone(), reach)?;
        let w = if p.is_real_form() || seeded.0.whirl == Some(Whirl::Forward) {
            seeded.0.eigenvalue.im
        } else {
            -seeded.0.eigenvalue.im
        };
        // A root that changed whirl or sign has met another: re-seed.
        if w * f.w < 0.0 {
            return None;
        }
        next.push((seeded, w));
    }
    let mut w_sorted: Vec<f64> = next.iter().map(|r| r.1).collect();
    w_sorted.sort_by(f64::total_cmp);
    if w_sorted
        .windows(2)
        .any(|p| (p[1] - p[0]).abs() <= 1e-9 * p[1].abs().max(p[0].abs()))
    {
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
    let directions: &[f64] = if p.is_real_form() {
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
