//! Stage 3a of the design: the noise model of the Kalman filter of PID + LQG, the physical one
//! (`[controller.design] kalman_force_noise`, `kalman_sensor_noise`) with the loop-transfer
//! recovery current searched for the LQG targets at the critical speeds
//! ([`crate::closedloop::lqg::choose_recovery`]; the LQ gain there with the chosen weight),
//! each candidate judged on the loop as built at rest and at the critical speeds against the
//! same loop with the full-state LQ ([`crate::closedloop::loop_check`]): the sampled-data loop
//! of the DSP ([`super::digital`]) when the loop is sampled, else the continuous loop of the
//! design model (the chain's Padé); and on the whole rotor as built (`recovery_whole.rs`),
//! where a filter must destabilise no mode, the design model's or one it leaves out. When no
//! filter passes both, the one least negatively damped on the whole rotor is kept, and the
//! verdicts say it is unstable.
//!
//! The filter's degree of stability α ([`crate::closedloop::lqg`], module doc) is
//! `[controller.design] kalman_min_decay` (1/s) when given. By default the search tries
//! `α = ω_r`, `ω_r/3`, `ω_r/10` (ω_r the angular frequency of the lowest closed-loop rigid mode
//! at rest: a filter whose error settles within a radian of the slowest motion the loop
//! controls) and last the slowest decay of PID + LQ on the design model, and keeps the first
//! (largest) α with which some recovery current meets the targets (else the best search of
//! all α): the larger α, the better
//! damped the filter's own modes, which sit near the plant's lightly damped transmission zeros
//! and, crossing 1×, are excited by unbalance. Too large an α (twice ω_r on the
//! example) loses the recovery near those zeros: no recovery current then meets the targets.
//! `tests/suite/lqg.rs` checks the chosen α and σ_i against the targets on the example.

use super::{CriticalSpeeds, DesignError, Designer};
use crate::closedloop::augmented::Augmented;
use crate::closedloop::loop_check::{continuous_check_against, full_state_decays, slowest};
use crate::closedloop::lqg::{
    choose_recovery_with, design_model_response, Estimator, LoopCheck, LqgCase, LqgError,
    LqgResponse, LqgTargets, RecoveryChoice, RIGID_BAND_TOLERANCE_DB,
};
use crate::control::SignalChain;

/// The degrees of stability tried for the Kalman filter, as fractions of the angular frequency
/// of the lowest closed-loop rigid mode at rest, largest first (then the slowest decay of
/// PID + LQ): module doc.
pub const DEGREE_OF_STABILITY_STEPS: [f64; 3] = [1.0, 1.0 / 3.0, 0.1];

/// A candidate filter's verdict on the loop as built.
type Judge<'a> = Box<dyn Fn(&Estimator) -> Result<LoopCheck, DesignError> + 'a>;

/// A candidate filter's PID + LQG response at one critical speed over the response grid.
type Respond<'a> = Box<dyn Fn(&LqgCase, &Estimator) -> Result<Vec<f64>, DesignError> + 'a>;

impl From<LqgError> for DesignError {
    fn from(e: LqgError) -> Self {
        match e {
            LqgError::Care(c) => DesignError::Care(c),
            LqgError::StateSpace(s) => DesignError::StateSpace(s),
            LqgError::Dare(source) => DesignError::Dare {
                what: "discrete Kalman filter",
                source,
            },
        }
    }
}

