//! Stage 3a of the design: the noise model of the Kalman filter of PID + LQG, the physical one
//! (`[controller.design] kalman_force_noise`, `kalman_sensor_noise`) with the loop-transfer
//! recovery current searched for the LQG targets at the critical speeds
//! ([`crate::closedloop::lqg::choose_recovery`]; the LQ gain there with the chosen weight),
//! each candidate judged on the loop as built at rest and at the critical speeds: the
//! sampled-data loop of the DSP ([`super::digital`]) when the loop is sampled, else the
//! continuous loop of the design model (the chain's Padé).

use super::digital::SampledLoop;
use super::{CriticalSpeeds, DesignError, Designer};
use crate::closedloop::lqg::{
    choose_recovery, continuous_check, Estimator, LoopCheck, LqgCase, LqgError, LqgTargets,
    RecoveryChoice, RIGID_BAND_TOLERANCE_DB,
};

/// A candidate filter's verdict on the loop as built.
type Judge<'a> = Box<dyn Fn(&Estimator) -> Result<LoopCheck, DesignError> + 'a>;

impl From<LqgError> for DesignError {
    fn from(e: LqgError) -> Self {
        match e {
            LqgError::Care(c) => DesignError::Care(c),
            LqgError::StateSpace(s) => DesignError::StateSpace(s),
            e @ LqgError::Dare(_) => DesignError::Invalid(e.to_string()),
        }
    }
}

impl Designer<'_> {
    /// The physical noise model of the rotor file, no recovery.
    pub fn plain_estimator(&self) -> Estimator {
        Estimator {
            force_noise_n: self.options.kalman_force_noise_n,
            sensor_noise_m: self.options.kalman_sensor_noise_m,
            recovery_current_a: 0.0,
        }
    }

    /// The recovery current for LQ weight `weight`: every elastic peak at every critical speed
    /// cut by the target reduction, the rigid-mode band (`rigid_band_hz`) changed by at most
    /// [`RIGID_BAND_TOLERANCE_DB`], and the loop as built stable with the margin at rest and at
    /// every critical speed: `sampled` (the DSP's sampled-data loop), else the continuous one.
    pub fn choose_recovery(
        &self,
        crit: &CriticalSpeeds,
        weight: f64,
        rigid_band_hz: [f64; 2],
        sampled: Option<&SampledLoop>,
    ) -> Result<RecoveryChoice, DesignError> {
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
        let judged: Vec<f64> = std::iter::once(0.0).chain(crit.speeds_hz.clone()).collect();
        let judge: Judge = match sampled {
            Some(lp) => {
                let sc = judged
                    .iter()
                    .map(|&s| self.sampled_case(s, weight, lp))
                    .collect::<Result<Vec<_>, _>>()?;
                Box::new(move |est: &Estimator| {
                    let rho = sc
                        .iter()
                        .map(|c| self.sampled_radius(c, est, lp))
                        .collect::<Result<Vec<_>, _>>()?;
                    Ok(LoopCheck::sampled(judged.clone(), rho, lp.sample_time_s))
                })
            }
            None => {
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
                return choose_recovery(&cases, self.plain_estimator(), &targets, &crit.hz, &|e| {
                    Ok::<_, DesignError>(continuous_check(&all, e)?)
                });
            }
        };
        choose_recovery(&cases, self.plain_estimator(), &targets, &crit.hz, &*judge)
    }
}
