//! The Campbell diagram: natural frequencies against spin speed, as tracked branches, and the
//! critical speeds where a branch crosses the 1× line `f = Ω / 2π`.
//!
//! Speeds are solved independently (in parallel); branches are then followed from speed to speed
//! within each whirl direction by the modal assurance criterion
//! `MAC(a, b) = |aᴴ b|² / (|a|² |b|²)` of the modal coordinates (greedy, best pairs first), so that
//! crossing branches keep their identity instead of being re-sorted by frequency. A mode with no
//! partner (MAC < 0.3) starts a new branch (e.g. the forward conical rigid mode of a free-free
//! rotor, which leaves 0 Hz as soon as it spins).
//!
//! A critical speed is bracketed by the grid and then found by root finding on its branch
//! (`refine_crossing`), so its accuracy does not depend on the grid spacing.

use super::basis::ModalError;
use super::refine::Refiner;
use super::solver::{Mode, ReducedRotor, SpeedModes, Whirl};
use crate::fe::FeModel;
use faer::c64;
use rayon::prelude::*;

/// Options of modal analyses.
#[derive(Clone, Copy, Debug)]
pub struct ModalOptions {
    /// Branches kept per whirl direction (the lowest at the first speed).
    pub count: usize,
    /// Plane modes in the reduction basis (None: `max(3 count + 10, 24)`, capped at all).
    pub basis: Option<usize>,
}

impl Default for ModalOptions {
    fn default() -> Self {
        Self {
            count: 6,
            basis: None,
        }
    }
}

impl ModalOptions {
    pub fn basis_size(&self) -> usize {
        self.basis.unwrap_or((3 * self.count + 10).max(24))
    }
}

/// One tracked branch of the Campbell diagram.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Branch {
    /// `"2F"`: the second elastic forward branch by frequency at its first speed; `"R1F"`: the
    /// first rigid-body forward branch.
    pub label: String,
    pub whirl: Whirl,
    /// Rigid-body mode (shaft strain energy under 5 %) at most speeds of the branch.
    pub rigid: bool,
    /// Hz per speed; NaN where the branch does not exist.
    pub frequency_hz: Vec<f64>,
    pub damping_ratio: Vec<f64>,
}

/// A crossing of a branch with the 1× line.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CriticalSpeed {
    pub speed_hz: f64,
    pub branch: String,
    pub whirl: Whirl,
    pub rigid: bool,
    /// Damping ratio of the branch there (interpolated).
    pub damping_ratio: f64,
}

/// A Campbell diagram.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Campbell {
    pub speeds_hz: Vec<f64>,
    pub branches: Vec<Branch>,
    pub critical_speeds: Vec<CriticalSpeed>,
    pub basis_size: usize,
}

fn mac(a: &[c64], b: &[c64]) -> f64 {
    mac_normed(a, norm2(a), b, norm2(b))
}

/// `|a|²` summed in order (the sum [`mac`] forms).
fn norm2(a: &[c64]) -> f64 {
    a.iter().fold(0.0, |s, x| s + x.norm_sqr())
}

/// [`mac`] with `na = |a|²`, `nb = |b|²` given (computed once per vector when many pairs meet).
fn mac_normed(a: &[c64], na: f64, b: &[c64], nb: f64) -> f64 {
    let dot = a
        .iter()
        .zip(b)
        .fold(c64::new(0.0, 0.0), |d, (x, y)| d + x.conj() * y);
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        dot.norm_sqr() / (na * nb)
    }
}

struct Track {
    whirl: Whirl,
    start: usize,
    points: Vec<Option<(f64, f64, bool)>>,
    /// Modal coordinates at each point (for the root finding of the critical speeds).
    coords: Vec<Option<Vec<c64>>>,
    last: Vec<c64>,
    alive: bool,
}

/// A branch with its modal coordinates per speed.
struct Tracked {
    branch: Branch,
    coords: Vec<Option<Vec<c64>>>,
}

