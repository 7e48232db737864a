//! Frequency responses of the AMB loop with the signal chain, exact in the delay and in the
//! sampling, on state-space inputs: a continuous `plant` (inputs: AMB currents, outputs: sensor
//! displacements, one of each per axis) and a continuous `controller` (inputs: the measured
//! displacements, outputs: the currents, `i = −K(s) e`).
//!
//! Broken at the controller input (where ISO 14839-3 adds its excitation to the sensor signal),
//! the loop transfer matrix and the sensitivity are
//!
//! ```text
//! analog:   L(jω) = Sen(jω) P(jω) Amp(jω) e^{−jωτ} K(jω)            (τ = diag of the delays)
//! sampled:  L(e^{jωT}) = G_zoh(e^{jωT}) K_d(e^{jωT})                 (see `sampled`)
//! S = (I + L)⁻¹
//! ```
//!
//! and axis `k`'s loop, broken at that axis with the others closed, is `l_k = 1/S_kk − 1`
//! (so `S_kk = 1/(1 + l_k)`: its margins are those of the multi-axis loop at that point).

use super::chain::{
    analog_plant, block_diagonal, check_axes, delay_factor, AxisChain, SignalChain,
};
use super::sampled::{discrete_controller, sampled_plant};
use super::ControllerError;
use crate::statespace::{PreparedResponse, StateSpace};
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// `(G, K)` at one frequency ([`LoopTransfer::plant_and_controller`]).
pub type PlantAndController = (Mat<c64>, Mat<c64>);

/// A loop ready to be evaluated at any frequency.
#[derive(Clone, Debug)]
pub struct LoopTransfer {
    /// Continuous (with the delays applied exactly) or discrete (delays in the registers);
    /// shared by the loops of one sampled plant ([`sampled_prepared`]).
    plant: Arc<PreparedResponse>,
    controller: PreparedResponse,
    /// The controller's sample time (None: continuous).
    dt: Option<f64>,
    /// The elements of each axis.
    chains: Vec<AxisChain>,
    sampled: bool,
}

impl LoopTransfer {
    /// `chain.axes[k]` is axis `k`'s (plant input `k`, output `k`; no axes: every axis ideal).
    /// The controller must have as many inputs as the plant has outputs and vice versa
    /// (block-diagonal for per-axis controllers, see [`block_diagonal`]). The chain's sample
    /// rate makes the loop sampled-data: a continuous controller is then discretised by the
    /// chain's rule, a discrete one (at that sample time) taken as it is; the analog loop (no
    /// rate) takes a continuous controller.
    pub fn new(
        plant: &StateSpace,
        controller: &StateSpace,
        chain: &SignalChain,
    ) -> Result<Self, ControllerError> {
        let chains = check_axes(plant, chain)?;
        if controller.ninputs() != plant.noutputs() || controller.noutputs() != plant.ninputs() {
            return Err(ControllerError::Mismatch {
                controller_inputs: controller.ninputs(),
                controller_outputs: controller.noutputs(),
                plant_outputs: plant.noutputs(),
                plant_inputs: plant.ninputs(),
            });
        }
        let (plant, controller, sampled) = match chain.sampling() {
            Some((t, rule)) => (
                sampled_prepared(plant, chain, t)?,
                match controller.dt() {
                    // A digital controller given as such (e.g. the DSP's own difference
                    // equations) is used as it is, at the loop's sample time.
                    Some(dt) if (dt / t - 1.0).abs() < 1e-12 => controller.clone(),
                    Some(dt) => {
                        return Err(ControllerError::SampleTime {
                            controller_s: dt,
                            loop_s: t,
                        })
                    }
                    None => discrete_controller(controller, t, rule)?,
                },
                true,
            ),
            None if controller.dt().is_some() => return Err(ControllerError::DigitalInAnalogLoop),
            None => (
                Arc::new(PreparedResponse::new(&analog_plant(plant, chain, false)?)),
                controller.clone(),
                false,
            ),
        };
        Ok(Self {
            plant,
            dt: controller.dt(),
            controller: PreparedResponse::new(&controller),
            chains,
            sampled,
        })
    }

    /// The loop of per-axis SISO controllers `controllers[k]` (block-diagonal).
    pub fn per_axis(
        plant: &StateSpace,
        controllers: &[StateSpace],
        chain: &SignalChain,
    ) -> Result<Self, ControllerError> {
        Self::new(plant, &block_diagonal(controllers)?, chain)
    }

    /// True for a sampled-data loop.
    pub fn is_sampled(&self) -> bool {
        self.sampled
    }

    /// Number of axes.
    pub fn axes(&self) -> usize {
        self.chains.len()
    }

    /// The sample time of a sampled-data loop.
    pub fn sample_time(&self) -> Option<f64> {
        self.dt
    }

    /// The elements of each axis.
    pub fn chains(&self) -> &[AxisChain] {
        &self.chains
    }

    /// `(G, K)` at each `omegas` (rad/s): the loop plant `G` (analog: `Sen P Amp` with each
    /// input column delayed by `e^{−jωτ}`; sampled: `G_zoh(e^{jωT})`) and the controller `K`.
    pub fn plant_and_controller(
        &self,
        omegas: &[f64],
    ) -> Result<Vec<PlantAndController>, ControllerError> {
        let g = self.plant.freqresp(omegas)?;
        let k = self.controller.freqresp(omegas)?;
        let q = self.axes();
        Ok(omegas
            .iter()
            .zip(g.data.into_iter().zip(k.data))
            .map(|(&w, (mut gd, kd))| {
                if !self.sampled {
                    for (j, chain) in self.chains.iter().enumerate() {
                        let f = delay_factor(chain, w);
                        for r in 0..q {
                            gd[(r, j)] *= f;
                        }
                    }
                }
                (gd, kd)
            })
            .collect())
    }

