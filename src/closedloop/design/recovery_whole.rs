//! The whole rotor as built in the recovery search of the Kalman filter (`recovery.rs`): each
//! candidate filter's PID + LQG, as the DSP runs it (its gains at the judged speed, the
//! one-step predictor of a sampled loop), closed around the whole rotor the closed-loop
//! crossings were found on (every plane mode below twice the whole-rotor cut-off,
//! [`Designer::crossing_rotor`]) with the chain, at rest, at every critical speed and at the top
//! of the speeds those crossings were searched over: the loop whose poles `whole_rotor.rs`
//! judges the design by. A sampled loop only (the DSP's); an analog loop, and critical speeds
//! given without that rotor (the simulation's controller, `sim::design`), are judged on the
//! design model alone.
//!
//! The design model (the EROM and the chain, `super::digital`) decides whether a filter
//! settles as fast as the full-state LQ; only the whole rotor says whether it destabilises a
//! mode the design model leaves out, or one the design model misplaces. A candidate is kept
//! only when both pass ([`crate::closedloop::loop_check::LoopCheck::accepted`]); when none
//! does, the search keeps the one whose worst growing pole on the whole rotor is the least
//! negatively damped.

use super::loop_poles::judged_poles;
use super::whole_rotor::{close, grows};
use super::{DesignError, Designer};
use crate::closedloop::augmented::Augmented;
use crate::closedloop::loop_check::WholeRotorCheck;
use crate::closedloop::lqg::{discrete_kalman_filter, kalman_filter, Estimator};
use crate::closedloop::modal_plant::ModalRotor;
use crate::control::SignalChain;
use crate::statespace::StateSpace;
use faer::Mat;

/// What the whole-rotor check of a candidate needs and does not depend on the filter: per
/// judged speed the loop part (rotor and chain, held when sampled), the DSP's model and its
/// LQ gain.
pub(super) struct WholeRotorJudge {
    plane_modes: usize,
    points: Vec<(f64, StateSpace, Augmented, Mat<f64>)>,
    chain: SignalChain,
}

impl Designer<'_> {
    /// The whole-rotor judge at `speeds_hz` for LQ weight `w` on the loop of `chain` (sampled
    /// or continuous), on `rotor`.
    pub(super) fn whole_rotor_judge(
        &self,
        speeds_hz: &[f64],
        w: f64,
        chain: &SignalChain,
        rotor: &ModalRotor,
    ) -> Result<WholeRotorJudge, DesignError> {
        use rayon::prelude::*;
        let points = speeds_hz
            .par_iter()
            .map(|&s| {
                let (g, _) = self.loop_part(Some(rotor), s, chain)?;
                let aug = self.dsp_augmented(s)?;
                let k = self.dsp_gain_on(&aug, w, chain)?;
                Ok((s, g, aug, k))
            })
            .collect::<Result<Vec<_>, DesignError>>()?;
        Ok(WholeRotorJudge {
            plane_modes: rotor.len(),
            points,
            chain: chain.clone(),
        })
    }

    /// The whole-rotor verdict of the filter of `est` (module doc).
    pub(super) fn whole_rotor_check(
        &self,
        judge: &WholeRotorJudge,
        est: &Estimator,
    ) -> Result<WholeRotorCheck, DesignError> {
        use rayon::prelude::*;
        let chain = &judge.chain;
        let least: Vec<Option<f64>> = judge
            .points
            .par_iter()
            .map(|(s, g, aug, k)| {
                let t = chain.sample_time_s();
                let l = match t {
                    Some(t) => discrete_kalman_filter(aug, est, t)?.l,
                    None => kalman_filter(aug, est)?.l,
                };
                let ctrl = self.lqg_controller_of(aug, k, &l, chain)?;
                let p = judged_poles(&close(g, &ctrl)?, t, *s, None)?;
                Ok(p.iter()
                    .filter(|p| grows(p))
                    .map(|p| p.damping_ratio)
                    .reduce(f64::min))
            })
            .collect::<Result<_, DesignError>>()?;
        Ok(WholeRotorCheck::new(
            judge.plane_modes,
            judge.points.iter().map(|p| p.0).collect(),
            least,
        ))
    }
}

impl Designer<'_> {
    /// The critical speeds the synthesis works at as [`Designer::synthesis_critical_speeds`]
    /// gives them, without PID alone's crossings on the whole rotor (`machine` left empty):
    /// the LQ targets `targets` with what the weight search and the recovery need there, the
    /// crossing grid up to `top_hz` and the whole rotor ([`Designer::crossing_rotor`] over that
    /// grid, of the loop on `chain`) on which the recovery judges each candidate filter on
    /// that loop. All that the LQ weight and
    /// the Kalman filter read, for a caller that makes the controllers without the design's
    /// analyses (a simulation's set-up).
    pub fn synthesis_speeds(
        &self,
        model: &crate::fe::FeModel,
        targets: Vec<f64>,
        top_hz: f64,
        chain: &SignalChain,
    ) -> Result<super::CriticalSpeeds, DesignError> {
        let mut crit = self.critical_speeds_at(targets)?;
        crit.grid_hz = self.crossing_grid(top_hz);
        let top = crit.grid_hz.iter().copied().fold(0.0, f64::max);
        crit.rotor = Some(self.crossing_rotor(model, top, chain)?);
        Ok(crit)
    }
}