/// How [`Campbell::compute_by`] solves the modes at each speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CampbellMethod {
    /// A dense eigen-solve of the reduced rotor (`opts.basis_size()` plane modes) at every speed,
    /// the speeds in parallel.
    Reduced,
    /// For a conservative rotor (undamped, symmetric supports): the frequencies of the full model
    /// by continuation along the speeds (`ReducedRotor::modes_along`: a few banded
    /// factorisations a root and speed instead of a dense eigen-solve of the reduced rotor with
    /// vectors), so without the basis truncation; the branches are tracked by MAC of the
    /// projected modal coordinates. A free rotor's rigid-body whirls (below half its lowest
    /// elastic frequency) are followed on the reduced rotor instead (`low.rs`: the full model's
    /// factorisation cannot resolve them). Other rotors, or roots that cannot be followed:
    /// [`CampbellMethod::Reduced`].
    Followed,
}

impl Campbell {
    /// Solves the FE model at each speed (Hz) and tracks the branches
    /// ([`CampbellMethod::Reduced`]).
    pub fn compute(
        model: &FeModel,
        speeds_hz: &[f64],
        opts: &ModalOptions,
        progress: Option<&(dyn Fn() + Sync)>,
    ) -> Result<Self, ModalError> {
        Self::compute_by(CampbellMethod::Reduced, model, speeds_hz, opts, progress)
    }

    /// The Campbell diagram over `speeds_hz` (Hz) by `method`; the critical speeds of every
    /// method are found by root finding on the branches ([`refine_crossing`]).
    pub fn compute_by(
        method: CampbellMethod,
        model: &FeModel,
        speeds_hz: &[f64],
        opts: &ModalOptions,
        progress: Option<&(dyn Fn() + Sync)>,
    ) -> Result<Self, ModalError> {
        let reduced = ReducedRotor::new(model, Some(opts.basis_size()))?;
        check_speeds(speeds_hz)?;
        if method == CampbellMethod::Followed {
            let speeds: Vec<f64> = speeds_hz
                .iter()
                .map(|s| 2.0 * std::f64::consts::PI * s)
                .collect();
            if let Some(solved) = reduced.modes_along(model, &speeds, opts.count, progress)? {
                // At a speed inside a bracket: Newton from the interpolated frequency and the
                // vector the bracket end's modal coordinates expand to.
                let mut refiner = Refiner::new(&reduced, model)?;
                let mut solve = |s_hz: f64, whirl: Whirl, reference: &[c64], guess_hz: f64| {
                    refiner.set_speed(2.0 * std::f64::consts::PI * s_hz);
                    let near = reduced.mode_near(model, &refiner, whirl, guess_hz, reference);
                    Ok(best_match(near, whirl, reference))
                };
                return Self::from_solved(&reduced, speeds_hz, opts, &solved, &mut solve);
            }
        }
        Self::from_reduced(&reduced, speeds_hz, opts, progress)
    }

    /// [`CampbellMethod::Reduced`] on an already reduced rotor (the speeds checked).
    fn from_reduced(
        reduced: &ReducedRotor,
        speeds_hz: &[f64],
        opts: &ModalOptions,
        progress: Option<&(dyn Fn() + Sync)>,
    ) -> Result<Self, ModalError> {
        faer::set_global_parallelism(faer::Par::Seq);
        let mut solved: Vec<SpeedModes> = speeds_hz
            .par_iter()
            .map(|&s| {
                let r = reduced.solve_without_shapes(2.0 * std::f64::consts::PI * s);
                if let Some(p) = progress {
                    p();
                }
                r
            })
            .collect::<Result<_, _>>()?;
        if !reduced.is_isotropic() && speeds_hz[0] == 0.0 {
            whirl_at_rest(&mut solved);
        }
        // At a speed inside a bracket: the reduced rotor's mode of that whirl closest by MAC.
        let mut solve = |s_hz: f64, whirl: Whirl, reference: &[c64], _guess_hz: f64| {
            let solved = reduced.solve_without_shapes(2.0 * std::f64::consts::PI * s_hz)?;
            Ok(best_match(solved.modes, whirl, reference))
        };
        Self::from_solved(reduced, speeds_hz, opts, &solved, &mut solve)
    }

