//! The notch-filter remedy of a radial law that drives elastic modes unstable on the whole rotor
//! ([`crate::control::band_stop`]): the design tries structural notch filters centred on the
//! destabilised modes and checks each on the loop as built.
//!
//! - *The modes*: every elastic plane mode (above the rigid ones; for a sampled loop, at rest
//!   below the DSP's Nyquist frequency: a mode seen aliased is not one a notch can reach) with a
//!   growing pole of the controller (PID alone, or PID + LQG: [`super::lqg_remedy`]) at the
//!   judged speeds ([`super::remedy`]); its band `[f_lo, f_hi]`
//!   is the range of its growing poles' frequencies over those speeds (gyroscopic splitting
//!   moves it with the speed), at least `0.1 f` wide about its middle `f`. Each mode has its own
//!   notch: where two bands overlap, the two sections in series make one deeper notch (merging
//!   them into one section over the union was tried and failed on a flywheel that this passes).
//! - *The trials*: one notch per band, centred at its middle, of width `m (f_hi − f_lo)` for
//!   `m` in [`WIDTH_MULTIPLES`] (narrowest first: the least phase lost at the rigid modes) and
//!   each depth of [`DEPTHS_DB`], until one is checked.
//! - *Checked*: the law followed by the trial's notches, discretised as the DSP runs it (PID +
//!   LQG: its LQ and Kalman gains designed again on that law, [`super::lqg_remedy`]), is stable
//!   on the converged whole rotor at every design speed, and every rigid mode's least damping
//!   ratio over the speeds keeps at least [`RIGID_DAMPING_KEPT`] of its value without the notches.
//!   Only then does the verdict name the filter as checked; otherwise it says what was tried.

use super::whole_rotor::{grows, LoopPole};
use super::{DesignError, Designer};
use crate::closedloop::modal_plant::ModalRotor;
use crate::control::band_stop::notched;
use crate::control::low_pass::{low_passed, LowPass};
use crate::control::{block_diagonal, discrete_controller, SignalChain};
use crate::input::NotchFilter;
use crate::statespace::StateSpace;
use serde::Serialize;

/// The widths tried, as multiples of a mode's band (module doc).
pub const WIDTH_MULTIPLES: [f64; 4] = [1.0, 1.5, 2.0, 3.0];
/// The depths tried, dB.
pub const DEPTHS_DB: [f64; 2] = [20.0, 40.0];
/// The fraction of the rigid modes' least damping ratio a checked notch must keep.
pub const RIGID_DAMPING_KEPT: f64 = 0.8;

/// A destabilised elastic mode one notch covers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NotchedMode {
    /// Plane mode number (1 = lowest, rigid modes first).
    pub mode: usize,
    /// The range of their growing poles' frequencies over the judged speeds, Hz (module doc).
    pub band_hz: [f64; 2],
}

/// `bands` (mode, `[f_lo, f_hi]`) widened to `0.1 f` about their middles, in mode order.
fn widened(mut bands: Vec<(usize, [f64; 2])>) -> Vec<NotchedMode> {
    bands.sort_by_key(|b| b.0);
    bands
        .into_iter()
        .map(|(mode, b)| {
            let f = 0.5 * (b[0] + b[1]);
            let half = 0.5 * (b[1] - b[0]).max(0.1 * f);
            NotchedMode {
                mode,
                band_hz: [f - half, f + half],
            }
        })
        .collect()
}

/// The result of the notch search (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NotchSearch {
    pub modes: Vec<NotchedMode>,
    /// Sets of notch filters tried.
    pub tried: usize,
    /// The first set with which the loop is stable at every design speed and the rigid modes
    /// keep their damping (None: none of them).
    pub checked: Option<Vec<NotchFilter>>,
    /// Of the sets tried, the least damped growing pole of the one that came closest (None when
    /// one is checked, or every set failed on the rigid modes' damping only).
    pub closest: Option<LoopPole>,
    /// Of the sets tried, those with which the controller cannot be made ([`FilterTrial`]).
    pub undesignable: usize,
    /// The rigid modes' least damping ratio without the notches.
    pub rigid_damping_ratio: f64,
}

/// The trial sets: one notch per mode of `modes`, per width and depth (module doc).
fn trial_sets(modes: &[NotchedMode]) -> Vec<Vec<NotchFilter>> {
    let mut sets = Vec::new();
    for &m in &WIDTH_MULTIPLES {
        for &depth_db in &DEPTHS_DB {
            sets.push(
                modes
                    .iter()
                    .map(|n| {
                        let f = 0.5 * (n.band_hz[0] + n.band_hz[1]);
                        let band = n.band_hz[1] - n.band_hz[0];
                        NotchFilter {
                            frequency_hz: f,
                            width_hz: (m * band).min(1.5 * f),
                            depth_db,
                            amb: None,
                        }
                    })
                    .collect(),
            );
        }
    }
    sets
}

