//! Disturbance responses of the AMB loop as built, exact in the delay and in the sampling: the
//! steady-state response of the rotor's displacements to a sinusoidal force, with the loop of
//! [`LoopTransfer`] closed around it.
//!
//! The continuous plant has the axis currents `u` and the disturbances `d` as inputs, the axis
//! sensors `x_m` and the outputs of interest `y` (true displacements) as outputs. With the
//! amplifier `Amp`, the sensor `Sen` and the delay `D = e^{−jωτ}` of each axis, write
//! `F_md = Sen P_md`, `F_yu = P_yu Amp`, `F_yd = P_yd`. A sinusoidal force `d e^{jωt}` then gives
//!
//! ```text
//! analog:   y = [F_yd − F_yu D K (I + G K)⁻¹ F_md] d,         G = Sen P_mu Amp D, K = K(jω)
//! sampled:  y₀ = [F_yd − F_yu D H₀ K (I + G K)⁻¹ F_md] d,     G = G_zoh(z), K = K_d(z),
//!           z = e^{jωT},  H₀(ω) = (1 − e^{−jωT}) / (jωT)
//! ```
//!
//! The sampled case works as follows. The measured signal of a force at ω, sampled at `t = nT`,
//! is the sequence `F_md d e^{jωnT}`, exactly. The discrete loop turns it into the current
//! commands `u[n] = −K_d (I + G_zoh K_d)⁻¹ F_md d e^{jωnT}`. Held over each sample, the staircase
//! `u[n]` has the component `H₀(ω) u` at ω itself and aliases at `ω + k ω_s` (k ≠ 0). The output
//! `y₀` is the component at ω (the fundamental harmonic). It is what a spectrum analyser or a
//! tracking filter measures, and it tends to the analog response as `T → 0` (`H₀ → 1`). The
//! aliases are not in it.
//!
//! Checked against the closed form of a one-mass loop with a delay, and against a simulation of
//! the sampled loop at a fine step (`tests/suite/disturbance_loop.rs`).

use super::chain::{amplifier, block_diagonal, sensor, SignalChain};
use super::{ControllerError, LoopTransfer};
use crate::statespace::{PreparedResponse, StateSpace};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// A loop ready for its disturbance responses at any frequency.
#[derive(Clone, Debug)]
pub struct DisturbanceLoop {
    lt: LoopTransfer,
    /// `[[Sen P_mu Amp, Sen P_md], [P_yu Amp, P_yd]]`, continuous, no delay.
    open: PreparedResponse,
    axes: usize,
}

impl DisturbanceLoop {
    /// `plant`'s first `axes` inputs are the axis currents and its first `axes` outputs the axis
    /// sensors (in [`LoopTransfer`]'s order). The remaining inputs are the disturbances, the
    /// remaining outputs the responses. `controller` and `chain` are as in [`LoopTransfer::new`].
    pub fn new(
        plant: &StateSpace,
        axes: usize,
        controller: &StateSpace,
        chain: &SignalChain,
    ) -> Result<Self, ControllerError> {
        let (m, p) = (plant.ninputs(), plant.noutputs());
        let given = chain.axes.len();
        if axes == 0 || m <= axes || p <= axes || (given != 0 && given != axes) {
            return Err(ControllerError::DisturbanceLoop {
                axes,
                chains: given,
                inputs: m,
                outputs: p,
            });
        }
        let loop_plant = StateSpace::new(
            plant.a().to_owned(),
            plant.b().subcols(0, axes).to_owned(),
            plant.c().subrows(0, axes).to_owned(),
            plant.d().submatrix(0, 0, axes, axes).to_owned(),
            None,
        )?;
        let lt = LoopTransfer::new(&loop_plant, controller, chain)?;
        let chains = lt.chains();
        let mut front: Vec<StateSpace> = chains.iter().map(amplifier).collect::<Result<_, _>>()?;
        front.push(StateSpace::gain(Mat::identity(m - axes, m - axes))?);
        let mut back: Vec<StateSpace> = chains.iter().map(sensor).collect::<Result<_, _>>()?;
        back.push(StateSpace::gain(Mat::identity(p - axes, p - axes))?);
        let bare = StateSpace::new(
            plant.a().to_owned(),
            plant.b().to_owned(),
            plant.c().to_owned(),
            plant.d().to_owned(),
            None,
        )?;
        let open = block_diagonal(&front)?
            .series(&bare)?
            .series(&block_diagonal(&back)?)?;
        Ok(Self {
            lt,
            open: PreparedResponse::new(&open),
            axes,
        })
    }

    /// True for a sampled-data loop.
    pub fn is_sampled(&self) -> bool {
        self.lt.is_sampled()
    }

    /// The response matrix (responses × disturbances) at each `omegas` (rad/s): the module doc's
    /// `y` (analog) or `y₀` (sampled). NaN entries where the loop is singular or undefined.
    pub fn response(&self, omegas: &[f64]) -> Result<Vec<Mat<c64>>, ControllerError> {
        let q = self.axes;
        let f = self.open.freqresp(omegas)?;
        let gk = self.lt.plant_and_controller(omegas)?;
        let t = self.lt.sample_time();
        let chains = self.lt.chains();
        Ok(omegas
            .iter()
            .zip(f.data.iter().zip(gk))
            .map(|(&w, (f, (g, k)))| {
                let (p, m) = (f.nrows() - q, f.ncols() - q);
                let f_md = f.submatrix(0, q, q, m);
                let f_yu = f.submatrix(q, 0, p, q);
                let f_yd = f.submatrix(q, q, p, m);
                let lu = (Mat::<c64>::identity(q, q) + &g * &k).partial_piv_lu();
                let mut u = -(&k * lu.solve(f_md));
                let hold = t.map_or(c64::new(1.0, 0.0), |t| zoh_fundamental(w, t));
                for (j, chain) in chains.iter().enumerate() {
                    let s = super::delay_factor(chain, w) * hold;
                    for c in 0..m {
                        u[(j, c)] *= s;
                    }
                }
                let y = f_yd + f_yu * &u;
                if y.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
                    y
                } else {
                    Mat::from_fn(p, m, |_, _| c64::new(f64::NAN, f64::NAN))
                }
            })
            .collect())
    }

    /// `|y_r / d_c|` at each frequency in Hz (response `r`, disturbance `c`, counted after the
    /// axes).
    pub fn magnitude(&self, r: usize, c: usize, hz: &[f64]) -> Result<Vec<f64>, ControllerError> {
        let w: Vec<f64> = hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
        Ok(self
            .response(&w)?
            .iter()
            .map(|h| h[(r, c)].norm())
            .collect())
    }
}

/// `H₀(ω) = (1 − e^{−jωT})/(jωT)`: the share of a held sample sequence `u e^{jωnT}` at the
/// frequency ω itself (1 at ω = 0).
pub fn zoh_fundamental(omega: f64, t: f64) -> c64 {
    let x = omega * t;
    if x.abs() < 1e-6 {
        return c64::new(1.0 - x * x / 6.0, -x / 2.0);
    }
    (c64::new(1.0, 0.0) - c64::from_polar(1.0, -x)) / c64::new(0.0, x)
}