    /// `L` (axes × axes) at each `omegas` (rad/s). A frequency on a pole of the plant or the
    /// controller gives NaN entries.
    pub fn loop_matrix(&self, omegas: &[f64]) -> Result<Vec<Mat<c64>>, ControllerError> {
        Ok(self
            .plant_and_controller(omegas)?
            .into_iter()
            .map(|(g, k)| &g * &k)
            .collect())
    }

    /// The sensitivity matrix `S = (I + L)⁻¹` at each frequency (NaN where `I + L` is
    /// singular or `L` undefined).
    pub fn sensitivity_matrix(&self, omegas: &[f64]) -> Result<Vec<Mat<c64>>, ControllerError> {
        let q = self.axes();
        Ok(self
            .loop_matrix(omegas)?
            .into_iter()
            .map(|l| {
                let m = Mat::<c64>::identity(q, q) + &l;
                let inv = m.partial_piv_lu().inverse();
                if inv
                    .col_iter()
                    .flat_map(|c| c.iter().copied().collect::<Vec<_>>())
                    .all(|v| v.is_finite())
                {
                    inv
                } else {
                    Mat::from_fn(q, q, |_, _| c64::new(f64::NAN, f64::NAN))
                }
            })
            .collect())
    }

    /// `S_kk`: the sensitivity of axis `k` with every loop closed.
    pub fn axis_sensitivity(&self, k: usize, omegas: &[f64]) -> Result<Vec<c64>, ControllerError> {
        self.check_axis(k)?;
        Ok(self
            .sensitivity_matrix(omegas)?
            .iter()
            .map(|s| s[(k, k)])
            .collect())
    }

    /// `S_kk` of every axis (`[axis][frequency]`) from one evaluation of the sensitivity
    /// matrix: the same numbers as [`Self::axis_sensitivity`] axis by axis, at the cost of one.
    pub fn axis_sensitivities(&self, omegas: &[f64]) -> Result<Vec<Vec<c64>>, ControllerError> {
        let s = self.sensitivity_matrix(omegas)?;
        Ok((0..self.axes())
            .map(|k| s.iter().map(|m| m[(k, k)]).collect())
            .collect())
    }

    /// `l_k = 1/S_kk − 1`: axis `k`'s loop broken there with the others closed (for one axis,
    /// simply `L`).
    pub fn axis_loop(&self, k: usize, omegas: &[f64]) -> Result<Vec<c64>, ControllerError> {
        Ok(self
            .axis_sensitivity(k, omegas)?
            .into_iter()
            .map(Self::loop_of_sensitivity)
            .collect())
    }

    /// `l = 1/S − 1`: the loop at a point from its sensitivity `S = 1/(1 + l)`.
    pub fn loop_of_sensitivity(s: c64) -> c64 {
        let one = c64::new(1.0, 0.0);
        one / s - one
    }

    fn check_axis(&self, k: usize) -> Result<(), ControllerError> {
        if k < self.axes() {
            Ok(())
        } else {
            Err(ControllerError::Axis {
                axis: k,
                axes: self.axes(),
            })
        }
    }
}

/// The sampled plants [`sampled_prepared`] keeps, by the sum of their `n²` (about 24 bytes each:
/// the key's bits, `H` and the modal form), from where it starts anew.
const SAMPLED_PLANTS_KEPT: usize = 1 << 21;

/// What a sampled plant is a function of: the bits of the continuous plant's `A, B, C, D`, its
/// dimensions, the chains, the signal names and the sample time.
#[derive(PartialEq, Eq, Hash)]
struct SampledKey {
    dims: [usize; 3],
    bits: Vec<u64>,
    names: String,
    t: u64,
}

/// The kept plants and the sum of their `n²`.
type SampledPlants = Mutex<(HashMap<SampledKey, Arc<PreparedResponse>>, usize)>;

/// [`sampled_plant`] (a matrix exponential of the plant with its chain) reduced for frequency
/// responses, computed once for each distinct continuous plant, chain and sample time: the
/// loops of one speed with different controllers (PID, PID + LQG, every filter a search tries)
/// share it. The same function of the same bits, so the same numbers as computing it anew.
fn sampled_prepared(
    plant: &StateSpace,
    chain: &SignalChain,
    t: f64,
) -> Result<Arc<PreparedResponse>, ControllerError> {
    static KEPT: OnceLock<SampledPlants> = OnceLock::new();
    let key = SampledKey {
        dims: [plant.nstates(), plant.ninputs(), plant.noutputs()],
        bits: [plant.a(), plant.b(), plant.c(), plant.d()]
            .iter()
            .flat_map(|m| m.col_iter().flat_map(|c| c.iter().map(|v| v.to_bits())))
            .collect(),
        names: format!(
            "{:?} {:?} {:?}",
            chain.axes,
            plant.inputs(),
            plant.outputs()
        ),
        t: t.to_bits(),
    };
    let kept = KEPT.get_or_init(|| Mutex::new((HashMap::new(), 0)));
    if let Some(p) = kept.lock().ok().and_then(|m| m.0.get(&key).cloned()) {
        return Ok(p);
    }
    let sampled = sampled_plant(plant, chain, t)?;
    let weight = sampled.nstates().pow(2).max(key.bits.len());
    let prepared = Arc::new(PreparedResponse::new(&sampled));
    if let Ok(mut m) = kept.lock() {
        if m.1 + weight > SAMPLED_PLANTS_KEPT {
            *m = (HashMap::new(), 0);
        }
        m.1 += weight;
        m.0.insert(key, Arc::clone(&prepared));
    }
    Ok(prepared)
}
