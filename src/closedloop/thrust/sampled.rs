//! The thrust loop as the DSP runs it: the PD with its filtered derivative
//! `C(s) = k_p + k_d s/(1 + s/ω_d)` discretised by the chain's rule (Tustin or zero-order hold)
//! at `T = 1/f_s`, around the continuous part
//!
//! ```text
//! i_c ─ delay τ ─ amplifier ω_a/(s + ω_a) ─ i ─┐
//!                                   f ─────────┴─ m z̈ = k_s z + k_i i + f ─ z ─ sensor ω_s/(s + ω_s) ─ y
//! ```
//!
//! held over each sample with the delay ([`crate::control::zoh_with_delays`]; the force `f`
//! held too, exact for a step), closed by the same one-sample transition matrix `M` as the
//! radial loop ([`crate::closedloop::sampled_loop::transition`]): `x[k+1] = M x[k] + B_f f[k]`.
//! The loop is stable when the spectral radius `ρ = max |z_k| < 1`; each eigenvalue is a mode
//! of `s = ln z / T`, frequency `|Im s|/2π` and equivalent damping `ζ = −Re s/|s|`. The
//! frequency response `|z/F|(e^{jωT})` and the step are those of this discrete loop.

use super::ThrustAxis;
use crate::closedloop::sampled_loop::{transition, DigitalLaw, SampledPlant};
use crate::closedloop::DesignError;
use crate::control::{
    amplifier, discrete_controller, sensor, zoh_with_delays, AxisChain, ControllerError, Pid,
};
use crate::input::Discretisation;
use crate::linalg::balance::balanced_eigenvalues;
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use serde::Serialize;
use std::f64::consts::PI;

/// One eigenvalue `z` of the sampled loop as a mode (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ThrustMode {
    pub z_abs: f64,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
}

impl ThrustMode {
    fn of(z: c64, t: f64) -> Self {
        let s = c64::new(z.norm().ln() / t, z.arg() / t);
        Self {
            z_abs: z.norm(),
            frequency_hz: s.im.abs() / (2.0 * PI),
            damping_ratio: -s.re / s.norm(),
        }
    }
}

/// The sampled loop's verdict (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampledThrust {
    pub sample_rate_hz: f64,
    pub discretisation: Discretisation,
    /// `ρ = max |z|`.
    pub spectral_radius: f64,
    /// `ρ < 1`.
    pub stable: bool,
    /// The mode of the eigenvalue of largest `|z|`.
    pub least_damped: ThrustMode,
    /// The mode nearest the analog loop's pole `e^{s_a T}`: the levitation mode.
    pub levitation: ThrustMode,
}

/// The sampled loop: its verdict and the discrete closed loop from the force (N) to the
/// displacement (m) and the DSP's current command `i_c` (A) at the sampling instants.
#[derive(Clone, Debug)]
pub struct SampledThrustLoop {
    pub verdict: SampledThrust,
    pub system: StateSpace,
}

/// The continuous part of the module doc: inputs `(i_c, f)`, outputs `(y, z)`.
fn continuous_part(axis: &ThrustAxis, chain: &AxisChain) -> Result<StateSpace, ControllerError> {
    let m = axis.mass;
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (1, 0) => axis.negative_stiffness / m,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (1, 0) => axis.current_gain / m,
        (1, 1) => 1.0 / m,
        _ => 0.0,
    });
    let c = Mat::from_fn(2, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let plant = StateSpace::new(a, b, c, Mat::zeros(2, 2), None)?;
    let unit = StateSpace::gain(Mat::identity(1, 1))?;
    let front = amplifier(chain)?.append(&unit)?;
    let back = sensor(chain)?.append(&unit)?;
    Ok(front.series(&plant)?.series(&back)?)
}

/// The analog pole `s_a` of `axis` (the upper one; the slower real root when overdamped).
fn analog_pole(axis: &ThrustAxis) -> c64 {
    let (w, z) = (axis.natural_frequency(), axis.damping_ratio());
    if z < 1.0 {
        c64::new(-z * w, w * (1.0 - z * z).sqrt())
    } else {
        c64::new(w * (-z + (z * z - 1.0).sqrt()), 0.0)
    }
}

/// The thrust loop of `axis` with the chain elements `chain`, sampled at `sample_rate_hz` by
/// `rule` (module doc).
pub fn sampled_loop(
    axis: &ThrustAxis,
    chain: &AxisChain,
    sample_rate_hz: f64,
    rule: Discretisation,
) -> Result<SampledThrustLoop, DesignError> {
    let t = 1.0 / sample_rate_hz;
    let sp = zoh_with_delays(&continuous_part(axis, chain)?, t, &[chain.delay_s, 0.0])?;
    let n = sp.nstates();
    let plant = SampledPlant {
        phi: sp.a().to_owned(),
        gamma: Mat::from_fn(n, 1, |i, _| sp.b()[(i, 0)]),
        c: Mat::from_fn(1, n, |_, j| sp.c()[(0, j)]),
        plant_states: Vec::new(),
    };
    let pid = Pid::new(axis.kp, 0.0, axis.kd, Some(axis.derivative_filter_hz))?;
    let dc = discrete_controller(&pid.state_space()?, t, rule)?;
    let nc = dc.nstates();
    let law = DigitalLaw {
        phi_c: dc.a().to_owned(),
        gamma_c: dc.b().to_owned(),
        c_c: dc.c().to_owned(),
        d_c: dc.d().to_owned(),
        k: None,
        observer: None,
    };
    let m = transition(&plant, &law);
    let b = Mat::from_fn(n + nc, 1, |i, _| if i < n { sp.b()[(i, 1)] } else { 0.0 });
    // Outputs: z = C_z x_s; i = C_c x_c − D_c C_y x_s.
    let c = Mat::from_fn(2, n + nc, |r, j| match (r, j < n) {
        (0, true) => sp.c()[(1, j)],
        (0, false) => 0.0,
        (_, true) => -law.d_c[(0, 0)] * plant.c[(0, j)],
        (_, false) => law.c_c[(0, j - n)],
    });
    let system = StateSpace::new(m.clone(), b, c, Mat::zeros(2, 1), Some(t))?
        .with_input_names(&["f_z"])?
        .with_output_names(&["z", "i"])?;
    let ev = balanced_eigenvalues(m.as_ref()).map_err(|source| DesignError::Eigen {
        of: "the thrust loop",
        source,
    })?;
    let by = |key: &dyn Fn(&c64) -> f64| {
        ev.iter()
            .copied()
            .min_by(|x, y| key(x).total_cmp(&key(y)))
            .unwrap_or(c64::new(0.0, 0.0))
    };
    let least = by(&|z| -z.norm());
    let s_a = analog_pole(axis) * t;
    let z_a = c64::from_polar(s_a.re.exp(), s_a.im);
    let lev = by(&|z| (z - z_a).norm());
    let rho = least.norm();
    Ok(SampledThrustLoop {
        verdict: SampledThrust {
            sample_rate_hz,
            discretisation: rule,
            spectral_radius: rho,
            stable: rho < 1.0,
            least_damped: ThrustMode::of(least, t),
            levitation: ThrustMode::of(lev, t),
        },
        system,
    })
}
