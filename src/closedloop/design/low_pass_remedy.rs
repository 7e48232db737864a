//! The low-pass remedy of a radial law that drives elastic modes unstable on the whole rotor
//! ([`crate::control::low_pass`]): the design tries a second-order low-pass in series after the
//! law and checks each on the loop as built, as the notch search does
//! ([`super::notch_remedy`]).
//!
//! - *The range*: between the modes the loop must keep and the destabilised ones. Below
//!   `f_bad`, the lower edge of the lowest destabilised mode's band
//!   ([`super::notch_remedy::NotchedMode`]); above `f_keep`, the highest frequency below `f_bad`
//!   of the controller's stable oscillating poles of the plant modes below that mode (the rigid
//!   modes and the elastic ones the loop damps), at the judged speeds. A kept mode whose poles
//!   lie above `f_bad` (gyroscopic splitting can put a lower mode's forward whirl above a higher
//!   one's backward whirl) is checked with the rest.
//! - *The trials*: [`CORNERS`] corners spaced evenly in `ln f` over `[f_keep, f_bad]`, the
//!   highest first (the least phase lost at the kept modes), for each damping ratio of
//!   [`DAMPING_RATIOS`], until one is checked.
//! - *Checked* as a notch is: the law followed by the low-pass, discretised as the DSP runs it
//!   (PID + LQG: its gains designed again on that law), is stable on the converged whole rotor
//!   at every design speed, and the rigid modes keep at least
//!   [`super::notch_remedy::RIGID_DAMPING_KEPT`] of their least damping ratio. Otherwise each
//!   trial's least damped growing pole says why it fails: a destabilised mode that still grows
//!   (the corner is too high), or a kept mode (or a pole of the controller) that now grows or
//!   loses its damping (too low).

use super::notch_remedy::{
    trial_summary, FilterTrial, LoopAsBuilt, NotchSearch, NotchedMode, RIGID_DAMPING_KEPT,
};
use super::whole_rotor::{grows, LoopPole};
use super::{DesignError, Designer};
use crate::closedloop::modal_plant::ModalRotor;
use crate::input::LowPass;
use serde::Serialize;

/// Corners tried per damping ratio.
pub const CORNERS: usize = 10;
/// The damping ratios tried: Butterworth's flattest pass band, then less phase lag below the
/// corner for some peaking above.
pub const DAMPING_RATIOS: [f64; 2] = [std::f64::consts::FRAC_1_SQRT_2, 0.4];

/// One low-pass tried and what became of the loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LowPassTrial {
    pub low_pass: LowPass,
    /// Its least damped growing pole over the judged speeds, or over every design speed when
    /// it is stable at those (None: stable at all of them).
    pub worst: Option<LoopPole>,
    /// True when the corner is too low: that pole is of a mode the loop must keep or of the
    /// controller, or the rigid modes lose their damping; false when a destabilised mode still
    /// grows (too high).
    pub kept_mode_fails: bool,
    /// The rigid modes' least damping ratio over every design speed (None: not computed, the
    /// loop grows).
    pub rigid_damping_ratio: Option<f64>,
}

/// The result of the low-pass search (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LowPassSearch {
    /// `[f_keep, f_bad]`, Hz (module doc).
    pub range_hz: [f64; 2],
    /// Every trial, in the order tried.
    pub trials: Vec<LowPassTrial>,
    /// The first low-pass with which the loop is stable at every design speed and the rigid
    /// modes keep their damping (None: none of them).
    pub checked: Option<LowPass>,
    /// Low-passes tried with which the controller cannot be made (not in `trials`,
    /// [`super::notch_remedy::FilterTrial`]).
    pub undesignable: usize,
    /// The rigid modes' least damping ratio without the low-pass.
    pub rigid_damping_ratio: f64,
}

/// `f_keep` (module doc), below `f_bad`: None when no stable pole of a kept mode oscillates
/// there.
fn kept_top_hz(judged: &[&[LoopPole]], first_bad: usize, f_bad: f64) -> Option<f64> {
    judged
        .iter()
        .flat_map(|ps| ps.iter())
        .filter(|p| p.mode.is_some_and(|m| m < first_bad) && !grows(p))
        .map(|p| p.frequency_hz)
        .filter(|&f| f > 0.0 && f < f_bad)
        .reduce(f64::max)
}

/// The trial low-passes over `range` (module doc), in the order tried.
fn trial_low_passes(range: [f64; 2]) -> Vec<LowPass> {
    let ratio = range[1] / range[0];
    let mut out = Vec::new();
    for &damping_ratio in &DAMPING_RATIOS {
        for k in (0..CORNERS).rev() {
            let x = k as f64 / (CORNERS - 1) as f64;
            out.push(LowPass {
                frequency_hz: range[0] * ratio.powf(x),
                damping_ratio,
            });
        }
    }
    out
}

