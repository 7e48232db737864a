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
//!
//! The steady 1× response to the unbalances ([`unbalance_response`]): a mass `U` at angle `φ`
//! and station `z` pushes with `F = U Ω² (cos(Ωt + φ), sin(Ωt + φ))`, the phasor
//! `U Ω² e^{jφ} (1, −j)` at `z` (not held: it acts continuously between samples). Over one
//! sample it adds `W F e^{jΩkT}` to the plant and sensor-lag states, `W = ∫₀ᵀ e^{A(T−τ)} B_F
//! e^{jΩτ} dτ` (Van Loan: the top-right block of `exp([[A, B_F], [0, S]] T)` with `S` the
//! rotation generator of `(cos Ωτ, sin Ωτ)`), so at the sample instants the loop's steady state
//! is `Z = (e^{jΩT} I − M)⁻¹ [W F; 0]` and the sensors read `y[k] = Re(C_p X_p e^{jΩkT})`.
//! The loop is linearised about an operating point of the simulation's force law: each AMB
//! axis at its displacement `x_0` with its coil current `i_0` (the design's: the centre with
//! the static current `i_s` of a horizontal rotor's weight), where the law has the stiffness
//! `∂F/∂x` and gain `∂F/∂i` taken here by central differences (for the differential law at the
//! centre `k_s (1 + (i_s/i_b)²)` and `k_i`, `i_b` the bias).

use super::controller::{ControllerKind, DigitalController};
use super::design::ControlDesign;
use super::scenario::Simulation;
use super::SimError;
use crate::closedloop::rejection::sampled_part;
use crate::closedloop::sampled_loop::{self, DigitalLaw};
use crate::erom::Direction;
use crate::erom::LinearErom;
use crate::input::RotorSpec;
use crate::linalg::dense::solve_nonsingular;
use crate::linalg::expm::expm;
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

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
    Ok(transition_of(&a_p, &b_i, &c_p, ctrl, speed_hz)?.0)
}

/// [`transition`] of the plant `(A_p, B_i, C_p)` given, with the index in the loop's state of
/// the plant's first state (the sampled plant's states: amplifier lags, the plant's, the
/// sensors').
fn transition_of(
    a_p: &Mat<f64>,
    b_i: &Mat<f64>,
    c_p: &Mat<f64>,
    ctrl: &DigitalController,
    speed_hz: f64,
) -> Result<(Mat<f64>, usize), SimError> {
    let t = 1.0 / ctrl.sample_rate_hz;
    let na = b_i.ncols();
    let part = StateSpace::new(
        a_p.clone(),
        b_i.clone(),
        c_p.clone(),
        Mat::zeros(na, na),
        None,
    )?;
    let sp = sampled_part(&part, &ctrl.chain, t)?;
    let law = law_at(ctrl, speed_hz);
    let first = sp.plant_states.first().copied().unwrap_or(0);
    Ok((sampled_loop::transition(&sp, &law), first))
}

