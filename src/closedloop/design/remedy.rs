//! What would make a controller that is unstable as built stable: a search on the same loop
//! (the converged whole rotor, the file's chain, the DSP's rule) with one thing changed.
//!
//! - *Sample rate* (PID alone): the law discretised by the chain's rule at `f = m f_file` for
//!   the multiples `m` of [`RATE_MULTIPLES`] (up to [`MAX_REMEDY_RATE_HZ`]), the plant sampled
//!   with the hold at the same rate, every other element (the delay in seconds, the lags) as in
//!   the file: the lowest rate tried at which the loop is stable. PID + LQG is not searched
//!   over the rate: its Kalman filter and LQ gain are designed for the file's rate.
//! - *Delay* (both, at the file's rate, the controller unchanged): the largest delay
//!   `τ ≤ τ_file` at which the loop is stable, by bisection ([`DELAY_BISECTIONS`] halvings of
//!   `[0, τ_file]`), when it is stable with no delay at all.
//! - *Notch filters* and *a low-pass* (both) on the elastic modes the controller drives
//!   unstable, checked on the whole rotor at every design speed ([`super::notch_remedy`],
//!   [`super::low_pass_remedy`]), from its poles as the verdict solved them. PID + LQG's LQ gain
//!   and Kalman filter are designed on the law with its filters, so each filter it tries is
//!   written into the file and they are designed again ([`super::lqg_remedy`]). PID + LQ feeds
//!   back the design model's state, which the rotor does not have: no loop as built, no remedy.
//!
//! Each trial is judged at the speeds where the loop as built is unstable (at most
//! [`MAX_REMEDY_SPEEDS`] of them, evenly picked, the first and the last kept): stable there
//! means every pole with `Re s` (or `ln|z|/T`) not growing ([`super::whole_rotor::grows`]).

use super::lqg_remedy::LqgRecipe;
use super::notch_remedy::LoopAsBuilt;
use super::whole_rotor::{close, grows, poles, ControllerOnRotor};
use super::{DesignError, Designer, GainTable, LoopController};
use crate::closedloop::modal_plant::ModalRotor;
use crate::control::{discrete_controller, loop_plant, AxisChain, SignalChain};
use crate::input::{LowPass, NotchFilter};
use crate::statespace::StateSpace;
use serde::Serialize;
use std::f64::consts::PI;

/// The multiples of the file's sample rate tried.
pub const RATE_MULTIPLES: [f64; 9] = [1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 32.0];
/// The fastest sample rate tried, Hz (a fast FPGA-based AMB controller).
pub const MAX_REMEDY_RATE_HZ: f64 = 200_000.0;
/// Halvings of the delay interval (2^-12 of the file's delay: far finer than any DSP timing).
pub const DELAY_BISECTIONS: usize = 12;
/// The most speeds a trial is judged at.
pub const MAX_REMEDY_SPEEDS: usize = 8;

/// What would make one controller stable (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Remedy {
    pub controller: LoopController,
    /// The speeds the trials were judged at, Hz.
    pub judged_at_speeds_hz: Vec<f64>,
    /// The sample rates tried, Hz (empty: not searched).
    pub sample_rates_tried_hz: Vec<f64>,
    /// The lowest of them at which the loop is stable, Hz (None: none of them).
    pub stable_at_sample_rate_hz: Option<f64>,
    /// The file's delay, s (None: the file gives none, not searched).
    pub file_delay_s: Option<f64>,
    /// Stable with no delay at all (None: not searched).
    pub stable_without_delay: Option<bool>,
    /// The largest delay at which it is stable, s (None: not even without one, or not searched).
    pub stable_below_delay_s: Option<f64>,
    /// The notch filters tried on the destabilised elastic modes (None: not searched).
    pub notch: Option<super::notch_remedy::NotchSearch>,
    /// The low-passes tried below the destabilised elastic modes (None: not searched).
    pub low_pass: Option<super::low_pass_remedy::LowPassSearch>,
}

