//! The notch and low-pass remedies of PID + LQG (the controller the DSP runs) when it drives
//! elastic modes unstable on the whole rotor: the searches of PID alone
//! ([`super::notch_remedy`], [`super::low_pass_remedy`]) with each trial filter written into
//! the rotor file and PID + LQG designed again on it.
//!
//! *Where the filter goes.* On the law's output, where `[[controller.notch_filter]]` and
//! `[controller.low_pass]` put it (after the law of each axis, before the amplifier). The LQ term
//! enters the law's input (`U = −y_m − K z`, [`Designer::lqg_controller_of`]), so the filter acts
//! on the whole command, the PID's and the LQ term's, and the Kalman predictor takes the current
//! the DSP commands, after the filter: its model of the plant's input stays right. A filter on
//! the measured signal before the estimator would feed it a signal its model (the plant part
//! alone) does not produce, the filter's phase at the rigid modes in every innovation; modelling
//! that is a design again. So the command path is where a DSP engineer puts it, and where the
//! file does.
//!
//! *The loop as built with the filter.* The rotor file with the filter written in: its DSP's
//! model ([`Designer::dsp_augmented`]) carries the filter's states, and the DSP's LQ gain and
//! Kalman filter are designed on it. Each trial makes them again at every speed it is judged at
//! ([`Designer::lqg_loop_controller`], the DSP's difference equations at a grid speed of its
//! table), at the LQ weight and the Kalman filter's noise model the design chose for the file
//! ([`LqgRecipe`]; the weight and recovery searches, a design's worth each, are not run again),
//! and closes it, as the verdict does, around the converged whole rotor with the file's chain.
//!
//! *Cost.* A trial at `n` speeds is `n` LQ designs (one DARE, or CARE for the analog loop), `n`
//! Kalman filters (one DARE or CARE) and `n` eigenvalue problems of the whole-rotor loop, the
//! speeds in parallel; the trials are PID alone's: at most `8` notch sets and `20` low-passes,
//! each judged at most at [`super::remedy::MAX_REMEDY_SPEEDS`] speeds, and at every design
//! speed only when stable there. A filter with which a Riccati equation of the design fails
//! (no stabilising LQ gain or Kalman filter) is no remedy, and counted. The low-pass is not
//! tried when the file has one already (the file holds one).

use super::notch_remedy::trial_summary;
use super::whole_rotor::LoopPole;
use super::{DesignError, Designer};
use crate::closedloop::lqg::Estimator;
use crate::closedloop::modal_plant::ModalRotor;
use crate::closedloop::radial::{axis_loops, paths};
use crate::input::{LowPass, NotchFilter, RotorSpec};

/// What the DSP's PID + LQG is designed from besides the loop: the LQ weight and the Kalman
/// filter's noise model the design chose.
#[derive(Clone, Copy, Debug)]
pub struct LqgRecipe {
    pub weight: f64,
    pub estimator: Estimator,
}

impl LqgRecipe {
    pub fn new(weight: f64, estimator: Estimator) -> Self {
        Self { weight, estimator }
    }
}

impl Designer<'_> {
    /// This design's loop on `spec` (the rotor file with other filters): the same plant, axes,
    /// chain and PID gains, the laws and paths of `spec`'s filters.
    fn refiltered<'b>(&self, spec: &'b RotorSpec) -> Result<Designer<'b>, DesignError> {
        let loops = axis_loops(spec, &self.axes, &self.chain, &self.filter, &self.gains)?;
        let paths = paths(&loops)?;
        Ok(Designer {
            spec,
            options: self.options.clone(),
            lin: self.lin.clone(),
            axes: self.axes.clone(),
            filter: self.filter.clone(),
            pids: self.pids.clone(),
            gains: self.gains.clone(),
            gains_tuned: self.gains_tuned,
            chain: self.chain.clone(),
            loops,
            paths,
            mass_kg: self.mass_kg,
            elastic: self.elastic.clone(),
            // The DSP's tables depend on the law, hence on the filters: none shared.
            grid_ends: super::exact::grid_ends_memo(),
        })
    }

    /// The rotor file with `notches` added to its notch filters and `low_pass` as its low-pass.
    fn with_filters(&self, (notches, low_pass): (&[NotchFilter], Option<&LowPass>)) -> RotorSpec {
        let mut spec = self.spec.clone();
        spec.controller
            .radial
            .notch_filters
            .extend(notches.iter().cloned());
        if let Some(lp) = low_pass {
            spec.controller.low_pass = Some(lp.clone());
        }
        spec
    }

    /// True when the file has no low-pass of its own (the low-pass search may add one).
    pub(super) fn lqg_may_add_low_pass(&self) -> bool {
        self.spec.controller.low_pass.is_none()
    }

    /// PID + LQG designed again (module doc) on the file with `filters`, closed around `rotor`
    /// at every speed of `speeds`: its least damped growing pole (None: stable at all of them)
    /// and its rigid modes' least damping ratio ([`trial_summary`]); None when its LQ gain or
    /// Kalman filter has no stabilising solution at one of them (a Riccati equation fails).
    pub(super) fn lqg_filter_trial(
        &self,
        rotor: &ModalRotor,
        filters: (&[NotchFilter], Option<&LowPass>),
        speeds: &[f64],
        recipe: &LqgRecipe,
    ) -> Result<Option<(Option<LoopPole>, f64)>, DesignError> {
        use rayon::prelude::*;
        let spec = self.with_filters(filters);
        let d = self.refiltered(&spec)?;
        let per_speed: Vec<Option<Vec<LoopPole>>> = speeds
            .par_iter()
            .map(
                |&s| match d.lqg_loop_controller(s, recipe.weight, &recipe.estimator) {
                    Ok(ctrl) => d.poles_with(Some(rotor), s, &ctrl).map(Some),
                    Err(DesignError::Care(_) | DesignError::Dare { .. }) => Ok(None),
                    Err(e) => Err(e),
                },
            )
            .collect::<Result<_, DesignError>>()?;
        let per_speed: Option<Vec<Vec<LoopPole>>> = per_speed.into_iter().collect();
        Ok(per_speed.map(|p| trial_summary(&p, rotor.rigid)))
    }
}
