//! The rotor on its AMBs with the loops of the rotor file closed, one controller at a time
//! (`ambrotor modes --amb`, `ambrotor campbell --amb`, API 617 Level I): the controllers are the
//! study's synthesis ([`Study::synthesis`]: the PID gains, LQ weight and Kalman filter that
//! `ambrotor design` reports and the DSP runs), never a synthesis of their own; and the
//! controller's frequency response as built ([`ControllerBode`]).

use super::{Study, StudyError};
use crate::closedloop::{AmbCampbell, Designer, LoopController, Synthesis, VibrationDesign};
use faer::c64;
use std::f64::consts::PI;

/// One controller's closed-loop modes on the rotor as built ([`Study::amb_campbell`]) and how
/// that controller was chosen.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AmbCampbellStudy {
    pub campbell: AmbCampbell,
    /// The controller's label with the file's radial law (`PID + LQG (transfer function)`).
    pub label: String,
    /// Why this controller: asked for, or the design's recommendation and its reason.
    pub chosen_by: String,
}

/// The frequency response of the first axis's controller as built (its Bode plot).
#[derive(Clone, Debug)]
pub struct ControllerBode {
    /// The axis whose controller it is.
    pub axis: String,
    /// True when the controller is the file's own (not the filter and lead-lag of eq. 27).
    pub as_given: bool,
    pub hz: Vec<f64>,
    /// `C(jω)` per frequency, A/m.
    pub response: Vec<c64>,
}

impl ControllerBode {
    /// The response of `synthesis`'s first loop's controller on `hz` (Hz).
    pub fn of(synthesis: &Synthesis, hz: Vec<f64>) -> Result<Self, StudyError> {
        let controller = synthesis.loops[0]
            .controller()
            .map_err(crate::closedloop::DesignError::from)?;
        let omegas: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
        let response = controller
            .freqresp(&omegas)
            .map_err(crate::closedloop::DesignError::from)?
            .siso(0, 0);
        Ok(ControllerBode {
            axis: synthesis.axes[0].name.clone(),
            as_given: synthesis.pids.is_empty(),
            hz,
            response,
        })
    }
}

/// The speed grid of the design whose controllers a loop over speeds up to `top_hz` uses: the
/// default design's ([`super::stability::design_speeds_hz`]) when it covers them, else 41
/// speeds from 0 to `top_hz`.
pub fn design_grid_covering(top_hz: f64) -> Vec<f64> {
    let grid = super::stability::design_speeds_hz();
    let covered = grid.last().is_some_and(|&t| t >= top_hz);
    if covered {
        grid
    } else {
        (0..41).map(|i| top_hz * i as f64 / 40.0).collect()
    }
}

impl Study {
    /// The loop of `controller` (None: the one the design recommends) with the controllers of
    /// the synthesis of the design over `design_speeds_hz` (computed once and shared with that
    /// design). PID alone asked of a study without that synthesis takes the loop of its first
    /// stage ([`Designer::new`]: the same PID gains) without the rest of the synthesis.
    pub(crate) fn controllers_of(
        &self,
        controller: Option<LoopController>,
        design_speeds_hz: &[f64],
    ) -> Result<(Designer<'_>, Option<VibrationDesign>), StudyError> {
        let erom = self.erom()?;
        let synthesis = match (controller, self.computed_synthesis(design_speeds_hz)) {
            (_, Some(s)) => s,
            (Some(LoopController::Pid), None) => {
                let d = Designer::new(&self.spec, erom, &self.spec.controller.design)?;
                return Ok((d, None));
            }
            (_, None) => self.synthesis(design_speeds_hz)?,
        };
        let d = Designer::of_synthesis(&self.spec, erom, synthesis)?;
        Ok((d, Some(VibrationDesign::of_synthesis(synthesis))))
    }

    /// The closed-loop modes of `controller` (None: the design's recommendation) on the whole
    /// rotor as built (PID + LQ: the design model, ideal) at `speeds_hz`, with their 1×
    /// crossings when `crossings`; the controllers of the design over
    /// [`design_grid_covering`] the speeds.
    pub fn amb_campbell(
        &self,
        speeds_hz: &[f64],
        controller: Option<LoopController>,
        crossings: bool,
    ) -> Result<AmbCampbellStudy, StudyError> {
        let top = speeds_hz.iter().copied().fold(0.0, f64::max);
        let grid = design_grid_covering(top);
        let (d, vib) = self.controllers_of(controller, &grid)?;
        let (ctrl, chosen_by) = match (controller, &vib) {
            (Some(c), _) => (c, "--controller".to_string()),
            (None, Some(v)) => (v.recommended, recommendation_words(v.recommended)),
            (None, None) => (LoopController::Pid, "--controller".to_string()),
        };
        let model = self.model();
        let campbell = d.amb_campbell(model, speeds_hz, ctrl, vib.as_ref(), crossings)?;
        let label = ctrl.label_with(crate::control::radial_law_name(&self.spec));
        Ok(AmbCampbellStudy {
            campbell,
            label,
            chosen_by,
        })
    }
}

/// Why the design recommends `c`: PID + LQG when its loop is stable as built.
fn recommendation_words(c: LoopController) -> String {
    let why = if c == LoopController::Lqg {
        "its PID + LQG loop is stable as built"
    } else {
        "its PID + LQG loop is not stable as built"
    };
    format!("no --controller: recommended by the design ({why})")
}
