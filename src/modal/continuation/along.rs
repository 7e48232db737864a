//! The modes of a conservative rotor along the speeds of a Campbell diagram, by the parent
//! module's continuation on the full model ([`ReducedRotor::modes_along`]), in named steps: the
//! first speed's cut-off and seeds, the followed roots at each speed, the whirl of the modes at
//! rest, the roots the inertia count finds missing, and the low (rigid-body) roots.

use super::{complete, two_coincide, Followed, SAME_ROOT};
use crate::fe::FeModel;
use crate::modal::basis::ModalError;
use crate::modal::low::LowRoots;
use crate::modal::pencil::{accepted_step_for_gap, Hermitian};
use crate::modal::refine::{Refiner, Root, Seeded};
use crate::modal::solver::{Mode, ReducedRotor, SpeedModes, Whirl};
use faer::c64;
use std::f64::consts::PI;

/// What the continuation carries from one speed to the next.
struct Along {
    /// Roots below this (rad/s) belong to the low roots (or are the zero roots).
    bottom: f64,
    /// The followed roots' cut-off (rad/s): set at the first speed, or at the second from the
    /// whirl labels when the first is at rest.
    cutoff: f64,
    /// Wanted roots per whirl direction.
    count_per_whirl: usize,
    followed: Vec<Followed>,
    /// The first speed's roots (seeded for the cut-off, added where the count finds them missing).
    first: Option<Vec<Seeded>>,
    /// The modes at rest, in the followed order, until the next speed gives their whirl.
    at_rest: Option<Vec<Mode>>,
    out: Vec<SpeedModes>,
}