/// The least damping ratio of the rigid modes' poles (`mode ≤ rigid`) in `poles`.
fn rigid_damping(poles: &[LoopPole], rigid: usize) -> f64 {
    poles
        .iter()
        .filter(|p| p.mode.is_some_and(|m| m <= rigid) && p.frequency_hz > 0.0)
        .map(|p| p.damping_ratio)
        .fold(f64::INFINITY, f64::min)
}

/// The least damped growing pole of `poles` (None: none grows).
fn worst_growing(poles: &[LoopPole]) -> Option<LoopPole> {
    poles
        .iter()
        .filter(|p| grows(p))
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .cloned()
}

impl Designer<'_> {
    /// PID alone followed by `notches` (besides the file's own), as the DSP runs it; with no
    /// notches, PID alone as run ([`Designer::pid_as_run`]).
    pub fn pid_with_notches(&self, notches: &[NotchFilter]) -> Result<StateSpace, DesignError> {
        self.pid_with_filters(notches, None)
    }

    /// PID alone followed by `notches` and `low_pass` (besides the file's own filters), as the
    /// DSP runs it.
    pub fn pid_with_filters(
        &self,
        notches: &[NotchFilter],
        low_pass: Option<&LowPass>,
    ) -> Result<StateSpace, DesignError> {
        let blocks: Vec<StateSpace> = self
            .loops
            .iter()
            .zip(&self.axes)
            .map(|(l, ax)| {
                let sampling = self.chain.sampling();
                let law = notched(l.controller()?, notches, (&ax.amb, &ax.name), sampling)?;
                Ok(low_passed(law, low_pass, &ax.name, sampling)?)
            })
            .collect::<Result<_, DesignError>>()?;
        let pid = block_diagonal(&blocks)?;
        Ok(match self.chain.sampling() {
            Some((t, rule)) => discrete_controller(&pid, t, rule)?,
            None => pid,
        })
    }

    /// The loop of `controller` at every speed of `speeds` on `rotor`: its least damped growing
    /// pole (None: stable at all of them) and its rigid modes' least damping ratio.
    pub(super) fn notch_trial(
        &self,
        rotor: &ModalRotor,
        speeds: &[f64],
        controller: &StateSpace,
    ) -> Result<(Option<LoopPole>, f64), DesignError> {
        let per_speed: Vec<Vec<LoopPole>> = speeds
            .iter()
            .map(|&s| self.poles_with(Some(rotor), s, controller))
            .collect::<Result<_, _>>()?;
        Ok(trial_summary(&per_speed, rotor.rigid))
    }

    /// PID alone with `notches` and `low_pass` on `rotor` at `speeds` ([`Designer::notch_trial`]
    /// of [`Designer::pid_with_filters`]): the filter trial of PID alone's searches.
    pub(super) fn pid_filter_trial(
        &self,
        rotor: &ModalRotor,
        (notches, low_pass): (&[NotchFilter], Option<&LowPass>),
        speeds: &[f64],
    ) -> Result<Option<(Option<LoopPole>, f64)>, DesignError> {
        let ctl = self.pid_with_filters(notches, low_pass)?;
        Ok(Some(self.notch_trial(rotor, speeds, &ctl)?))
    }
}

/// One filter trial of a controller: with the notches and the low-pass given, its least damped
/// growing pole at the speeds given (None: stable at all of them) and its rigid modes' least
/// damping ratio there ([`trial_summary`]); None when the controller cannot be made with them
/// (PID + LQG: its LQ gain or Kalman filter has no stabilising solution, `lqg_remedy.rs`).
pub(super) type FilterTrial<'t> = dyn Fn(
        (&[NotchFilter], Option<&LowPass>),
        &[f64],
    ) -> Result<Option<(Option<LoopPole>, f64)>, DesignError>
    + 't;

impl Designer<'_> {
    /// The notch search (module doc) of the controller whose poles as built are `built` (as
    /// the verdict solved them), each set judged by `trial`; None when no elastic mode grows.
    pub(super) fn notch_search(
        &self,
        rotor: &ModalRotor,
        built: &LoopAsBuilt,
        chain: &SignalChain,
        trial: &FilterTrial,
    ) -> Result<Option<NotchSearch>, DesignError> {
        let modes = destabilised_modes(rotor, &built.judged_poles(), chain);
        if modes.is_empty() {
            return Ok(None);
        }
        let (judged, speeds_hz) = (built.judged_hz.as_slice(), built.speeds_hz);
        let (_, rigid0) = trial_summary(built.per_speed, rotor.rigid);
        let sets = trial_sets(&modes);
        let (mut closest, mut undesignable): (Option<LoopPole>, usize) = (None, 0);
        for (k, set) in sets.iter().enumerate() {
            let outcome = match trial((set, None), judged)? {
                Some((Some(w), _)) => Some((Some(w), f64::NAN)),
                Some((None, _)) => trial((set, None), speeds_hz)?,
                None => None,
            };
            let Some((w, rigid)) = outcome else {
                undesignable += 1;
                continue;
            };
            match w {
                None if rigid >= RIGID_DAMPING_KEPT * rigid0 => {
                    return Ok(Some(NotchSearch {
                        modes,
                        tried: k + 1,
                        checked: Some(set.clone()),
                        closest: None,
                        undesignable,
                        rigid_damping_ratio: rigid0,
                    }))
                }
                Some(w)
                    if closest
                        .as_ref()
                        .is_none_or(|c| w.damping_ratio > c.damping_ratio) =>
                {
                    closest = Some(w)
                }
                _ => {}
            }
        }
        Ok(Some(NotchSearch {
            modes,
            tried: sets.len(),
            checked: None,
            closest,
            undesignable,
            rigid_damping_ratio: rigid0,
        }))
    }
}