/// The difference equations of `ctrl` at `speed_hz`: its tables interpolated as the controller
/// interpolates them.
pub(super) fn law_at(ctrl: &DigitalController, speed_hz: f64) -> DigitalLaw {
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
    DigitalLaw {
        phi_c: mat(&ctrl.phi_c, nc, nc),
        gamma_c: mat(&ctrl.gamma_c, nc, na),
        c_c: mat(&ctrl.c_c, na, nc),
        d_c: mat(&ctrl.d_c, na, na),
        k,
        observer,
    }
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

/// The largest `|z|` of the loop at `speed_hz` and that pole's frequency (Hz, `|arg z| / (2πT)`)
/// and equivalent damping `ζ = −ln|z| / √(ln²|z| + arg² z)`.
pub fn least_stable_pole(
    design: &ControlDesign,
    ctrl: &DigitalController,
    speed_hz: f64,
) -> Result<(f64, f64, f64), SimError> {
    let m = transition(design, ctrl, speed_hz)?;
    let ev = crate::linalg::balance::balanced_eigenvalues(m.as_ref()).map_err(|source| {
        SimError::Eigen {
            of: "the sampled loop",
            source,
        }
    })?;
    let z = ev
        .into_iter()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(c64::new(0.0, 0.0));
    let (r, arg) = (z.norm().ln(), z.im.atan2(z.re).abs());
    let f = arg * ctrl.sample_rate_hz / (2.0 * PI);
    Ok((z.norm(), f, -r / r.hypot(arg).max(1e-300)))
}

/// A plant `(A_p, B_i, C_p)`.
type Plant = (Mat<f64>, Mat<f64>, Mat<f64>);

/// The plant at `speed_hz` linearised about the operating point `op` (per axis `(i_0, x_0)`,
/// module doc): `A_p + Σ_k b_k (k_s,eff − k_s) c_k` and `B_i` scaled by `k_i,eff / k_i`, `b_k`,
/// `c_k` the force column and displacement row of AMB axis `k`, `k_s`, `k_i` the design plant's
/// (at the static current, [`crate::plant::operating_point`]).
fn operating_plant(
    sim: &Simulation,
    lin: &LinearErom,
    spec: &RotorSpec,
    (speed_hz, op): (f64, &[(f64, f64)]),
) -> Result<Plant, SimError> {
    let (mut a, mut b, c) = plant_at(&sim.design, speed_hz);
    let axes = spec
        .ambs
        .iter()
        .flat_map(|m| [(m.z, Direction::X), (m.z, Direction::Y)]);
    for (k, (z, d)) in axes.enumerate() {
        let mag = &sim.rotor.magnets[k];
        let (i0, x0) = op.get(k).copied().unwrap_or((0.0, 0.0));
        let (hx, hi) = (1e-9, 1e-6);
        let ks = (mag.force(i0, x0 + hx) - mag.force(i0, x0 - hx)) / (2.0 * hx);
        let ki = (mag.force(i0 + hi, x0) - mag.force(i0 - hi, x0)) / (2.0 * hi);
        let row = station(lin, z, d)?;
        let col = force_column(lin, &row)?;
        let design = design_axis(sim, k);
        let dk = ks - design.negative_stiffness;
        for i in 0..a.nrows() {
            for (j, r) in row.iter().enumerate() {
                a[(i, j)] += col[i] * dk * r;
            }
            b[(i, k)] *= ki / design.current_gain;
        }
    }
    Ok((a, b, c))
}

/// The static current of AMB axis `k` (0 without a static load).
pub(super) fn static_current(sim: &Simulation, k: usize) -> f64 {
    sim.static_current_a.get(k).copied().unwrap_or(0.0)
}

/// The `k_i`, `k_s` of AMB axis `k` in the design's plant: at the static currents, or at the
/// centred bias when some axis is beyond its bias ([`crate::plant::operating_point::plant_axes`]).
pub(super) fn design_axis(sim: &Simulation, k: usize) -> crate::plant::AxisPoint {
    let at = |i: &dyn Fn(usize) -> f64| -> Vec<crate::plant::AxisPoint> {
        let m = &sim.rotor.magnets;
        (0..m.len())
            .map(|j| m[j].actuator.at_static_current(i(j)))
            .collect()
    };
    let loaded = at(&|j| static_current(sim, j));
    crate::plant::operating_point::plant_axes(loaded, at(&|_| 0.0))[k]
}

pub(super) fn station(lin: &LinearErom, z: f64, d: Direction) -> Result<Vec<f64>, SimError> {
    lin.station_row(z, d).ok_or(SimError::Station(z))
}

/// `[0; M⁻¹ rowᵀ]`: the state column of a unit force along `row` (plant states `(q, q̇)`).
pub(super) fn force_column(lin: &LinearErom, row: &[f64]) -> Result<Vec<f64>, SimError> {
    let n = lin.n_dof();
    let rhs = Mat::from_fn(n, 1, |i, _| row[i]);
    let x = solve_nonsingular(lin.m.as_ref(), rhs.as_ref()).ok_or(SimError::Station(f64::NAN))?;
    Ok((0..2 * n)
        .map(|i| if i < n { 0.0 } else { x[(i - n, 0)] })
        .collect())
}

/// `∫₀ᵀ e^{A(T−τ)} b e^{jΩτ} dτ` for a real column `b` (module doc, Van Loan).
fn harmonic_hold(a: &Mat<f64>, b: &[f64], omega: f64, t: f64) -> Vec<c64> {
    let n = a.nrows();
    let big = Mat::from_fn(n + 2, n + 2, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)] * t,
        (true, false) if j == n => b[i] * t,
        (false, false) if i == n && j == n + 1 => -omega * t,
        (false, false) if i == n + 1 && j == n => omega * t,
        _ => 0.0,
    });
    let e = expm(big.as_ref());
    // [b 0] e^{Sτ} = b (cos Ωτ, −sin Ωτ).
    (0..n)
        .map(|i| c64::new(e[(i, n)], -e[(i, n + 1)]))
        .collect()
}

