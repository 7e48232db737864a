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
use super::low::LowRoots;
use super::pencil::accepted_step_for_gap;
use super::refine::{Refiner, Root, Seeded};
use super::solver::{Mode, ReducedRotor, SpeedModes, Whirl};
use crate::fe::FeModel;
use faer::c64;
use rayon::prelude::*;
use std::f64::consts::PI;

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

/// Relative distance below which a seeded root is one already followed.
pub(super) const SAME_ROOT: f64 = 1e-7;

impl ReducedRotor {
    /// The modes of a conservative rotor at each of `speeds_rad_s` (increasing) for a Campbell
    /// diagram, by continuation on the full model (module doc): every root up to the cut-off (the
    /// `count_per_whirl`-th lowest frequency of each whirl direction at the first speed, the
    /// higher of the two) is followed for as long as Newton's method holds it, wherever it goes,
    /// and a root entering below the cut-off is added when the inertia count finds it missing.
    /// Each mode's modal coordinates are the projection `Φᵀ M_p x` of its full-model vector on
    /// the basis (the coordinates the dense solve gives, for the MAC tracking and the rigid /
    /// whirl classification of [`ReducedRotor::mode`]). None for other rotors, or when the
    /// roots cannot be followed (the caller then solves speed by speed).
    ///
    /// *At rest* (a first speed of 0) the modes of an anisotropic rotor are planar: neither
    /// forward nor backward (whirl ratio 0 to round-off). Each takes the whirl of its own
    /// continuation at the next speed, the direction it has as soon as the rotor spins, and the
    /// cut-off is set from those labels (so `count_per_whirl` of each direction, not the lowest
    /// `2 count_per_whirl` of one).
    pub(crate) fn modes_along(
        &self,
        model: &FeModel,
        speeds_rad_s: &[f64],
        count_per_whirl: usize,
        progress: Option<&(dyn Fn() + Sync)>,
    ) -> Result<Option<Vec<SpeedModes>>, ModalError> {
        if !self.is_conservative() || speeds_rad_s.is_empty() {
            return Ok(None);
        }
        let mut refiner = Refiner::new(self, model)?;
        let zero = self.zero_tolerance();
        // A free rotor's low (rigid-body) roots on the reduced rotor (`low.rs`), the others on
        // the full model from `bottom` up.
        let mut low = self
            .low_roots()
            .map(|(q, bottom)| LowRoots::new(q, zero, bottom));
        let bottom = low.as_ref().map_or(zero, |l| l.bottom);
        let mut followed: Vec<Followed> = Vec::new();
        let mut cutoff = f64::NAN;
        // The first speed's roots (seeded for the cut-off, followed from there).
        let mut first: Option<Vec<Seeded>> = None;
        // The modes at rest, in the followed order, until the next speed gives their whirl.
        let mut at_rest: Option<Vec<Mode>> = None;
        let mut out = Vec::with_capacity(speeds_rad_s.len());
        for (k, &speed) in speeds_rad_s.iter().enumerate() {
            refiner.set_speed(speed);
            if let Some(l) = &mut low {
                l.set_speed(speed);
            }
            let Some(p) = refiner.sym.as_ref() else {
                return Ok(None);
            };
            let both = p.is_both_planes();
            let signed = |r: &Root| {
                let w = r.eigenvalue.im;
                if !both && r.whirl == Some(Whirl::Backward) {
                    -w
                } else {
                    w
                }
            };
            let to_mode = |r: &Root, x: &[c64]| {
                let backward = !both && r.whirl == Some(Whirl::Backward);
                let lam = c64::new(0.0, if backward { -1.0 } else { 1.0 } * r.eigenvalue.im);
                self.mode(lam, &self.project(model, x, both), backward, false)
            };
            let rest = k == 0 && speed == 0.0 && both && speeds_rad_s.len() > 1;
            if k == 0 {
                // Enough estimates for `count_per_whirl` of each whirl direction.
                let mut est: Vec<f64> = self
                    .root_guesses(speed)?
                    .iter()
                    .map(|g| g.lambda.im)
                    .filter(|&w| w >= bottom)
                    .collect();
                est.sort_by(f64::total_cmp);
                let Some(&w_max) = est.get((2 * count_per_whirl + 3).min(est.len()).max(1) - 1)
                else {
                    return Ok(None);
                };
                let Some(seeded) = self.seed_modes(model, &refiner, speed, bottom, w_max)? else {
                    return Ok(None);
                };
                cutoff = if rest {
                    w_max * (1.0 + 1e-7) // set at the next speed, from the whirl labels
                } else {
                    whirl_cutoff(
                        seeded.iter().map(|r| (r.0.whirl, r.0.eigenvalue.im)),
                        count_per_whirl,
                        w_max,
                    )
                };
                first = Some(seeded);
            }
            // Follow.
            let mut next: Vec<Followed> = Vec::with_capacity(followed.len() + 2);
            let mut modes: Vec<Mode> = Vec::with_capacity(followed.len() + 2);
            let previous: Vec<f64> = followed.iter().map(Followed::w).collect();
            for (i, f) in followed.iter_mut().enumerate() {
                let w0 = f.predict(speed);
                let accept = accepted_step(&previous, i, bottom, cutoff);
                let Some((r, Some(x))) =
                    refiner.refine_sym_accepting(w0, f.x.clone(), 0.25 * w0.abs(), accept)
                else {
                    return Ok(None);
                };
                let w = signed(&r);
                if w * f.w() < 0.0 {
                    return Ok(None);
                }
                modes.push(to_mode(&r, &x));
                let history = std::mem::take(&mut f.history);
                next.push(Followed::at(history, speed, w, x));
            }
            let mut ws: Vec<f64> = next.iter().map(Followed::w).collect();
            ws.sort_by(f64::total_cmp);
            if ws
                .windows(2)
                .any(|p| (p[1] - p[0]).abs() <= 1e-9 * p[1].abs().max(p[0].abs()))
            {
                return Ok(None); // two followed roots converged to one
            }
            if let Some(mut rest_modes) = at_rest.take() {
                // The whirl at rest is the one each root has here; then the cut-off.
                for (m0, m) in rest_modes.iter_mut().zip(&modes) {
                    m0.whirl = m.whirl;
                }
                cutoff = whirl_cutoff(
                    rest_modes.iter().map(|m| (Some(m.whirl), m.eigenvalue.im)),
                    count_per_whirl,
                    cutoff,
                );
                let keep: Vec<bool> = rest_modes
                    .iter()
                    .map(|m| m.eigenvalue.im <= cutoff)
                    .collect();
                let mut it = keep.iter();
                next.retain(|_| *it.next().unwrap_or(&true));
                let mut it = keep.iter();
                modes.retain(|_| *it.next().unwrap_or(&true));
                let mut it = keep.iter();
                rest_modes.retain(|_| *it.next().unwrap_or(&true));
                rest_modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
                out.push(speed_modes(speeds_rad_s[0], rest_modes));
            }
            // Completeness below the cut-off; a missing root is seeded and added.
            if !complete(&|w| p.count_below(w), both, &next, bottom, cutoff) {
                let seeded = match first.take() {
                    Some(s) => s,
                    None => match self.seed_modes(model, &refiner, speed, bottom, cutoff)? {
                        Some(s) => s,
                        None => return Ok(None),
                    },
                };
                for r in seeded {
                    let Some(x) = r.1.clone() else {
                        return Ok(None);
                    };
                    let w = signed(&r.0);
                    if w.abs() < bottom
                        || w.abs() > cutoff * 1.001
                        || next
                            .iter()
                            .any(|f| (f.w() - w).abs() <= SAME_ROOT * w.abs())
                    {
                        continue;
                    }
                    modes.push(to_mode(&r.0, &x));
                    next.push(Followed {
                        history: vec![(speed, w)],
                        x,
                    });
                }
                if !complete(&|w| p.count_below(w), both, &next, bottom, cutoff) {
                    return Ok(None);
                }
            }
            if let Some(l) = &mut low {
                let Some(roots) = l.step(self, speed)? else {
                    return Ok(None);
                };
                for (w, eta) in roots {
                    modes.push(self.mode(c64::new(0.0, w), &eta, w < 0.0, false));
                }
            }
            followed = next;
            if rest {
                at_rest = Some(modes);
            } else {
                modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
                out.push(speed_modes(speed, modes));
            }
            if let Some(p) = progress {
                p();
            }
        }
        Ok(Some(out))
    }

