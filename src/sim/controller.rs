//! The digital controller: the difference equations the DSP runs at the sample rate, made from
//! the continuous design by zero-order hold (or Tustin for the filter + PID block).
//!
//! ```text
//! e[k]      = −(y[k] + K(Ω[k]) [x_c[k]; x̂[k]])                  (K = 0: PID alone)
//! i[k]      = C_c x_c[k] + D_c e[k]                             (current command, held by the ZOH)
//! x_c[k+1]  = Φ_c x_c[k] + Γ_c e[k]                             (filter + PID)
//! x̂[k+1]    = Φ_o(Ω[k]) x̂[k] + Γ_o(Ω[k]) [i[k]; y[k]]           (Kalman filter, LQG only)
//! ```
//!
//! with `(Φ_c, Γ_c) = ZOH(A_c, B_c)` and `(Φ_o, Γ_o) = (Φ − L_d C_p, [Γ, L_d])`, `(Φ, Γ) =
//! ZOH(A_p, B_i)`, at each grid speed: the one-step predictor Kalman filter designed on the
//! sampled plant part ([`crate::closedloop::lqg::DiscreteKalman`], gain `L_d` from the DARE). With LQ (state feedback) `x̂` is the plant state itself (measured, the paper's ideal
//! LQ). The gain tables are interpolated linearly in the measured speed between grid points and
//! held constant outside the grid, as a DSP holds a gain table. The same matrices are what
//! [`crate::export`] writes out. With unbalance rejection ([`DigitalController::with_notch`]) the
//! generalized notch filter of [`super::notch`] subtracts its synchronous estimate from the
//! current command, `i[k] ← i[k] − î[k]`; the Kalman filter keeps being fed the command before
//! that subtraction (the notch filter sits outside the controller). `step` does not allocate.

use super::chain::SignalChain;
use super::design::ControlDesign;
use super::SimError;
use crate::closedloop::lqg::predictor_observer;
use crate::statespace::StateSpace;
use faer::MatRef;
use serde::Serialize;

/// Which controller runs: the library's one controller kind.
pub use crate::control::ControllerKind;

/// The rule turning the filter + PID block `C(s)` into the DSP's difference equation: the
/// rotor file's `[controller.chain] discretisation` (one type for the file, the analyses, the
/// simulation and the export).
pub use crate::input::Discretisation;

/// The interval `j` of the increasing grid `g` that holds `speed_hz` and the weight of its upper
/// point (held constant outside the grid, as a DSP holds a gain table).
pub fn grid_interval(g: &[f64], speed_hz: f64) -> (usize, f64) {
    let n = g.len();
    if n < 2 || speed_hz <= g[0] {
        return (0, 0.0);
    }
    if speed_hz >= g[n - 1] {
        return (n - 2, 1.0);
    }
    let j = g.partition_point(|&s| s <= speed_hz) - 1;
    (j, (speed_hz - g[j]) / (g[j + 1] - g[j]))
}