/// One controller's loop as built, as the verdict solved it: its poles at every design speed and
/// the speeds the remedies are judged at ([`super::remedy`]).
pub struct LoopAsBuilt<'a> {
    pub speeds_hz: &'a [f64],
    /// Per speed of `speeds_hz`, the loop's poles.
    pub per_speed: &'a [Vec<LoopPole>],
    pub judged_hz: Vec<f64>,
}

impl LoopAsBuilt<'_> {
    /// The poles at the judged speeds.
    pub fn judged_poles(&self) -> Vec<&[LoopPole]> {
        self.speeds_hz
            .iter()
            .zip(self.per_speed)
            .filter(|(s, _)| self.judged_hz.contains(s))
            .map(|(_, p)| p.as_slice())
            .collect()
    }
}

/// The least damped growing pole over the speeds of `per_speed` (None: stable at all of them)
/// and the rigid modes' (`mode ≤ rigid`) least damping ratio.
pub(super) fn trial_summary(per_speed: &[Vec<LoopPole>], rigid: usize) -> (Option<LoopPole>, f64) {
    let (mut worst, mut least): (Option<LoopPole>, f64) = (None, f64::INFINITY);
    for poles in per_speed {
        least = least.min(rigid_damping(poles, rigid));
        if let Some(p) = worst_growing(poles) {
            if worst
                .as_ref()
                .is_none_or(|w| p.damping_ratio < w.damping_ratio)
            {
                worst = Some(p);
            }
        }
    }
    (worst, least)
}

/// The elastic modes the controller drives unstable on `rotor` (module doc), from its poles at
/// the judged speeds.
fn destabilised_modes(
    rotor: &ModalRotor,
    judged: &[&[LoopPole]],
    chain: &SignalChain,
) -> Vec<NotchedMode> {
    let nyquist = chain.sample_time_s().map_or(f64::INFINITY, |t| 0.5 / t);
    let reachable = |m: usize| rotor.omega[m - 1] / (2.0 * std::f64::consts::PI) < nyquist;
    let mut bands: Vec<(usize, [f64; 2])> = Vec::new();
    for p in judged.iter().flat_map(|ps| ps.iter()) {
        let Some(m) = p.mode.filter(|&m| m > rotor.rigid && reachable(m)) else {
            continue;
        };
        if !grows(p) || p.frequency_hz <= 0.0 {
            continue;
        }
        let f = p.frequency_hz;
        match bands.iter_mut().find(|n| n.0 == m) {
            Some((_, b)) => *b = [b[0].min(f), b[1].max(f)],
            None => bands.push((m, [f; 2])),
        }
    }
    widened(bands)
}

impl NotchSearch {
    /// The search's result in words (a clause of the remedy).
    pub fn words(&self) -> String {
        let modes: Vec<String> = self
            .modes
            .iter()
            .map(|m| {
                format!(
                    "mode {} ({:.0}-{:.0} Hz)",
                    m.mode, m.band_hz[0], m.band_hz[1]
                )
            })
            .collect();
        match &self.checked {
            Some(set) => {
                let filters: Vec<String> = set
                    .iter()
                    .map(|n| {
                        format!(
                            "frequency_hz = {:.1}, width_hz = {:.1}, depth_db = {:.0}",
                            n.frequency_hz, n.width_hz, n.depth_db
                        )
                    })
                    .collect();
                format!(
                    "notch filters on {} ([[controller.notch_filter]] {}) (checked: stable on \
                     the whole rotor at every design speed, rigid modes' damping kept)",
                    modes.join(", "),
                    filters.join("; ")
                )
            }
            None => {
                let why = match &self.closest {
                    Some(p) => format!(
                        "the closest left a pole at {:.1} Hz, damping ratio {:.2e} at {} Hz",
                        p.frequency_hz, p.damping_ratio, p.speed_hz
                    ),
                    None if self.undesignable == self.tried => {
                        "with none of them can PID + LQG's LQ gain or Kalman filter be designed"
                            .to_string()
                    }
                    None => "each cost the rigid modes their damping".to_string(),
                };
                let why = match self.undesignable {
                    n if n > 0 && n < self.tried => format!(
                        "{why}; with {n} of them PID + LQG's LQ gain or Kalman filter has no \
                         stabilising solution"
                    ),
                    _ => why,
                };
                format!(
                    "no notch filter on {} makes it stable ({} sets of widths and depths \
                     tried; {why})",
                    modes.join(", "),
                    self.tried
                )
            }
        }
    }
}
