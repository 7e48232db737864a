//! Stability of the sampled-data loop, linearised: the plant of the design at a speed
//! discretised exactly for held currents (zero-order hold) and closed with the digital
//! controller's difference equations. The loop is stable when every eigenvalue of the one-sample
//! transition matrix is inside the unit circle (`ρ < 1`).
//!
//! With the plant `ẋ_p = A_p(Ω) x_p + B_i i`, `y = C_p x_p` (the schedule's; `A_p` is affine in
//! Ω, so the linear interpolation between grid points is exact), `Φ_p = e^{A_p T}`,
//! `Γ_p = ∫₀ᵀ e^{A_p s} ds B_i`, and the controller of [`super::controller`]:
//!
//! ```text
//! x_p[k+1] = Φ_p x_p + Γ_p i[k],          i[k] = C_c x_c[k] + D_c e[k]
//! e[k]     = −(C_p x_p + K_c x_c + K_p x̂)  (x̂ = x_p for LQ, the observer state for LQG)
//! x_c[k+1] = Φ_c x_c + Γ_c e[k],          x̂[k+1] = Φ_o x̂ + Γ_o [i; y]   (LQG)
//! ```
//!
//! The signal chain (amplifier and sensor lags, delay) is part of the continuous plant here, as
//! in the simulation: see [`super::chain`].

use super::chain::sampled_plant;
use super::controller::{ControllerKind, DigitalController};
use super::design::ControlDesign;
use super::SimError;
use crate::closedloop::sampled_loop::{self, DigitalLaw};
use faer::Mat;

fn mat(v: &[f64], rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| v[i * cols + j])
}

/// The plant matrices of the design at `speed_hz`, interpolated between the grid points (exact:
/// `A_p` is affine in the speed); the gain `K` interpolated as the controller does.
pub fn plant_at(design: &ControlDesign, speed_hz: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let s = &design.schedule;
    let j = s
        .partition_point(|p| p.speed_hz <= speed_hz)
        .saturating_sub(1)
        .min(s.len().saturating_sub(2));
    let (lo, hi) = (&s[j], &s[(j + 1).min(s.len() - 1)]);
    let w = if hi.speed_hz > lo.speed_hz {
        (speed_hz - lo.speed_hz) / (hi.speed_hz - lo.speed_hz)
    } else {
        0.0
    };
    let a = Mat::from_fn(lo.a_p.nrows(), lo.a_p.ncols(), |i, k| {
        (1.0 - w) * lo.a_p[(i, k)] + w * hi.a_p[(i, k)]
    });
    (a, lo.b_i.clone(), lo.c_p.clone())
}

/// The one-sample transition matrix of the linearised sampled loop at `speed_hz`; states
/// `(plant and chain, x_c, x̂)` ([`crate::closedloop::sampled_loop::transition`] on the
/// controller's tables interpolated at that speed).
pub fn transition(
    design: &ControlDesign,
    ctrl: &DigitalController,
    speed_hz: f64,
) -> Result<Mat<f64>, SimError> {
    let (a_p, b_i, c_p) = plant_at(design, speed_hz);
    let t = 1.0 / ctrl.sample_rate_hz;
    let sp = sampled_plant(&a_p, &b_i, &c_p, &ctrl.chain, t)?;
    let (na, nc, np) = (ctrl.n_axes, ctrl.n_controller, ctrl.n_plant);
    let (j, w) = ctrl.interpolation(speed_hz);
    let lerp = |t: &[Vec<f64>], r: usize, c: usize| {
        let up = (j + 1).min(t.len() - 1);
        Mat::from_fn(r, c, |i, k| {
            (1.0 - w) * t[j][i * c + k] + w * t[up][i * c + k]
        })
    };
    let k = (ctrl.kind != ControllerKind::Pid).then(|| lerp(&ctrl.k, na, nc + np));
    let observer = (ctrl.kind == ControllerKind::Lqg)
        .then(|| (lerp(&ctrl.phi_o, np, np), lerp(&ctrl.gamma_o, np, 2 * na)));
    let law = DigitalLaw {
        phi_c: mat(&ctrl.phi_c, nc, nc),
        gamma_c: mat(&ctrl.gamma_c, nc, na),
        c_c: mat(&ctrl.c_c, na, nc),
        d_c: mat(&ctrl.d_c, na, na),
        k,
        observer,
    };
    Ok(sampled_loop::transition(&sp, &law))
}

/// The spectral radius `max |z|` of a transition matrix.
pub fn spectral_radius(m: &Mat<f64>) -> Result<f64, SimError> {
    sampled_loop::spectral_radius(m).map_err(|source| SimError::Eigen {
        of: "the sampled loop",
        source,
    })
}

/// The spectral radius of the sampled loop at each speed.
pub fn spectral_radii(
    design: &ControlDesign,
    ctrl: &DigitalController,
    speeds_hz: &[f64],
) -> Result<Vec<f64>, SimError> {
    speeds_hz
        .iter()
        .map(|&s| spectral_radius(&transition(design, ctrl, s)?))
        .collect()
}