/// Row-major copy of a matrix.
fn flat(m: MatRef<'_, f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// The discrete controller (matrices row-major) and its state.
#[derive(Clone, Debug, Serialize)]
pub struct DigitalController {
    pub kind: ControllerKind,
    pub discretisation: Discretisation,
    pub sample_rate_hz: f64,
    pub axes: Vec<String>,
    /// Sensor signal (x, y per sensor, in file order) that feeds each axis.
    pub sensor_outputs: Vec<usize>,
    /// Axes, filter + PID states, plant states.
    pub n_axes: usize,
    pub n_controller: usize,
    pub n_plant: usize,
    pub phi_c: Vec<f64>,
    pub gamma_c: Vec<f64>,
    pub c_c: Vec<f64>,
    /// Feed-through `D_c` (n_axes²): zero for the zero-order hold.
    pub d_c: Vec<f64>,
    /// The signal chain the controller was made for (sample rate, amplifier, sensor, delay).
    pub chain: SignalChain,
    /// Grid speeds (Hz) of the tables, increasing.
    pub speeds_hz: Vec<f64>,
    /// Per grid speed: `K` (n_axes × (n_controller + n_plant)), `Φ_o` (n_plant²), `Γ_o`
    /// (n_plant × 2 n_axes).
    pub k: Vec<Vec<f64>>,
    pub phi_o: Vec<Vec<f64>>,
    pub gamma_o: Vec<Vec<f64>>,
    /// The amplifier's current limit per axis, A (infinite: none): the DSP clips its commands
    /// there, and the Kalman filter is fed the clipped current, the one the coils get (so a
    /// saturated lift-off does not drive the estimate away from the rotor).
    #[serde(skip)]
    pub current_limit_a: Vec<f64>,
    #[serde(skip)]
    x_c: Vec<f64>,
    #[serde(skip)]
    x_o: Vec<f64>,
    #[serde(skip)]
    e: Vec<f64>,
    #[serde(skip)]
    next: Vec<f64>,
    /// The current command before the notch filter's subtraction (clipped), A.
    #[serde(skip)]
    command: Vec<f64>,
    /// The notch filter's input per axis.
    #[serde(skip)]
    notch_input: Vec<f64>,
    /// The generalized notch filter (unbalance rejection), if any.
    pub notch: Option<super::notch::DspNotch>,
}

impl DigitalController {
    /// Discretises `design` at the chain's sample rate.
    pub fn new(
        design: &ControlDesign,
        kind: ControllerKind,
        chain: &SignalChain,
        discretisation: Discretisation,
    ) -> Result<Self, SimError> {
        chain.check()?;
        let fs = chain.sample_rate_hz;
        let t = 1.0 / fs;
        let (na, nc, np) = (design.axes.len(), design.n_controller(), design.n_plant());
        let block = StateSpace::new(
            design.a_c.clone(),
            design.b_c.clone(),
            design.c_c.clone(),
            design.d_c.clone(),
            None,
        )?;
        let d = match discretisation {
            Discretisation::Zoh => block.c2d_zoh(t)?,
            Discretisation::Tustin => block.c2d_tustin(t, None)?,
        };
        let mut out = Self {
            kind,
            discretisation,
            sample_rate_hz: fs,
            axes: design.axes.iter().map(|a| a.name.clone()).collect(),
            sensor_outputs: design.axes.iter().map(|a| a.sensor_output).collect(),
            n_axes: na,
            n_controller: nc,
            n_plant: np,
            phi_c: flat(d.a()),
            gamma_c: flat(d.b()),
            c_c: flat(d.c()),
            d_c: flat(d.d()),
            chain: chain.clone(),
            speeds_hz: Vec::new(),
            k: Vec::new(),
            phi_o: Vec::new(),
            gamma_o: Vec::new(),
            current_limit_a: vec![f64::INFINITY; na],
            x_c: vec![0.0; nc],
            x_o: vec![0.0; np],
            e: vec![0.0; na],
            next: vec![0.0; nc.max(np)],
            command: vec![0.0; na],
            notch_input: vec![0.0; na],
            notch: None,
        };
        if kind == ControllerKind::Pid {
            return Ok(out);
        }
        design.check(kind).map_err(SimError::NotDesigned)?;
        let designed = design.sampled_loop.sample_time_s;
        if kind == ControllerKind::Lqg && (designed - t).abs() > 1e-12 * t {
            return Err(SimError::KalmanRate {
                designed_hz: 1.0 / designed,
                chain_hz: fs,
            });
        }
        for p in &design.schedule {
            out.speeds_hz.push(p.speed_hz);
            out.k.push(flat(p.k.as_ref()));
            if kind == ControllerKind::Lqg {
                let (phi_o, gamma_o) = predictor_observer(&p.a_p, &p.b_i, &p.c_p, &p.l, t)?;
                out.phi_o.push(flat(phi_o.as_ref()));
                out.gamma_o.push(flat(gamma_o.as_ref()));
            }
        }
        if out.speeds_hz.windows(2).any(|w| w[1] <= w[0]) || out.speeds_hz.is_empty() {
            return Err(SimError::GainSchedule);
        }
        Ok(out)
    }

    /// The controller clipping its commands at `limits` (A, one per axis; module doc of
    /// [`DigitalController::current_limit_a`]).
    pub fn with_current_limits(mut self, limits: Vec<f64>) -> Self {
        if limits.len() == self.n_axes {
            self.current_limit_a = limits;
        }
        self
    }

    /// The controller with the notch filter `notch` (made for it: [`super::notch::DspNotch::new`]).
    pub fn with_notch(mut self, notch: super::notch::DspNotch) -> Self {
        if notch.n_axes == self.n_axes {
            self.notch = Some(notch);
        }
        self
    }

    /// Sets every state to zero.
    pub fn reset(&mut self) {
        self.x_c.iter_mut().for_each(|v| *v = 0.0);
        self.x_o.iter_mut().for_each(|v| *v = 0.0);
        if let Some(n) = self.notch.as_mut() {
            n.reset();
        }
    }

    /// Whether the controller needs the plant state (LQ state feedback).
    pub fn needs_plant_state(&self) -> bool {
        self.kind == ControllerKind::Lq
    }

    /// The observer's plant-state estimate (LQG), zeros otherwise.
    pub fn estimate(&self) -> &[f64] {
        &self.x_o
    }

    /// Grid interval and weight of the upper point for a speed (held outside the grid).
    pub fn interpolation(&self, speed_hz: f64) -> (usize, f64) {
        grid_interval(&self.speeds_hz, speed_hz)
    }

    /// One sample: sensor readings `y` (m, one per axis), measured speed (Hz), the plant state
    /// for LQ (`x_p`, else ignored), the current commands out (A, one per axis).
    pub fn step(&mut self, y: &[f64], speed_hz: f64, x_p: &[f64], current: &mut [f64]) {
        let (na, nc, np) = (self.n_axes, self.n_controller, self.n_plant);
        let (j, w) = self.interpolation(speed_hz);
        let nk = nc + np;
        for k in 0..na {
            let mut e = y[k];
            if self.kind != ControllerKind::Pid {
                let (lo, hi) = (&self.k[j], &self.k[(j + 1).min(self.k.len() - 1)]);
                let (lo, hi) = (&lo[k * nk..(k + 1) * nk], &hi[k * nk..(k + 1) * nk]);
                let xp = if self.kind == ControllerKind::Lq {
                    x_p
                } else {
                    &self.x_o
                };
                // The blended gain row times the state as the blend of the two rows' products.
                let (mut el, mut eh) = (0.0, 0.0);
                let state = self.x_c.iter().take(nc).chain(xp.iter().take(np));
                for ((a, b), v) in lo.iter().zip(hi).zip(state) {
                    el += a * v;
                    eh += b * v;
                }
                e += (1.0 - w) * el + w * eh;
            }
            self.e[k] = -e;
        }
        let hat = self.notch.as_mut().map(|n| n.estimate(speed_hz));
        for (k, c) in current.iter_mut().enumerate().take(na) {
            let mut v = 0.0;
            for j in 0..nc {
                v += self.c_c[k * nc + j] * self.x_c[j];
            }
            for m in 0..na {
                v += self.d_c[k * na + m] * self.e[m];
            }
            let lim = self.current_limit_a[k];
            self.command[k] = v.clamp(-lim, lim);
            *c = match hat {
                Some(h) => (v - h[k]).clamp(-lim, lim),
                None => self.command[k],
            };
        }
        if let Some(n) = self.notch.as_mut() {
            let r = match n.mode {
                crate::input::RejectionMode::ForceFree => &current[..na],
                crate::input::RejectionMode::DisplacementFree => &y[..na],
            };
            self.notch_input.copy_from_slice(r);
            n.update(&self.notch_input, speed_hz);
        }
        if self.kind == ControllerKind::Lqg {
            let up = (j + 1).min(self.phi_o.len() - 1);
            let (pl, ph, gl, gh) = (
                &self.phi_o[j],
                &self.phi_o[up],
                &self.gamma_o[j],
                &self.gamma_o[up],
            );
            // Each row of the blended Φ, Γ times the state as the blend of the two rows' products.
            for i in 0..np {
                let (mut lo, mut hi) = (0.0, 0.0);
                let (rl, rh) = (&pl[i * np..(i + 1) * np], &ph[i * np..(i + 1) * np]);
                for ((a, b), x) in rl.iter().zip(rh).zip(&self.x_o) {
                    lo += a * x;
                    hi += b * x;
                }
                for m in 0..2 * na {
                    let u = if m < na { self.command[m] } else { y[m - na] };
                    lo += gl[i * 2 * na + m] * u;
                    hi += gh[i * 2 * na + m] * u;
                }
                self.next[i] = (1.0 - w) * lo + w * hi;
            }
            self.x_o.copy_from_slice(&self.next[..np]);
        }
        for i in 0..nc {
            let mut s = 0.0;
            for m in 0..nc {
                s += self.phi_c[i * nc + m] * self.x_c[m];
            }
            for m in 0..na {
                s += self.gamma_c[i * na + m] * self.e[m];
            }
            self.next[i] = s;
        }
        self.x_c.copy_from_slice(&self.next[..nc]);
    }
}