    /// Every root in `[min_rad_s, max_rad_s]` at `speed` (the refiner's), refined from the reduced rotor's
    /// modes (eigenvalue and the vector its modal coordinates expand to, a start that also
    /// separates a root from the rigid-body zero roots next to it); None when one fails.
    fn seed_modes(
        &self,
        model: &FeModel,
        refiner: &Refiner,
        speed: f64,
        min_rad_s: f64,
        max_rad_s: f64,
    ) -> Result<Option<Vec<Seeded>>, ModalError> {
        let Some(p) = refiner.sym.as_ref() else {
            return Ok(None);
        };
        let both = p.is_both_planes();
        let signed = |m: &Mode| {
            let w = m.eigenvalue.im;
            if !both && m.whirl == Whirl::Backward {
                -w
            } else {
                w
            }
        };
        let modes = self.solve_without_shapes(speed)?.modes;
        let ws: Vec<f64> = modes.iter().map(signed).collect();
        let mut out = Vec::new();
        for (i, m) in modes.iter().enumerate() {
            if m.eigenvalue.im > max_rad_s * 1.001 || m.eigenvalue.im < min_rad_s {
                continue;
            }
            let reach = 0.5
                * ws.iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, w)| (w - ws[i]).abs())
                    .fold(f64::INFINITY, f64::min);
            let x0 = self.expand(model, &m.coords, both);
            match refiner.refine_sym(ws[i], x0, reach) {
                Some(r) => out.push(r),
                None => return Ok(None),
            }
        }
        Ok(Some(out))
    }

    /// The mode of `whirl` near `guess_hz` at the refiner's speed, by Newton's method from the
    /// vector that the modal coordinates `coords` expand to (`Φ η`); None when it fails.
    pub(crate) fn mode_near(
        &self,
        model: &FeModel,
        refiner: &Refiner,
        whirl: Whirl,
        guess_hz: f64,
        coords: &[c64],
    ) -> Option<Mode> {
        let p = refiner.sym.as_ref()?;
        let both = p.is_both_planes();
        let backward = !both && whirl == Whirl::Backward;
        let w0 = 2.0 * PI * guess_hz * if backward { -1.0 } else { 1.0 };
        let (r, Some(x)) =
            refiner.refine_sym(w0, self.expand(model, coords, both), 0.25 * w0.abs())?
        else {
            return None;
        };
        let lam = c64::new(0.0, if backward { -1.0 } else { 1.0 } * r.eigenvalue.im);
        Some(self.mode(lam, &self.project(model, &x, both), backward, false))
    }
}

