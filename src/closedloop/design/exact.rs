//! The loop as built, for the design's frequency responses: the axis plant at a speed, and the
//! disturbance responses of PID alone and of PID + LQG around it, exact in the delay and in the
//! sampling ([`DisturbanceLoop`]: `e^{−jωτ}`, and for a sampled loop the fundamental harmonic of
//! the ZOH-sampled loop on the unit circle).
//!
//! With an ideal chain (no amplifier or sensor lag, no delay, no sampling) the design model is the
//! loop as built, and its state-space responses are already exact. The design then keeps them:
//! the two routes agree to round-off (`tests/suite/design_acceptance.rs`). PID + LQ needs the whole
//! plant state measured, so it has no loop as built; its responses stay those of the design model
//! (chain by Padé, hold by `T/2`), labelled ideal.

use super::digital::lqg_of_law;
use super::{respond, DesignError, Designer, GainTable, Response, ResponseKind};
use crate::closedloop::augmented::Augmented;
use crate::closedloop::lq::lqg_closed;
use crate::closedloop::lqg::{
    discrete_kalman_filter, kalman_filter, plant_part, predictor_observer, Estimator,
};
use crate::closedloop::schedule::{grid_ends, lerp};
use crate::control::{block_diagonal, DisturbanceLoop};
use crate::linalg::memo::{key_of, BitsMemo};
use crate::plant::{rotor_plant, PlantKind};
use crate::statespace::StateSpace;
use faer::Mat;
use std::f64::consts::PI;
use std::sync::Arc;

/// The DSP's tables at one grid speed that PID + LQG reads between grid speeds
/// ([`Designer::lqg_from_table`]): the Kalman predictor `(Φ_o, Γ_o)` of the plant at that speed
/// ([`crate::closedloop::lqg::predictor_observer`]) and the DSP's law discretised by the
/// chain's rule ([`Designer::discrete_law`]).
pub(super) struct GridEnd {
    phi_o: Mat<f64>,
    gamma_o: Mat<f64>,
    law: StateSpace,
}

/// The grid ends a designer keeps ([`Designer::lqg_from_table`]), 8-byte words.
pub(super) const GRID_ENDS_KEPT: usize = 1 << 22;

/// An empty memo of grid ends for a new designer.
pub(super) fn grid_ends_memo() -> BitsMemo<GridEnd> {
    BitsMemo::new(GRID_ENDS_KEPT)
}

/// The axis plant: current of each axis in, its sensor out (rows may repeat a sensor); with
/// `disturbances`, every input no axis drives follows the currents (in the plant's order, as
/// [`crate::closedloop::Augmented`] lists them) and the axis sensors are repeated as the
/// responses.
pub(super) fn axis_plant(
    plant: &StateSpace,
    aug_axes: &[crate::closedloop::Axis],
    disturbances: bool,
) -> Result<StateSpace, DesignError> {
    let n = plant.nstates();
    let q = aug_axes.len();
    let names: Vec<String> = aug_axes.iter().map(|a| a.name.clone()).collect();
    let mut cols: Vec<usize> = aug_axes.iter().map(|a| a.current_input).collect();
    let mut rows: Vec<usize> = aug_axes.iter().map(|a| a.sensor_output).collect();
    let mut inputs: Vec<String> = names.iter().map(|s| format!("i_{s}")).collect();
    let mut outputs = names.clone();
    if disturbances {
        let driven = cols.clone();
        for j in (0..plant.ninputs()).filter(|j| !driven.contains(j)) {
            cols.push(j);
            inputs.push(plant.inputs()[j].clone());
        }
        rows.extend_from_within(..q);
        outputs.extend(names.iter().map(|s| format!("{s}_response")));
    }
    Ok(StateSpace::new(
        plant.a().to_owned(),
        Mat::from_fn(n, cols.len(), |i, j| plant.b()[(i, cols[j])]),
        Mat::from_fn(rows.len(), n, |i, j| plant.c()[(rows[i], j)]),
        Mat::from_fn(rows.len(), cols.len(), |i, j| plant.d()[(rows[i], cols[j])]),
        None,
    )?
    .with_input_names(&inputs)?
    .with_output_names(&outputs)?)
}

