//! The rotor with its AMB loops closed (as ROSS's magnetic bearing element models it): the loop
//! of the rotor file (controller kind, signal chain with its Padé delay, gains tuned or given)
//! around the AMB plant, with PID alone, PID + LQG or PID + LQ (ideal: full state measured),
//! its closed-loop modes at one speed, for `ambrotor modes --amb` and `ambrotor campbell --amb`.
//!
//! The vibration controllers need the design's LQ weight and Kalman filter
//! ([`Designer::vibration`]: the critical speeds up to the top speed asked for, the weight
//! search, the recovery search on the loop as built). The design recommends PID + LQG when the
//! recovery met its targets with a stable loop, else PID alone.

use super::acceptance::LoopController;
use super::{DesignError, Designer, SpeedPoint};
use crate::closedloop::lq::lqg_closed;
use crate::closedloop::lqg::{Estimator, RecoveryChoice};
use crate::fe::FeModel;

/// The LQ weight and the recovery the design chose, and the controller it recommends.
#[derive(Clone, Debug)]
pub struct VibrationDesign {
    pub weight: f64,
    pub recovery: RecoveryChoice,
    pub recommended: LoopController,
}

impl VibrationDesign {
    /// The noise model of the chosen Kalman filter.
    pub fn estimator(&self) -> Estimator {
        self.recovery.estimator
    }
}

impl Designer<'_> {
    /// Modes (oscillating eigenvalues of `A − B_U C`, lowest first, with their damping ratio)
    /// and stability of the PID loop at `speed_hz`.
    pub fn closed_loop_point(&self, speed_hz: f64) -> Result<SpeedPoint, DesignError> {
        let a = self.augmented(speed_hz)?;
        self.point(speed_hz, &a.closed(None))
    }

    /// The design's vibration-controller stages up to `top_hz` (module doc).
    pub fn vibration(&self, model: &FeModel, top_hz: f64) -> Result<VibrationDesign, DesignError> {
        let crit = self.critical_speeds_hz(model, &[0.0, top_hz.max(1.0)])?;
        let weight = self.choose_weight(&crit)?.weight;
        let (_, band) = self.rigid_band(&self.augmented(0.0)?)?;
        let sampled = self.sampled_loop_of_file()?;
        let recovery = self.choose_recovery(&crit, weight, band, sampled.as_ref())?;
        let recommended = if recovery.met && recovery.loop_check.stable {
            LoopController::Lqg
        } else {
            LoopController::Pid
        };
        Ok(VibrationDesign {
            weight,
            recovery,
            recommended,
        })
    }

    /// The closed-loop modes at `speed_hz` with controller `ctrl` (the LQ gain and the Kalman
    /// filter of `vib` scheduled at that speed; `vib` unused for PID).
    pub fn closed_loop_point_with(
        &self,
        speed_hz: f64,
        ctrl: LoopController,
        vib: Option<&VibrationDesign>,
    ) -> Result<SpeedPoint, DesignError> {
        let Some(v) = vib.filter(|_| ctrl != LoopController::Pid) else {
            return self.closed_loop_point(speed_hz);
        };
        let a = self.augmented(speed_hz)?;
        let (k, l) = self.scheduled(&a, v.weight, &v.estimator())?;
        match ctrl {
            LoopController::Lq => self.point(speed_hz, &a.closed(Some(&k))),
            _ => self.point(speed_hz, &lqg_closed(&a, &a, &k, &l)?.a().to_owned()),
        }
    }
}