impl Designer<'_> {
    /// The physical noise model of the rotor file, no recovery, no degree of stability.
    pub fn plain_estimator(&self) -> Estimator {
        Estimator {
            force_noise_n: self.options.kalman_force_noise_n,
            sensor_noise_m: self.options.kalman_sensor_noise_m,
            recovery_current_a: 0.0,
            min_decay_per_s: 0.0,
        }
    }

    /// The recovery current for LQ weight `weight`: every elastic peak at every critical speed
    /// cut by the target reduction, the rigid-mode band (`rigid_band_hz`) changed by at most
    /// [`RIGID_BAND_TOLERANCE_DB`], and the loop as built stable with the margin at rest and at
    /// every critical speed: on `chain`, the DSP's sampled-data loop or the continuous one,
    /// on the design model and on the whole rotor (`recovery_whole.rs`).
    pub fn choose_recovery(
        &self,
        crit: &CriticalSpeeds,
        weight: f64,
        rigid_band_hz: [f64; 2],
        chain: &SignalChain,
    ) -> Result<RecoveryChoice, DesignError> {
        crate::computations::count_recovery_search();
        let ks = crit
            .augmented
            .iter()
            .map(|a| Ok(self.lq_at(a, weight)?.k))
            .collect::<Result<Vec<_>, DesignError>>()?;
        let cases: Vec<LqgCase> = (0..crit.speeds_hz.len())
            .map(|i| LqgCase {
                speed_hz: crit.speeds_hz[i],
                augmented: &crit.augmented[i],
                k: &ks[i],
                modes_hz: &crit.modes_hz[i],
                pid: &crit.pid[i],
            })
            .collect();
        let targets = LqgTargets {
            reduction_db: self.options.target_reduction_db,
            rigid_band_db: RIGID_BAND_TOLERANCE_DB,
            peak_band: self.options.peak_band,
            rigid_band_hz,
        };
        // Judged at rest and at every critical speed; α from PID + LQ there (module doc).
        let aug0 = self.augmented(0.0)?;
        let k0 = self.lq_at(&aug0, weight)?.k;
        let all: Vec<LqgCase> = std::iter::once(LqgCase {
            speed_hz: 0.0,
            augmented: &aug0,
            k: &k0,
            modes_hz: &[],
            pid: &[],
        })
        .chain(cases.iter().map(|c| LqgCase { ..*c }))
        .collect();
        let full_lq = full_state_decays(&all)?;
        let alphas = self.degrees_of_stability(&aug0, &full_lq)?;
        let judge = self.recovery_judge(&all, full_lq, weight, chain, crit)?;
        let respond = self.recovery_response(crit, weight)?;
        self.search_alphas(&cases, &targets, &crit.hz, &alphas, &*respond, &*judge)
    }

    /// The filter degrees of stability the search tries (module doc), largest first.
    fn degrees_of_stability(
        &self,
        aug0: &Augmented,
        full_lq: &[f64],
    ) -> Result<Vec<f64>, DesignError> {
        Ok(match self.options.kalman_min_decay_per_s {
            Some(a) => vec![a],
            None => {
                let floor = slowest(full_lq).max(0.0);
                let lowest_rigid_hz = self.rigid_band(aug0)?.0.first().copied().unwrap_or(0.0);
                let w = 2.0 * std::f64::consts::PI * lowest_rigid_hz;
                DEGREE_OF_STABILITY_STEPS
                    .iter()
                    .map(|f| f * w)
                    .filter(|a| *a > floor)
                    .chain(std::iter::once(floor))
                    .collect()
            }
        })
    }

    /// A candidate filter's verdict at the speeds of `all`: on the design model's loop as built
    /// (`chain`: sampled or continuous) against PID + LQ's decays `full_lq`, and, for a sampled
    /// loop, on the whole rotor of `crit` (when it has one) there and at the top of its crossing
    /// search (`recovery_whole.rs`).
    fn recovery_judge<'a>(
        &'a self,
        all: &'a [LqgCase<'a>],
        full_lq: Vec<f64>,
        weight: f64,
        chain: &'a SignalChain,
        crit: &CriticalSpeeds,
    ) -> Result<Judge<'a>, DesignError> {
        let judged: Vec<f64> = all.iter().map(|c| c.speed_hz).collect();
        let mut on_rotor = judged.clone();
        let top = crit.grid_hz.iter().copied().fold(0.0, f64::max);
        if top > judged.iter().copied().fold(0.0, f64::max) {
            on_rotor.push(top);
        }
        let whole = match crit.rotor.as_ref() {
            Some(r) if chain.is_sampled() => {
                Some(self.whole_rotor_judge(&on_rotor, weight, chain, r)?)
            }
            _ => None,
        };
        let on_whole = move |check: LoopCheck, est: &Estimator| -> Result<LoopCheck, DesignError> {
            Ok(match &whole {
                Some(w) => check.with_whole_rotor(self.whole_rotor_check(w, est)?),
                None => check,
            })
        };
        Ok(match chain.sample_time_s() {
            Some(t) => {
                let sc = judged
                    .iter()
                    .map(|&s| self.sampled_case(s, weight, chain))
                    .collect::<Result<Vec<_>, _>>()?;
                let full = sc
                    .iter()
                    .map(|c| self.sampled_radius(c, None, chain))
                    .collect::<Result<Vec<_>, _>>()?;
                Box::new(move |est: &Estimator| {
                    let rho = sc
                        .iter()
                        .map(|c| self.sampled_radius(c, Some(est), chain))
                        .collect::<Result<Vec<_>, _>>()?;
                    let check = LoopCheck::sampled(judged.clone(), &rho, &full, t);
                    on_whole(check, est)
                })
            }
            None => Box::new(move |e: &Estimator| {
                Ok(continuous_check_against(all, e, full_lq.clone())?)
            }),
        })
    }

    /// The figures on the loop as built: the design model itself with an ideal chain, else
    /// the exact loop of the DSP's PID + LQG (module `exact`), its model and LQ gain at each
    /// critical speed computed once.
    fn recovery_response<'a>(
        &'a self,
        crit: &'a CriticalSpeeds,
        weight: f64,
    ) -> Result<Respond<'a>, DesignError> {
        let hz = &crit.hz;
        if self.chain_is_ideal() {
            return Ok(Box::new(|c: &LqgCase, e: &Estimator| {
                Ok(design_model_response(c, e, hz)?)
            }));
        }
        let dsp = crit
            .speeds_hz
            .iter()
            .map(|&s| {
                let (aug, k) = self.dsp_model(s, weight)?;
                Ok((s, aug, k))
            })
            .collect::<Result<Vec<_>, DesignError>>()?;
        Ok(Box::new(move |c: &LqgCase, e: &Estimator| {
            let (s, aug, k) =
                dsp.iter()
                    .find(|d| d.0 == c.speed_hz)
                    .ok_or(DesignError::NoDspModel {
                        speed_hz: c.speed_hz,
                    })?;
            let ctrl = self.lqg_loop_controller_on(aug, k, e)?;
            self.exact_response(*s, &ctrl, hz)
        }))
    }

    /// The recovery search at each degree of stability of `alphas` in turn: the first (largest)
    /// α with which the targets are met, else the best of the searches (a filter accepted
    /// before one rejected, then the closer; the later of equals).
    fn search_alphas(
        &self,
        cases: &[LqgCase],
        targets: &LqgTargets,
        hz: &[f64],
        alphas: &[f64],
        respond: &LqgResponse<'_, DesignError>,
        judge: &dyn Fn(&Estimator) -> Result<LoopCheck, DesignError>,
    ) -> Result<RecoveryChoice, DesignError> {
        let key = |c: &RecoveryChoice| {
            let lc = &c.loop_check;
            let rank = if lc.accepted() {
                0.0
            } else {
                lc.rejected_rank()
            };
            (lc.accepted(), rank)
        };
        let mut tried = Vec::new();
        let mut choice: Option<RecoveryChoice> = None;
        for &alpha in alphas {
            let base = Estimator {
                min_decay_per_s: alpha,
                ..self.plain_estimator()
            };
            let c = choose_recovery_with(cases, base, targets, hz, respond, judge)?;
            tried.extend(c.search.iter().cloned());
            let met = c.met;
            if met || choice.as_ref().is_none_or(|b| key(&c) >= key(b)) {
                choice = Some(c);
            }
            if met {
                break;
            }
        }
        let mut choice = choice.ok_or(DesignError::NoFilterToTry)?;
        choice.search = tried;
        if let Some(why) = choice.unmet.as_mut() {
            let list: Vec<String> = alphas.iter().map(|a| format!("{a:.3}")).collect();
            why.push_str(&format!(
                "; filter degrees of stability α tried: {} 1/s ({:.3} kept)",
                list.join(", "),
                choice.estimator.min_decay_per_s
            ));
        }
        Ok(choice)
    }
}