impl Designer<'_> {
    /// True when every axis's chain is ideal: the design model is then the loop as built.
    pub fn chain_is_ideal(&self) -> bool {
        self.chain.is_ideal() && !self.chain.is_sampled()
    }

    /// The block-diagonal controller of PID alone (`[controller] kind` law of each axis).
    pub fn pid_controller(&self) -> Result<StateSpace, DesignError> {
        let controllers: Vec<StateSpace> = self
            .loops
            .iter()
            .map(|l| l.controller())
            .collect::<Result<_, _>>()?;
        Ok(block_diagonal(&controllers)?)
    }

    /// The loop as built at `speed_hz` with `controller` (`i = −K y_m`, continuous or the DSP's
    /// difference equations) for its disturbance responses: the disturbances are the plant's
    /// force inputs, the responses the axis sensor displacements (true, not through the sensor).
    pub fn disturbance_loop(
        &self,
        speed_hz: f64,
        controller: &StateSpace,
    ) -> Result<DisturbanceLoop, DesignError> {
        let plant = rotor_plant(&self.lin, self.spec, 2.0 * PI * speed_hz, PlantKind::Amb)?;
        Ok(DisturbanceLoop::new(
            &axis_plant(&plant, &self.axes, true)?,
            self.axes.len(),
            controller,
            &self.chain,
        )?)
    }

    /// `|y/f|` of the design's responses (the first disturbance to the first axis sensor) over
    /// `hz` on the loop as built with `controller`: [`Designer::pid_controller`] for PID alone,
    /// [`Designer::lqg_loop_controller`] for PID + LQG.
    pub fn exact_response(
        &self,
        speed_hz: f64,
        controller: &StateSpace,
        hz: &[f64],
    ) -> Result<Vec<f64>, DesignError> {
        let plant = rotor_plant(&self.lin, self.spec, 2.0 * PI * speed_hz, PlantKind::Amb)?;
        let q = self.axes.len();
        let full = axis_plant(&plant, &self.axes, true)?;
        // Only the first disturbance and the first response: the same loop, its open part
        // evaluated with one disturbance column and one response row instead of all of them.
        let keep: Vec<usize> = (0..=q).collect();
        let first = StateSpace::new(
            full.a().to_owned(),
            Mat::from_fn(full.nstates(), q + 1, |i, j| full.b()[(i, keep[j])]),
            Mat::from_fn(q + 1, full.nstates(), |i, j| full.c()[(keep[i], j)]),
            Mat::from_fn(q + 1, q + 1, |i, j| full.d()[(keep[i], keep[j])]),
            None,
        )?;
        Ok(DisturbanceLoop::new(&first, q, controller, &self.chain)?.magnitude(0, 0, hz)?)
    }

    /// The DSP's gain table at the speeds of `design` (the design model's) for LQ weight `w`
    /// and the filter of `est` ([`ScheduledGains`]); `design` itself with an ideal chain.
    pub(super) fn dsp_gain_table(
        &self,
        design: &GainTable,
        w: f64,
        est: &Estimator,
    ) -> Result<GainTable, DesignError> {
        use rayon::prelude::*;
        if self.chain_is_ideal() {
            return Ok(design.clone());
        }
        let t = self.chain.sample_time_s();
        let kl: Vec<(Mat<f64>, Mat<f64>)> = design
            .speeds_hz
            .par_iter()
            .map(|&s| {
                let (aug, k) = self.dsp_model(s, w)?;
                let l = match t {
                    Some(t) => discrete_kalman_filter(&aug, est, t)?.l,
                    None => kalman_filter(&aug, est)?.l,
                };
                Ok((k, l))
            })
            .collect::<Result<_, DesignError>>()?;
        let (k, l) = kl.into_iter().unzip();
        Ok(GainTable {
            speeds_hz: design.speeds_hz.clone(),
            k,
            l,
        })
    }

    /// PID + LQG of the loop as built at `speed_hz` as the DSP runs it from `dsp` (a gain
    /// table of the DSP): on a sampled loop its tables `K`, `Φ_o`, `Γ_o` made at the grid
    /// speeds (each predictor on the plant at its own grid speed,
    /// [`crate::closedloop::lqg::predictor_observer`]) and read at `speed_hz` linearly between
    /// them ([`crate::closedloop::schedule`]), as the simulation's controller and the C export
    /// read theirs; on the analog loop the filter of the plant at `speed_hz` with the gains
    /// read there.
    pub fn lqg_from_table(
        &self,
        speed_hz: f64,
        dsp: &GainTable,
    ) -> Result<StateSpace, DesignError> {
        if dsp.speeds_hz.is_empty() {
            return Err(DesignError::EmptyGainTable);
        }
        let Some(t) = self.chain.sample_time_s() else {
            let aug = self.dsp_augmented(speed_hz)?;
            let (k, l) = dsp.at(speed_hz).ok_or(DesignError::EmptyGainTable)?;
            return self.lqg_controller_of(&aug, &k, &l, &self.chain);
        };
        let (ends, w) = grid_ends(&dsp.speeds_hz, speed_hz);
        let [j, up] = ends;
        let (lo, hi) = (self.grid_end(dsp, j, t)?, self.grid_end(dsp, up, t)?);
        let k = lerp(&dsp.k[j], &dsp.k[up], w);
        let (phi_o, gamma_o) = (
            lerp(&lo.phi_o, &hi.phi_o, w),
            lerp(&lo.gamma_o, &hi.gamma_o, w),
        );
        lqg_of_law(&lo.law, &k, &phi_o, &gamma_o, t)
    }

    /// The DSP's tables at grid speed `g` of `dsp` on its loop sampled every `t`: the Kalman
    /// predictor of the plant at that speed and the law discretised by the chain's rule
    /// ([`GridEnd`]). Kept per designer under the exact bits of the grid speed, `t` and the
    /// filter gain there ([`crate::linalg::memo`]): every speed of one grid interval reads the
    /// same two, so they are made once, the same numbers as made anew.
    fn grid_end(&self, dsp: &GainTable, g: usize, t: f64) -> Result<Arc<GridEnd>, DesignError> {
        let (speed, l) = (dsp.speeds_hz[g], &dsp.l[g]);
        let words = 3 * l.nrows() * (l.nrows() + 2 * l.ncols());
        let key = key_of(&[l.as_ref()], &[speed, t]);
        self.grid_ends.get_or_try(key, words, || {
            let aug = self.dsp_augmented(speed)?;
            let (a_p, c_p, _) = plant_part(&aug);
            let (phi_o, gamma_o) = predictor_observer(&a_p, &aug.b_i, &c_p, l, t)?;
            let law = self.discrete_law(&aug, &self.chain)?;
            Ok(GridEnd {
                phi_o,
                gamma_o,
                law,
            })
        })
    }

    /// PID alone's responses at `speeds` (their design models `augmented`) on the loop as built.
    pub(super) fn pid_responses(
        &self,
        speeds: &[f64],
        augmented: &[Augmented],
        hz: &[f64],
    ) -> Result<Vec<Vec<f64>>, DesignError> {
        let pid = self.pid_controller()?;
        speeds
            .iter()
            .zip(augmented)
            .map(|(&s, a)| {
                if self.chain_is_ideal() {
                    respond(a.closed_system(None)?, hz)
                } else {
                    self.exact_response(s, &pid, hz)
                }
            })
            .collect()
    }

    /// The responses at one speed (design model `a`): PID alone and PID + LQG on the loop as
    /// built, PID + LQ on the design model; and the LQ gain there.
    pub(super) fn response(
        &self,
        a: &Augmented,
        speed_hz: f64,
        kind: ResponseKind,
        weight: f64,
        est: &Estimator,
        hz: &[f64],
    ) -> Result<(Response, Mat<f64>), DesignError> {
        let (k, l) = self.scheduled(a, weight, est)?;
        let pid_model = respond(a.closed_system(None)?, hz)?;
        let lqg_model = || respond(lqg_closed(a, a, &k, &l)?, hz);
        let (pid, lqg, pid_design_model) = if self.chain_is_ideal() {
            (pid_model, lqg_model()?, None)
        } else {
            let ctrl = self.lqg_loop_controller(speed_hz, weight, est)?;
            (
                self.exact_response(speed_hz, &self.pid_controller()?, hz)?,
                self.exact_response(speed_hz, &ctrl, hz)?,
                Some(pid_model),
            )
        };
        let r = Response {
            speed_hz,
            kind,
            input: a.disturbances.first().cloned().unwrap_or_default(),
            output: self
                .axes
                .first()
                .map(|x| x.sensor_signal.clone())
                .unwrap_or_default(),
            frequency_hz: hz.to_vec(),
            pid,
            lq: respond(a.closed_system(Some(&k))?, hz)?,
            lqg,
            pid_design_model,
        };
        Ok((r, k))
    }
}