impl Designer<'_> {
    /// The notch search, then the low-pass search on the modes it found, of the controller whose
    /// poles as built are `built`, each filter judged by `trial`; no low-pass search when
    /// `low_pass` is false.
    pub(super) fn filter_searches(
        &self,
        rotor: &ModalRotor,
        (built, chain): (&LoopAsBuilt, &crate::control::SignalChain),
        trial: &FilterTrial,
        low_pass: bool,
    ) -> Result<(Option<NotchSearch>, Option<LowPassSearch>), DesignError> {
        let notch = self.notch_search(rotor, built, chain, trial)?;
        let low_pass = match &notch {
            Some(n) if low_pass => self.low_pass_search(rotor, built, &n.modes, trial)?,
            _ => None,
        };
        Ok((notch, low_pass))
    }

    /// The low-pass search (module doc) on the destabilised `modes` of the controller whose
    /// poles as built are `built`, each low-pass judged by `trial`; None when no elastic mode
    /// grows or no range lies between.
    pub(super) fn low_pass_search(
        &self,
        rotor: &ModalRotor,
        built: &LoopAsBuilt,
        modes: &[NotchedMode],
        trial: &FilterTrial,
    ) -> Result<Option<LowPassSearch>, DesignError> {
        let Some(first) = modes.iter().min_by_key(|m| m.mode) else {
            return Ok(None);
        };
        let f_bad = first.band_hz[0];
        let Some(keep) = kept_top_hz(&built.judged_poles(), first.mode, f_bad) else {
            return Ok(None);
        };
        let range_hz = [keep, f_bad];
        let (_, rigid0) = trial_summary(built.per_speed, rotor.rigid);
        let (mut trials, mut undesignable) = (Vec::new(), 0);
        for low_pass in trial_low_passes(range_hz) {
            let filters = (&[][..], Some(&low_pass));
            let outcome = match trial(filters, &built.judged_hz)? {
                Some((Some(w), _)) => Some((Some(w), None)),
                Some((None, _)) => trial(filters, built.speeds_hz)?.map(|(w, r)| (w, Some(r))),
                None => None,
            };
            let Some((worst, rigid)) = outcome else {
                undesignable += 1;
                continue;
            };
            let rigid = rigid.filter(|_| worst.is_none());
            let kept_mode_fails = worst.is_some_and(|p| p.mode.is_none_or(|m| m < first.mode))
                || rigid.is_some_and(|r| r < RIGID_DAMPING_KEPT * rigid0);
            let checked = worst.is_none() && rigid.is_some() && !kept_mode_fails;
            trials.push(LowPassTrial {
                low_pass: low_pass.clone(),
                worst,
                kept_mode_fails,
                rigid_damping_ratio: rigid,
            });
            if checked {
                return Ok(Some(LowPassSearch {
                    range_hz,
                    trials,
                    checked: Some(low_pass),
                    undesignable,
                    rigid_damping_ratio: rigid0,
                }));
            }
        }
        Ok(Some(LowPassSearch {
            range_hz,
            trials,
            checked: None,
            undesignable,
            rigid_damping_ratio: rigid0,
        }))
    }
}

/// The corner of a trial, Hz.
fn corner(t: &LowPassTrial) -> f64 {
    t.low_pass.frequency_hz
}

/// `mode 4 at 310.2 Hz, damping ratio -1.20e-3 at 400 Hz` (None: no pole).
fn pole_words(p: &LoopPole) -> String {
    let who = p
        .mode
        .map_or("a controller pole".to_string(), |m| format!("mode {m}"));
    format!(
        "{who} at {:.1} Hz, damping ratio {:.2e} at {} Hz",
        p.frequency_hz, p.damping_ratio, p.speed_hz
    )
}

impl LowPassSearch {
    /// The search's result in words (a clause of the remedy).
    pub fn words(&self) -> String {
        if let Some(lp) = &self.checked {
            return format!(
                "a low-pass ([controller.low_pass] frequency_hz = {:.1}, damping_ratio = {:.4}) \
                 (checked: stable on the whole rotor at every design speed, rigid modes' damping \
                 kept)",
                lp.frequency_hz, lp.damping_ratio
            );
        }
        let [lo, hi] = self.range_hz;
        let mut why = Vec::new();
        let too_high = self.trials.iter().filter(|t| !t.kept_mode_fails);
        if let Some(t) = too_high.min_by(|a, b| corner(a).total_cmp(&corner(b))) {
            let pole = t.worst.as_ref().map(pole_words).unwrap_or_default();
            why.push(format!(
                "with a corner of {:.0} Hz, the lowest that leaves one growing, a destabilised \
                 mode still grows ({pole})",
                corner(t)
            ));
        }
        let too_low = self.trials.iter().filter(|t| t.kept_mode_fails);
        if let Some(t) = too_low.max_by(|a, b| corner(a).total_cmp(&corner(b))) {
            let what = match (&t.worst, t.rigid_damping_ratio) {
                (Some(p), _) => format!("destabilises the modes it must keep ({})", pole_words(p)),
                (None, Some(r)) => format!(
                    "costs the rigid modes their damping (least damping ratio {r:.3} against \
                     {:.3} without it)",
                    self.rigid_damping_ratio
                ),
                (None, None) => String::new(),
            };
            why.push(format!(
                "with a corner of {:.0} Hz, the highest that fails so, it {what}",
                corner(t)
            ));
        }
        if self.undesignable > 0 {
            why.push(format!(
                "with {} of them PID + LQG's LQ gain or Kalman filter has no stabilising solution",
                self.undesignable
            ));
        }
        format!(
            "no low-pass between the kept modes ({lo:.0} Hz) and the destabilised ones \
             ({hi:.0} Hz) makes it stable ({} corners and damping ratios tried; {})",
            self.trials.len() + self.undesignable,
            why.join("; ")
        )
    }
}