/// The roots of one speed: the followed ones (in the followed order, then the added ones) and
/// their modes in the same order.
struct Step {
    next: Vec<Followed>,
    modes: Vec<Mode>,
}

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
        let mut along = Along {
            bottom: low.as_ref().map_or(zero, |l| l.bottom),
            cutoff: f64::NAN,
            count_per_whirl,
            followed: Vec::new(),
            first: None,
            at_rest: None,
            out: Vec::with_capacity(speeds_rad_s.len()),
        };
        for (k, &speed) in speeds_rad_s.iter().enumerate() {
            refiner.set_speed(speed);
            if let Some(l) = &mut low {
                l.set_speed(speed);
            }
            let Some(p) = refiner.sym.as_ref() else {
                return Ok(None);
            };
            let both = p.is_both_planes();
            let rest = k == 0 && speed == 0.0 && both && speeds_rad_s.len() > 1;
            if k == 0
                && self
                    .first_roots(model, &refiner, speed, rest, &mut along)?
                    .is_none()
            {
                return Ok(None);
            }
            let Some(mut step) = self.followed_roots(model, &refiner, both, speed, &mut along)
            else {
                return Ok(None);
            };
            if let Some(rest_modes) = along.at_rest.take() {
                let rest_modes = along.whirl_at_rest(rest_modes, &mut step);
                along.out.push(speed_modes(speeds_rad_s[0], rest_modes));
            }
            if self
                .add_missing(model, &refiner, p, speed, &mut along, &mut step)?
                .is_none()
            {
                return Ok(None);
            }
            if let Some(l) = &mut low {
                let Some(roots) = l.step(self, speed)? else {
                    return Ok(None);
                };
                for (w, eta) in roots {
                    step.modes
                        .push(self.mode(c64::new(0.0, w), &eta, w < 0.0, false));
                }
            }
            along.followed = step.next;
            if rest {
                along.at_rest = Some(step.modes);
            } else {
                step.modes
                    .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
                along.out.push(speed_modes(speed, step.modes));
            }
            if let Some(p) = progress {
                p();
            }
        }
        Ok(Some(along.out))
    }

    /// The first speed: the roots from `bottom` up to enough estimates for `count_per_whirl` of
    /// each whirl direction, seeded, and the cut-off from their whirl (at rest: from all of
    /// them, refined at the next speed). None when they cannot be seeded.
    fn first_roots(
        &self,
        model: &FeModel,
        refiner: &Refiner,
        speed: f64,
        rest: bool,
        along: &mut Along,
    ) -> Result<Option<()>, ModalError> {
        let mut est: Vec<f64> = self
            .root_guesses(speed)?
            .iter()
            .map(|g| g.lambda.im)
            .filter(|&w| w >= along.bottom)
            .collect();
        est.sort_by(f64::total_cmp);
        let count = along.count_per_whirl;
        let Some(&w_max) = est.get((2 * count + 3).min(est.len()).max(1) - 1) else {
            return Ok(None);
        };
        let Some(seeded) = self.seed_modes(model, refiner, speed, along.bottom, w_max)? else {
            return Ok(None);
        };
        along.cutoff = if rest {
            w_max * (1.0 + 1e-7) // set at the next speed, from the whirl labels
        } else {
            whirl_cutoff(
                seeded.iter().map(|r| (r.0.whirl, r.0.eigenvalue.im)),
                count,
                w_max,
            )
        };
        along.first = Some(seeded);
        Ok(Some(()))
    }

    /// Each followed root at `speed` by Newton's method from its extrapolated frequency and
    /// vector, accepted after a step that the gap to its neighbours makes safe, with its mode;
    /// None when one is lost, changes whirl or sign, or two converge to one.
    fn followed_roots(
        &self,
        model: &FeModel,
        refiner: &Refiner,
        both: bool,
        speed: f64,
        along: &mut Along,
    ) -> Option<Step> {
        let followed = &mut along.followed;
        let mut next: Vec<Followed> = Vec::with_capacity(followed.len() + 2);
        let mut modes: Vec<Mode> = Vec::with_capacity(followed.len() + 2);
        let previous: Vec<f64> = followed.iter().map(Followed::w).collect();
        for (i, f) in followed.iter_mut().enumerate() {
            let w0 = f.predict(speed);
            let accept = accepted_step(&previous, i, along.bottom, along.cutoff);
            let (r, Some(x)) =
                refiner.refine_sym_accepting(w0, f.x.clone(), 0.25 * w0.abs(), accept)?
            else {
                return None;
            };
            let w = signed(&r, both);
            if w * f.w() < 0.0 {
                return None;
            }
            modes.push(self.root_mode(model, r.eigenvalue.im, &x, both, r.whirl));
            let history = std::mem::take(&mut f.history);
            next.push(Followed::at(history, speed, w, x));
        }
        if two_coincide(next.iter().map(Followed::w).collect()) {
            return None;
        }
        Some(Step { next, modes })
    }

    /// Completeness below the cut-off: when the inertia of `p` counts more roots in
    /// `[bottom, cutoff]` than `step` follows, the roots seeded at this speed (the first speed's
    /// seeds, else fresh ones) that are not followed yet are added. None when they cannot be
    /// seeded or the count still disagrees.
    fn add_missing(
        &self,
        model: &FeModel,
        refiner: &Refiner,
        p: &Hermitian,
        speed: f64,
        along: &mut Along,
        step: &mut Step,
    ) -> Result<Option<()>, ModalError> {
        let (both, bottom, cutoff) = (p.is_both_planes(), along.bottom, along.cutoff);
        if complete(&|w| p.count_below(w), both, &step.next, bottom, cutoff) {
            return Ok(Some(()));
        }
        let seeded = match along.first.take() {
            Some(s) => s,
            None => match self.seed_modes(model, refiner, speed, bottom, cutoff)? {
                Some(s) => s,
                None => return Ok(None),
            },
        };
        for r in seeded {
            let Some(x) = r.1.clone() else {
                return Ok(None);
            };
            let w = signed(&r.0, both);
            if w.abs() < bottom
                || w.abs() > cutoff * 1.001
                || step
                    .next
                    .iter()
                    .any(|f| (f.w() - w).abs() <= SAME_ROOT * w.abs())
            {
                continue;
            }
            step.modes
                .push(self.root_mode(model, r.0.eigenvalue.im, &x, both, r.0.whirl));
            step.next.push(Followed {
                history: vec![(speed, w)],
                x,
            });
        }
        let complete = complete(&|w| p.count_below(w), both, &step.next, bottom, cutoff);
        Ok(complete.then_some(()))
    }

    /// The mode of a root of frequency `w` (rad/s, positive) and full-model vector `x` of the
    /// conservative form (`both` planes, or the plane form where `whirl` backward negates it).
    fn root_mode(
        &self,
        model: &FeModel,
        w: f64,
        x: &[c64],
        both: bool,
        whirl: Option<Whirl>,
    ) -> Mode {
        let backward = !both && whirl == Some(Whirl::Backward);
        let lam = c64::new(0.0, if backward { -1.0 } else { 1.0 } * w);
        self.mode(lam, &self.project(model, x, both), backward, false)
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
        Some(self.root_mode(model, r.eigenvalue.im, &x, both, Some(whirl)))
    }
}

impl Along {
    /// The modes at rest take the whirl of their continuation at the second speed (`step`'s
    /// modes, in the same order), which sets the cut-off; the roots above it leave the rest,
    /// `step.next` and `step.modes`. Returns the modes at rest by frequency.
    fn whirl_at_rest(&mut self, mut rest_modes: Vec<Mode>, step: &mut Step) -> Vec<Mode> {
        for (m0, m) in rest_modes.iter_mut().zip(&step.modes) {
            m0.whirl = m.whirl;
        }
        self.cutoff = whirl_cutoff(
            rest_modes.iter().map(|m| (Some(m.whirl), m.eigenvalue.im)),
            self.count_per_whirl,
            self.cutoff,
        );
        let keep: Vec<bool> = rest_modes
            .iter()
            .map(|m| m.eigenvalue.im <= self.cutoff)
            .collect();
        retain_kept(&mut step.next, &keep);
        retain_kept(&mut step.modes, &keep);
        retain_kept(&mut rest_modes, &keep);
        rest_modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        rest_modes
    }
}

/// Keeps the entries of `v` whose flag in `keep` is set (those past its end too).
fn retain_kept<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut it = keep.iter();
    v.retain(|_| *it.next().unwrap_or(&true));
}

/// The signed frequency of a root of the conservative form: negative for a backward root of the
/// plane form (`both` false).
fn signed(r: &Root, both: bool) -> f64 {
    let w = r.eigenvalue.im;
    if !both && r.whirl == Some(Whirl::Backward) {
        -w
    } else {
        w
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
