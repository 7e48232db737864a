//! The rotor with its AMB loops closed (as ROSS's magnetic bearing element models it): the loop
//! of the rotor file (controller kind, signal chain with its Padé delay, gains tuned or given)
//! around the AMB plant, with PID alone, PID + LQG or PID + LQ (ideal: full state measured),
//! its closed-loop modes at one speed, for `ambrotor modes --amb` and `ambrotor campbell --amb`.
//!
//! The vibration controllers need the design's LQ weight and Kalman filter
//! ([`Designer::vibration`]: the critical speeds up to the top speed asked for, the weight
//! search, the recovery search on the loop as built). The design recommends PID + LQG when its
//! loop is stable as built (targets met or not), else PID alone.
//!
//! [`Designer::amb_campbell`] closes the loop of one controller, as the DSP runs it, around the
//! whole rotor the machine's crossings are found on ([`Designer::crossing_rotor`]): its rotor
//! poles per speed, each with its plane mode and whirl, and their 1× crossings. PID + LQ feeds
//! back the design model's full state, which the whole rotor does not have: its points and
//! crossings are the design model's, marked ideal.

use super::acceptance::{crossings, LoopController};
use super::whole_campbell::{campbell_point, rotor_poles, MachineCritical};
use super::whole_rotor::LoopPole;
use super::{DesignError, Designer, SpeedPoint};
use crate::closedloop::lq::lqg_closed;
use crate::closedloop::lqg::{Estimator, RecoveryChoice};
use crate::fe::FeModel;
use crate::modal::Campbell;
use crate::statespace::StateSpace;
use serde::Serialize;

/// The LQ weight and the recovery the design chose, and the controller it recommends.
#[derive(Clone, Debug)]
pub struct VibrationDesign {
    pub weight: f64,
    pub recovery: RecoveryChoice,
    pub recommended: LoopController,
}

impl VibrationDesign {
    /// The LQ weight `weight` and the filter's recovery `recovery` with the controller they
    /// recommend: PID + LQG when its loop is stable as built (on the design model and the whole
    /// rotor; targets met or not, the design reports which), else PID alone.
    pub fn chosen(weight: f64, recovery: RecoveryChoice) -> Self {
        let recommended = if recovery.loop_check.stable {
            LoopController::Lqg
        } else {
            LoopController::Pid
        };
        VibrationDesign {
            weight,
            recovery,
            recommended,
        }
    }

    /// The vibration controllers of a design's synthesis (its LQ weight and recovery).
    pub fn of_synthesis(synthesis: &super::Synthesis) -> Self {
        Self::chosen(synthesis.weight.weight, synthesis.recovery.clone())
    }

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

    /// The design's vibration-controller stages (module doc) at the elastic 1× crossings of
    /// `campbell`, an open-loop Campbell diagram on [`Designer::critical_speed_grid`].
    pub fn vibration(&self, campbell: &Campbell) -> Result<VibrationDesign, DesignError> {
        let crit = self.critical_speeds_of(campbell)?;
        let weight = self.choose_weight(&crit)?.weight;
        let (_, band) = self.rigid_band(&self.augmented(0.0)?)?;
        let recovery = self.choose_recovery(&crit, weight, band, &self.chain)?;
        Ok(VibrationDesign::chosen(weight, recovery))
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

/// One controller's closed-loop Campbell diagram on the rotor as built ([`Designer::amb_campbell`]).
#[derive(Clone, Debug, Serialize)]
pub struct AmbCampbell {
    pub controller: LoopController,
    /// Plane modes of the whole rotor the loop was closed around; 0 for the design model.
    pub plane_modes: usize,
    /// True when the points are the design model's (PID + LQ: the full state measured).
    pub ideal: bool,
    /// Per speed: stability from every pole of the loop, the rotor's oscillating poles.
    pub points: Vec<SpeedPoint>,
    /// Per speed the rotor's oscillating poles with their plane mode and whirl (empty ideal).
    pub poles: Vec<Vec<LoopPole>>,
    /// The crossings with 1× (the machine's critical speeds for this controller).
    pub crossings: Vec<MachineCritical>,
}

impl AmbCampbell {
    /// The speeds (Hz) at which the loop is unstable, in the order of the points.
    pub fn unstable_speeds_hz(&self) -> Vec<f64> {
        (self.points.iter())
            .filter(|p| !p.stable)
            .map(|p| p.speed_hz)
            .collect()
    }
}

impl Designer<'_> {
    /// The loop of `ctrl` (the LQ weight and Kalman filter of `vib` for PID + LQ and PID + LQG;
    /// `vib` unused for PID) on the whole rotor `model` at `speeds_hz` (module doc); the
    /// crossings only when `with_crossings`.
    pub fn amb_campbell(
        &self,
        model: &FeModel,
        speeds_hz: &[f64],
        ctrl: LoopController,
        vib: Option<&VibrationDesign>,
        with_crossings: bool,
    ) -> Result<AmbCampbell, DesignError> {
        let top = speeds_hz.iter().copied().fold(0.0, f64::max);
        let law: Box<dyn Fn(f64) -> Result<StateSpace, DesignError> + Sync> = match (ctrl, vib) {
            (LoopController::Pid, _) => {
                let pid = self.pid_as_run()?;
                Box::new(move |_| Ok(pid.clone()))
            }
            (LoopController::Lqg, Some(v)) => {
                let (w, est) = (v.weight, v.estimator());
                Box::new(move |s| self.lqg_loop_controller(s, w, &est))
            }
            _ => return self.ideal_campbell(speeds_hz, ctrl, vib, with_crossings),
        };
        let rotor = self.crossing_rotor(model, top, &self.chain)?;
        let seen = self.seen_poles(&rotor, speeds_hz, &law)?;
        let crossings = if with_crossings {
            self.criticals_of(&rotor, &seen, &law)?
        } else {
            Vec::new()
        };
        Ok(AmbCampbell {
            controller: ctrl,
            plane_modes: rotor.len(),
            ideal: false,
            points: speeds_hz
                .iter()
                .zip(&seen)
                .map(|(&s, p)| campbell_point(s, p))
                .collect(),
            poles: seen.iter().map(|p| rotor_poles(p)).collect(),
            crossings,
        })
    }

    /// [`Designer::amb_campbell`] on the design model (PID + LQ, or no vibration design).
    fn ideal_campbell(
        &self,
        speeds_hz: &[f64],
        ctrl: LoopController,
        vib: Option<&VibrationDesign>,
        with_crossings: bool,
    ) -> Result<AmbCampbell, DesignError> {
        let points = speeds_hz
            .iter()
            .map(|&s| self.closed_loop_point_with(s, ctrl, vib))
            .collect::<Result<Vec<_>, _>>()?;
        let crossings = if with_crossings {
            crossings(&points)
                .iter()
                .map(MachineCritical::of_design_model)
                .collect()
        } else {
            Vec::new()
        };
        Ok(AmbCampbell {
            controller: ctrl,
            plane_modes: 0,
            ideal: true,
            points,
            poles: Vec::new(),
            crossings,
        })
    }
}