    /// Tracks the branches through the modes at each speed and finds the critical speeds.
    fn from_solved(
        reduced: &ReducedRotor,
        speeds_hz: &[f64],
        opts: &ModalOptions,
        solved: &[SpeedModes],
        solve: &mut ModeAt,
    ) -> Result<Self, ModalError> {
        crate::computations::count_campbell();
        let mut tracked = Vec::new();
        for whirl in [Whirl::Forward, Whirl::Backward] {
            tracked.extend(track(solved, whirl, opts.count));
        }
        let critical_speeds = critical_speeds(speeds_hz, &tracked, solve)?;
        let branches = tracked.into_iter().map(|t| t.branch).collect();
        Ok(Self {
            speeds_hz: speeds_hz.to_vec(),
            branches,
            critical_speeds,
            basis_size: reduced.basis_size(),
        })
    }
}

/// At rest the modes of an anisotropic rotor are planar (whirl ratio 0 to round-off), neither
/// forward nor backward: each takes the whirl of the mode it continues into at the next speed
/// (the highest MAC there), the direction it has as soon as the rotor spins.
fn whirl_at_rest(solved: &mut [SpeedModes]) {
    let [rest, next, ..] = solved else {
        return;
    };
    for m in &mut rest.modes {
        if let Some(n) = next
            .modes
            .iter()
            .max_by(|a, b| mac(&m.coords, &a.coords).total_cmp(&mac(&m.coords, &b.coords)))
        {
            m.whirl = n.whirl;
        }
    }
}

/// The mode of `whirl` among `modes` with the largest MAC against `reference`, with that MAC.
fn best_match(
    modes: impl IntoIterator<Item = Mode>,
    whirl: Whirl,
    reference: &[c64],
) -> Option<(f64, Mode)> {
    modes
        .into_iter()
        .filter(|m| m.whirl == whirl)
        .map(|m| (mac(reference, &m.coords), m))
        .max_by(|x, y| x.0.total_cmp(&y.0))
}

fn check_speeds(speeds_hz: &[f64]) -> Result<(), ModalError> {
    if speeds_hz.is_empty() || speeds_hz.iter().any(|s| !s.is_finite()) {
        return Err(ModalError::SpeedsNotFinite);
    }
    if speeds_hz.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ModalError::SpeedsNotIncreasing);
    }
    Ok(())
}

/// The branches of `whirl` over the speeds of `solved`: modes matched speed to speed by MAC
/// ([`follow`]), the lowest `count` at the first speed kept and labelled ([`labelled`]).
fn track(solved: &[SpeedModes], whirl: Whirl, count: usize) -> Vec<Tracked> {
    labelled(&follow(solved, whirl), whirl, count)
}

