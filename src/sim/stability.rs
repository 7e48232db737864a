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
use crate::linalg::balance::balanced_eigenvalues;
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
/// `(plant and chain, x_c, x̂)`.
pub fn transition(
    design: &ControlDesign,
    ctrl: &DigitalController,
    speed_hz: f64,
) -> Result<Mat<f64>, SimError> {
    let (a_p, b_i, c_p) = plant_at(design, speed_hz);
    let t = 1.0 / ctrl.sample_rate_hz;
    let sp = sampled_plant(&a_p, &b_i, &c_p, &ctrl.chain, t)?;
    let (na, nc, np) = (ctrl.n_axes, ctrl.n_controller, ctrl.n_plant);
    let ns = sp.phi.nrows();
    let no = if ctrl.kind == ControllerKind::Lqg {
        np
    } else {
        0
    };
    let n = ns + nc + no;
    let phi_c = mat(&ctrl.phi_c, nc, nc);
    let gamma_c = mat(&ctrl.gamma_c, nc, na);
    let c_c = mat(&ctrl.c_c, na, nc);
    let d_c = mat(&ctrl.d_c, na, na);
    // e = E z (z = (x_s, x_c, x̂)): the measurement, then the LQ terms.
    let mut e = Mat::<f64>::zeros(na, n);
    for k in 0..na {
        for i in 0..ns {
            e[(k, i)] = -sp.c[(k, i)];
        }
    }
    if ctrl.kind != ControllerKind::Pid {
        let (j, w) = ctrl.interpolation(speed_hz);
        let up = (j + 1).min(ctrl.k.len() - 1);
        let nk = nc + np;
        let gain =
            |k: usize, m: usize| (1.0 - w) * ctrl.k[j][k * nk + m] + w * ctrl.k[up][k * nk + m];
        for k in 0..na {
            for m in 0..nc {
                e[(k, ns + m)] -= gain(k, m);
            }
            for m in 0..np {
                let col = if ctrl.kind == ControllerKind::Lq {
                    sp.plant_states[m]
                } else {
                    ns + nc + m
                };
                e[(k, col)] -= gain(k, nc + m);
            }
        }
    }
    // i = I z = C_c x_c + D_c e.
    let mut cur = &d_c * &e;
    for k in 0..na {
        for m in 0..nc {
            cur[(k, ns + m)] += c_c[(k, m)];
        }
    }
    let mut m = Mat::<f64>::zeros(n, n);
    let gi = &sp.gamma * &cur;
    let ge = &gamma_c * &e;
    for i in 0..ns {
        for k in 0..ns {
            m[(i, k)] = sp.phi[(i, k)];
        }
        for k in 0..n {
            m[(i, k)] += gi[(i, k)];
        }
    }
    for i in 0..nc {
        for k in 0..nc {
            m[(ns + i, ns + k)] = phi_c[(i, k)];
        }
        for k in 0..n {
            m[(ns + i, k)] += ge[(i, k)];
        }
    }
    if no > 0 {
        let (j, w) = ctrl.interpolation(speed_hz);
        let up = (j + 1).min(ctrl.phi_o.len() - 1);
        let lerp = |a: &[f64], b: &[f64], r: usize, c: usize| {
            Mat::from_fn(r, c, |i, k| (1.0 - w) * a[i * c + k] + w * b[i * c + k])
        };
        let phi_o = lerp(&ctrl.phi_o[j], &ctrl.phi_o[up], np, np);
        let gamma_o = lerp(&ctrl.gamma_o[j], &ctrl.gamma_o[up], np, 2 * na);
        // [i; y] = [I z; C_s z].
        let mut iy = Mat::<f64>::zeros(2 * na, n);
        for k in 0..na {
            for c in 0..n {
                iy[(k, c)] = cur[(k, c)];
            }
            for c in 0..ns {
                iy[(na + k, c)] = sp.c[(k, c)];
            }
        }
        let go = &gamma_o * &iy;
        for i in 0..np {
            for k in 0..np {
                m[(ns + nc + i, ns + nc + k)] = phi_o[(i, k)];
            }
            for k in 0..n {
                m[(ns + nc + i, k)] += go[(i, k)];
            }
        }
    }
    Ok(m)
}

/// The spectral radius `max |z|` of a transition matrix.
pub fn spectral_radius(m: &Mat<f64>) -> Result<f64, SimError> {
    let ev = balanced_eigenvalues(m.as_ref())
        .map_err(|e| SimError::Invalid(format!("eigenvalues of the sampled loop: {e}")))?;
    Ok(ev.iter().map(|z| z.norm()).fold(0.0, f64::max))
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