/// Up to [`MAX_REMEDY_SPEEDS`] of `speeds`, evenly picked, the first and last kept.
fn pick(speeds: &[f64]) -> Vec<f64> {
    let n = speeds.len();
    if n <= MAX_REMEDY_SPEEDS {
        return speeds.to_vec();
    }
    (0..MAX_REMEDY_SPEEDS)
        .map(|i| speeds[i * (n - 1) / (MAX_REMEDY_SPEEDS - 1)])
        .collect()
}

/// The longest delay of `chain`'s axes, None when none has one.
fn longest_delay(chain: &SignalChain) -> Option<f64> {
    chain
        .axes
        .iter()
        .filter_map(AxisChain::delay)
        .reduce(f64::max)
}

impl Designer<'_> {
    /// Stable at every speed of `speeds` on `rotor` with `chain` (sampled at its rate, or the
    /// continuous loop, delay by Padé), with the controller `ctrl(speed)`.
    fn stable_trial(
        &self,
        rotor: &ModalRotor,
        speeds: &[f64],
        chain: &SignalChain,
        ctrl: &dyn Fn(f64) -> Result<StateSpace, DesignError>,
    ) -> Result<bool, DesignError> {
        let t = chain.sample_time_s();
        for &s in speeds {
            let plant = rotor.plant(self.spec, 2.0 * PI * s)?;
            let axis = super::exact::axis_plant(&plant, &self.axes, false)?;
            let g = loop_plant(&axis, chain)?;
            if poles(&close(&g, &ctrl(s)?)?, t, s, None)?.iter().any(grows) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The lowest rate of [`RATE_MULTIPLES`] at which PID alone is stable, and the rates tried.
    fn rate_search(
        &self,
        rotor: &ModalRotor,
        speeds: &[f64],
        chain: &SignalChain,
    ) -> Result<(Vec<f64>, Option<f64>), DesignError> {
        let pid = self.pid_controller()?;
        let (t_file, rule) = chain.dsp_sampling()?;
        let f_file = 1.0 / t_file;
        let rates: Vec<f64> = RATE_MULTIPLES
            .iter()
            .map(|m| m * f_file)
            .filter(|f| *f <= MAX_REMEDY_RATE_HZ)
            .collect();
        for &f in &rates {
            let t = 1.0 / f;
            let law = discrete_controller(&pid, t, rule)?;
            let trial = chain.clone().with_sample_rate(f);
            if self.stable_trial(rotor, speeds, &trial, &|_| Ok(law.clone()))? {
                return Ok((rates, Some(f)));
            }
        }
        Ok((rates, None))
    }

    /// Stable without delay, and the largest stable delay, for the controller `ctrl` at the
    /// file's rate (None: the file has no delay).
    fn delay_search(
        &self,
        rotor: &ModalRotor,
        speeds: &[f64],
        chain: &SignalChain,
        ctrl: &dyn Fn(f64) -> Result<StateSpace, DesignError>,
    ) -> Result<Option<(bool, Option<f64>)>, DesignError> {
        let Some(tau) = longest_delay(chain) else {
            return Ok(None);
        };
        let stable_at =
            |f: f64| self.stable_trial(rotor, speeds, &chain.with_delays_scaled(f), ctrl);
        if !stable_at(0.0)? {
            return Ok(Some((false, None)));
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..DELAY_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if stable_at(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(Some((true, Some(lo * tau))))
    }

    /// The remedy of one unstable controller (module doc), the filters checked over
    /// `speeds_hz`; `built` are its poles as built per speed of `speeds_hz`, `recipe` what
    /// PID + LQG is designed from. None for a stable controller.
    pub(super) fn remedy_for(
        &self,
        rotor: &ModalRotor,
        (verdict, built): (&ControllerOnRotor, &[Vec<super::whole_rotor::LoopPole>]),
        (dsp, speeds_hz, recipe): (&GainTable, &[f64], &LqgRecipe),
        chain: &SignalChain,
    ) -> Result<Option<Remedy>, DesignError> {
        if verdict.stable {
            return Ok(None);
        }
        let speeds = pick(&verdict.unstable_speeds_hz);
        let pid = self.pid_as_run()?;
        let ctrl: Box<dyn Fn(f64) -> Result<StateSpace, DesignError>> = match verdict.controller {
            LoopController::Lqg => Box::new(|s| self.lqg_from_table(s, dsp)),
            _ => Box::new(move |_| Ok(pid.clone())),
        };
        let (rates, at_rate) = match verdict.controller {
            LoopController::Pid if chain.is_sampled() => self.rate_search(rotor, &speeds, chain)?,
            _ => (Vec::new(), None),
        };
        let delay = self.delay_search(rotor, &speeds, chain, ctrl.as_ref())?;
        let as_built = LoopAsBuilt {
            speeds_hz,
            per_speed: built,
            judged_hz: speeds.clone(),
        };
        let on_pid =
            |f: (&[NotchFilter], Option<&LowPass>), s: &[f64]| self.pid_filter_trial(rotor, f, s);
        let on_lqg = |f: (&[NotchFilter], Option<&LowPass>), s: &[f64]| {
            self.lqg_filter_trial(rotor, f, s, recipe)
        };
        let (notch, low_pass) = match verdict.controller {
            LoopController::Pid => {
                self.filter_searches(rotor, (&as_built, chain), &on_pid, true)?
            }
            LoopController::Lqg => {
                let lp = self.lqg_may_add_low_pass();
                self.filter_searches(rotor, (&as_built, chain), &on_lqg, lp)?
            }
            LoopController::Lq => (None, None),
        };
        Ok(Some(Remedy {
            controller: verdict.controller,
            judged_at_speeds_hz: speeds,
            sample_rates_tried_hz: rates,
            stable_at_sample_rate_hz: at_rate,
            file_delay_s: longest_delay(chain),
            stable_without_delay: delay.map(|d| d.0),
            stable_below_delay_s: delay.and_then(|d| d.1),
            notch,
            low_pass,
        }))
    }
}

impl Remedy {
    /// The search's result in words (a clause after "To stabilise it:").
    pub fn words(&self) -> String {
        let mut parts = Vec::new();
        if let (Some(first), Some(last)) = (
            self.sample_rates_tried_hz.first(),
            self.sample_rates_tried_hz.last(),
        ) {
            parts.push(match self.stable_at_sample_rate_hz {
                Some(f) => format!("a sample rate of {f:.0} Hz (the lowest tried that is stable)"),
                None => format!(
                    "no sample rate from {first:.0} to {last:.0} Hz makes it stable (searched)"
                ),
            });
        }
        match (
            self.file_delay_s,
            self.stable_without_delay,
            self.stable_below_delay_s,
        ) {
            (Some(_), Some(true), Some(d)) => parts.push(format!(
                "a delay under {:.1} µs (the file has {:.1} µs)",
                d * 1e6,
                self.file_delay_s.unwrap_or(0.0) * 1e6
            )),
            (Some(_), Some(false), _) => {
                parts.push("not even with no delay at all (searched)".to_string())
            }
            _ => {}
        }
        parts.extend(self.notch.as_ref().map(|n| n.words()));
        parts.extend(self.low_pass.as_ref().map(|n| n.words()));
        if self.controller == LoopController::Lqg
            && (self.notch.is_some() || self.low_pass.is_some())
        {
            parts.push(
                "each filter tried written into the rotor file, PID + LQG's LQ gain and Kalman \
                 filter designed again with it (the design's LQ weight and noise model)"
                    .to_string(),
            );
        }
        parts.join("; ")
    }

    /// The filter the verdict names as not tried for this controller (None: both searched).
    pub fn untried_filter(&self) -> Option<&'static str> {
        match (self.controller, &self.notch, &self.low_pass) {
            (LoopController::Lq, _, _) => Some("a notch or low-pass"),
            (_, Some(_), Some(_)) => None,
            (_, Some(_), None) => Some("a low-pass"),
            (_, None, Some(_)) => Some("a notch"),
            (_, None, None) => Some("a notch or low-pass"),
        }
    }
}