/// Each mode of `whirl` joined to the live track of the largest MAC (at least 0.3) with its
/// modal coordinates at the previous speed, pairs taken best first; an unmatched mode starts a
/// track, an unmatched track ends.
fn follow(solved: &[SpeedModes], whirl: Whirl) -> Vec<Track> {
    let ns = solved.len();
    let mut tracks: Vec<Track> = Vec::new();
    for (k, sm) in solved.iter().enumerate() {
        let cands: Vec<&Mode> = sm.modes.iter().filter(|m| m.whirl == whirl).collect();
        let cand_norms: Vec<f64> = cands.iter().map(|m| norm2(&m.coords)).collect();
        let mut pairs = Vec::new();
        for (t, tr) in tracks.iter().enumerate().filter(|(_, t)| t.alive) {
            let nt = norm2(&tr.last);
            for (c, m) in cands.iter().enumerate() {
                pairs.push((mac_normed(&tr.last, nt, &m.coords, cand_norms[c]), t, c));
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut used_t = vec![false; tracks.len()];
        let mut used_c = vec![false; cands.len()];
        for (score, t, c) in pairs {
            if score < 0.3 || used_t[t] || used_c[c] {
                continue;
            }
            used_t[t] = true;
            used_c[c] = true;
            let m = cands[c];
            tracks[t].points[k] = Some((m.frequency_hz, m.damping_ratio, m.rigid));
            tracks[t].coords[k] = Some(m.coords.clone());
            tracks[t].last = m.coords.clone();
        }
        for (t, tr) in tracks.iter_mut().enumerate() {
            if tr.alive && !used_t[t] {
                tr.alive = false;
            }
        }
        for (c, m) in cands.iter().enumerate() {
            if !used_c[c] {
                let mut points = vec![None; ns];
                points[k] = Some((m.frequency_hz, m.damping_ratio, m.rigid));
                let mut coords = vec![None; ns];
                coords[k] = Some(m.coords.clone());
                tracks.push(Track {
                    whirl,
                    start: k,
                    points,
                    coords,
                    last: m.coords.clone(),
                    alive: true,
                });
            }
        }
    }
    tracks
}

/// The tracks that start at or below the `count`-th lowest frequency at the first speed, by
/// frequency, labelled (`1F`, `R1B`, …) as branches with their modal coordinates.
fn labelled(tracks: &[Track], whirl: Whirl, count: usize) -> Vec<Tracked> {
    // Keep the branches that start at or below the count-th lowest frequency at the first speed
    // (later-born branches too, when they start below it).
    let mut first: Vec<f64> = tracks
        .iter()
        .filter(|t| t.start == 0)
        .filter_map(|t| t.points[0].map(|p| p.0))
        .collect();
    first.sort_by(f64::total_cmp);
    let cutoff = first
        .get(count.saturating_sub(1))
        .copied()
        .unwrap_or(f64::INFINITY)
        * (1.0 + 1e-9);
    let mut kept: Vec<&Track> = tracks
        .iter()
        .filter(|t| t.points[t.start].is_some_and(|p| p.0 <= cutoff))
        .collect();
    kept.sort_by(|a, b| {
        let fa = a.points[a.start].map_or(f64::INFINITY, |p| p.0);
        let fb = b.points[b.start].map_or(f64::INFINITY, |p| p.0);
        fa.total_cmp(&fb)
    });
    let letter = if whirl == Whirl::Forward { 'F' } else { 'B' };
    let (mut n_rigid, mut n_elastic) = (0, 0);
    kept.iter()
        .map(|t| {
            let rigid_count = t.points.iter().flatten().filter(|p| p.2).count();
            let total = t.points.iter().flatten().count();
            let rigid = 2 * rigid_count > total;
            // Elastic branches are numbered on their own (1F = 1st elastic mode, forward);
            // rigid-body branches get an R.
            let label = if rigid {
                n_rigid += 1;
                format!("R{n_rigid}{letter}")
            } else {
                n_elastic += 1;
                format!("{n_elastic}{letter}")
            };
            Tracked {
                branch: Branch {
                    label,
                    whirl: t.whirl,
                    rigid,
                    frequency_hz: t
                        .points
                        .iter()
                        .map(|p| p.map_or(f64::NAN, |p| p.0))
                        .collect(),
                    damping_ratio: t
                        .points
                        .iter()
                        .map(|p| p.map_or(f64::NAN, |p| p.1))
                        .collect(),
                },
                coords: t.coords.clone(),
            }
        })
        .collect()
}

/// The crossings of each branch with the 1× line, found by root finding on the branch: the
/// bracket between two grid speeds is narrowed by the Illinois (modified regula falsi) method on
/// `g(s) = f(s) − s`, each new speed solved and the branch followed there by MAC. Converged when
/// `|g| ≤ 1e-11 s`, or the bracket is below 1e-12 s.
fn critical_speeds(
    speeds: &[f64],
    tracked: &[Tracked],
    solve: &mut ModeAt,
) -> Result<Vec<CriticalSpeed>, ModalError> {
    let mut out = Vec::new();
    for t in tracked {
        let b = &t.branch;
        for k in 0..speeds.len().saturating_sub(1) {
            let (f0, f1) = (b.frequency_hz[k], b.frequency_hz[k + 1]);
            if !(f0.is_finite() && f1.is_finite()) {
                continue;
            }
            let (d0, d1) = (f0 - speeds[k], f1 - speeds[k + 1]);
            if d0 > 0.0 && d1 <= 0.0 || d0 < 0.0 && d1 >= 0.0 {
                let ends = [
                    (speeds[k], d0, b.damping_ratio[k], t.coords[k].clone()),
                    (
                        speeds[k + 1],
                        d1,
                        b.damping_ratio[k + 1],
                        t.coords[k + 1].clone(),
                    ),
                ];
                let (speed_hz, damping_ratio) = refine_crossing(solve, b.whirl, ends)?;
                out.push(CriticalSpeed {
                    speed_hz,
                    branch: b.label.clone(),
                    whirl: b.whirl,
                    rigid: b.rigid,
                    damping_ratio,
                });
            }
        }
    }
    out.sort_by(|a, b| a.speed_hz.total_cmp(&b.speed_hz));
    Ok(out)
}

type End = (f64, f64, f64, Option<Vec<c64>>);

/// The mode of a whirl at a speed (Hz) that matches reference modal coordinates, with its MAC
/// against them: from a frequency guess (Hz) and the reference.
type ModeAt<'a> =
    dyn FnMut(f64, Whirl, &[c64], f64) -> Result<Option<(f64, Mode)>, ModalError> + 'a;

/// Narrows a bracketed crossing `[a, b]` of `g = f − s` (speeds in Hz): Illinois iterations.
/// Falls back to the linear interpolation of the bracket when the branch cannot be followed.
fn refine_crossing(
    solve: &mut ModeAt,
    whirl: Whirl,
    [mut a, mut b]: [End; 2],
) -> Result<(f64, f64), ModalError> {
    let interp = |a: &End, b: &End| {
        let t = a.1 / (a.1 - b.1);
        (a.0 + t * (b.0 - a.0), a.2 + t * (b.2 - a.2))
    };
    if a.1 == 0.0 {
        return Ok((a.0, a.2));
    }
    if b.1 == 0.0 {
        return Ok((b.0, b.2));
    }
    let mut side = 0i8;
    for _ in 0..40 {
        let (s, _) = interp(&a, &b);
        if (b.0 - a.0).abs() <= 1e-12 * s.abs().max(1e-300) {
            return Ok(interp(&a, &b));
        }
        let reference = if s - a.0 < b.0 - s { &a.3 } else { &b.3 };
        let Some(reference) = reference else {
            return Ok(interp(&a, &b));
        };
        // The branch's frequency there by linear interpolation (f = g + s at the ends).
        let t = (s - a.0) / (b.0 - a.0);
        let guess_hz = (a.1 + a.0) + t * ((b.1 + b.0) - (a.1 + a.0));
        let best = solve(s, whirl, reference, guess_hz)?;
        let Some((_, m)) = best.filter(|(score, _)| *score >= 0.3) else {
            return Ok(interp(&a, &b));
        };
        let g = m.frequency_hz - s;
        if g.abs() <= 1e-11 * s.abs() {
            return Ok((s, m.damping_ratio));
        }
        let end = (s, g, m.damping_ratio, Some(m.coords.clone()));
        if (g > 0.0) == (a.1 > 0.0) {
            a = end;
            if side == -1 {
                b.1 *= 0.5;
            }
            side = -1;
        } else {
            b = end;
            if side == 1 {
                a.1 *= 0.5;
            }
            side = 1;
        }
    }
    Ok(interp(&a, &b))
}
