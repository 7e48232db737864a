//! Stage 3a of the design: the noise model of the Kalman filter of PID + LQG, the physical one
//! (`[controller.design] kalman_force_noise`, `kalman_sensor_noise`) with the loop-transfer
//! recovery current searched for the LQG targets at the critical speeds
//! ([`crate::closedloop::lqg::choose_recovery`]; the LQ gain there with the chosen weight).

use super::{CriticalSpeeds, DesignError, Designer};
use crate::closedloop::lqg::{
    choose_recovery, Estimator, LqgCase, LqgError, LqgTargets, RecoveryChoice,
    RIGID_BAND_TOLERANCE_DB,
};

impl From<LqgError> for DesignError {
    fn from(e: LqgError) -> Self {
        match e {
            LqgError::Care(c) => DesignError::Care(c),
            LqgError::StateSpace(s) => DesignError::StateSpace(s),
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
    /// [`RIGID_BAND_TOLERANCE_DB`].
    pub fn choose_recovery(
        &self,
        crit: &CriticalSpeeds,
        weight: f64,
        rigid_band_hz: [f64; 2],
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
        Ok(choose_recovery(
            &cases,
            self.plain_estimator(),
            &targets,
            &crit.hz,
        )?)
    }
}