/// The relative Newton step accepted for followed root `i` of `ws` (signed frequencies at the
/// previous speed; every root with `|ω|` in `[bottom, cutoff]` is among them, by the inertia
/// check): after a step `δ` the error is about `(|ω| / gap) δ²` (`pencil::newton_accepting`),
/// `gap` the distance to the nearest other root, at least the distance to the nearest followed
/// one and to the window's ends; at most 1e-6, 0 for a root outside the window.
fn accepted_step(ws: &[f64], i: usize, bottom: f64, cutoff: f64) -> f64 {
    let w = ws[i];
    let gap = ws
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .map(|(_, v)| (v - w).abs())
        .fold((cutoff - w.abs()).min(w.abs() - bottom), f64::min);
    accepted_step_for_gap(gap, w.abs())
}

/// The cut-off of the followed roots: the `count`-th lowest frequency (rad/s) of each whirl
/// direction, the higher of the two (`fallback` for a direction with fewer), with a margin.
fn whirl_cutoff(
    roots: impl Iterator<Item = (Option<Whirl>, f64)>,
    count: usize,
    fallback: f64,
) -> f64 {
    let mut per_whirl: [Vec<f64>; 2] = Default::default();
    for (whirl, w) in roots {
        per_whirl[(whirl == Some(Whirl::Backward)) as usize].push(w);
    }
    per_whirl
        .iter_mut()
        .map(|v| {
            v.sort_by(f64::total_cmp);
            v.get(count.max(1) - 1).copied().unwrap_or(fallback)
        })
        .fold(0.0, f64::max)
        * (1.0 + 1e-7)
}

/// The modes of one speed (undamped: no zero or overdamped eigenvalues counted).
fn speed_modes(speed_rad_s: f64, modes: Vec<Mode>) -> SpeedModes {
    SpeedModes {
        speed_rad_s,
        modes,
        zero_eigenvalues: 0,
        overdamped: 0,
    }
}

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