/// The steady 1× phasor of every axis sensor signal (the true displacement at the sensor, as
/// the simulation records it) under the rotor's unbalances at `speed_hz`, the linearised
/// sampled loop of `ctrl` (module doc) about the design's operating point (the centre, the
/// static currents): `y[k] = Re(Y e^{jΩkT})`. `spec` is the rotor file the simulation was made
/// from (its `[[unbalance]]` stations).
pub fn unbalance_response(
    sim: &Simulation,
    spec: &RotorSpec,
    ctrl: &DigitalController,
    speed_hz: f64,
) -> Result<Vec<c64>, SimError> {
    let op: Vec<(f64, f64)> = (0..sim.rotor.magnets.len())
        .map(|k| (sim.static_current_a.get(k).copied().unwrap_or(0.0), 0.0))
        .collect();
    unbalance_response_about(sim, spec, ctrl, (speed_hz, &op))
}

/// [`unbalance_response`] about the operating point `op`: per AMB axis its coil current
/// (control plus static, A) and its station's displacement (m), e.g. where a run settled.
pub fn unbalance_response_about(
    sim: &Simulation,
    spec: &RotorSpec,
    ctrl: &DigitalController,
    (speed_hz, op): (f64, &[(f64, f64)]),
) -> Result<Vec<c64>, SimError> {
    let lin = LinearErom::new(&sim.design.erom);
    let (a_p, b_i, c_p) = operating_plant(sim, &lin, spec, (speed_hz, op))?;
    let (m, amps) = transition_of(&a_p, &b_i, &c_p, ctrl, speed_hz)?;
    let (np, na) = (a_p.nrows(), b_i.ncols());
    // The plant and the sensor lags: the states the force reaches within a sample.
    let sens: Vec<(usize, f64)> = (0..na)
        .filter_map(|k| {
            ctrl.chain
                .axis(k)
                .sensor_bandwidth_hz
                .map(|f| (k, 2.0 * PI * f))
        })
        .collect();
    let nf = np + sens.len();
    let a = Mat::from_fn(nf, nf, |i, j| match (i < np, j < np) {
        (true, true) => a_p[(i, j)],
        (false, true) => sens[i - np].1 * c_p[(sens[i - np].0, j)],
        (false, false) if i == j => -sens[i - np].1,
        _ => 0.0,
    });
    let (omega, t) = (2.0 * PI * speed_hz, 1.0 / ctrl.sample_rate_hz);
    let mut f = vec![c64::new(0.0, 0.0); nf];
    for (u, &(amount, phi)) in spec.sim.unbalances.iter().zip(&sim.rotor.unbalances) {
        let p = c64::new(phi.cos(), phi.sin()) * (amount * omega * omega);
        for (d, dp) in [(Direction::X, p), (Direction::Y, p * c64::new(0.0, -1.0))] {
            let mut col = force_column(&lin, &station(&lin, u.z, d)?)?;
            col.resize(nf, 0.0);
            for (fi, w) in f.iter_mut().zip(harmonic_hold(&a, &col, omega, t)) {
                *fi += w * dp;
            }
        }
    }
    // (e^{jΩT} I − M) Z = G as one real system of twice the size.
    let n = m.nrows();
    let z = c64::new((omega * t).cos(), (omega * t).sin());
    let lhs = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let (ii, jj) = (i % n, j % n);
        let re = if ii == jj { z.re } else { 0.0 } - m[(ii, jj)];
        let im = if ii == jj { z.im } else { 0.0 };
        match (i < n, j < n) {
            (true, true) | (false, false) => re,
            (true, false) => -im,
            (false, true) => im,
        }
    });
    let g = |i: usize| {
        let (k, re) = (i % n, i < n);
        // In x_s the amplifier lags (`amps` of them) come first, then the plant's and the
        // sensor lags' states, in the order of `f`.
        let src = (amps..amps + nf).contains(&k).then(|| k - amps);
        src.map_or(0.0, |s| if re { f[s].re } else { f[s].im })
    };
    let rhs = Mat::from_fn(2 * n, 1, |i, _| g(i));
    let x = solve_nonsingular(lhs.as_ref(), rhs.as_ref()).ok_or(SimError::Station(f64::NAN))?;
    Ok((0..c_p.nrows())
        .map(|r| {
            (0..np)
                .map(|j| c64::new(x[(amps + j, 0)], x[(n + amps + j, 0)]) * c_p[(r, j)])
                .sum()
        })
        .collect())
}
