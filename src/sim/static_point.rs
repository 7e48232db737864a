//! The static operating point of each controller's loop as the simulation builds it: where a
//! horizontal rotor hangs under its weight and what currents hold it there.
//!
//! The DSP adds to each AMB axis the static current `i_s = F / k_i` of the design's static load
//! ([`crate::closedloop::gravity`]); the controller acts on top of it. At a constant speed the
//! loop settles where every state stops changing: the rotor at rest (`q̇ = 0`), the chain's lags
//! at their inputs (DC gain 1, the delay gone), the filter + PID and the Kalman filter at a fixed
//! point of their difference equations ([`super::controller`]):
//!
//! ```text
//! 0 = A₂₁ q + B₂ (i_s + u) + g + Σ_k m_k (F_k(i_s,k + u_k, a_k q) − k_s a_k q − k_i (i_s,k + u_k))
//! 0 = (Φ_c − I) x_c + Γ_c e,   u = C_c x_c + D_c e
//! e = −(C q + K_c x_c + K_p x̂)    (K = 0: PID alone)
//! x̂ = [q; 0] − x_h  (LQ, linearised at the hung rotor x_h),   0 = (Φ_o − I) x̂ + Γ_o [u; C q]  (LQG)
//! ```
//!
//! with `A₂₁`, `B₂` the acceleration rows of the design's plant at the speed (`M⁻¹` of the
//! stiffness with the AMBs' `k_s` at their static currents, of the force `k_i` per unit current), `g = −Σ_j m_j g M⁻¹ r_jᵀ`
//! the weight of the EROM bodies, `a_k` the displacement row of AMB axis `k`'s station,
//! `m_k = B₂ e_k / k_i` its unit force, `F_k` the simulation's force law ([`super::magnet`]).
//! Without the last sum this is the DC equilibrium of the linear closed loop (solved first);
//! Newton's method on the whole set with `F_k` then gives the nonlinear one. With integral
//! action in the PID alone `e = 0`: the sensors read zero. With LQ or LQG feedback `e = 0` holds
//! `C q = −K_c x_c − K_p x̂`, which is not zero when the LQ gains see a state the static currents
//! do not explain (the Kalman filter's model has no weight): the rotor hangs off centre.
//!
//! The point is judged at each AMB: its station's displacement against the air gap
//! ([`SAG_FRACTION`]) and the bias plus the static control current against the current limit.

use super::controller::{ControllerKind, DigitalController};
use super::scenario::Simulation;
use super::stability::{design_axis, force_column, law_at, plant_at, station};
use super::SimError;
use crate::erom::{Direction, LinearErom};
use crate::linalg::dense::solve_nonsingular;
use faer::Mat;
use serde::Serialize;
use std::f64::consts::PI;

/// The static displacement of an AMB station beyond which the point is flagged: a tenth of the
/// air gap. There the differential law's stiffness at bias, `∝ (g₀ − x)⁻³ + (g₀ + x)⁻³`, is 6 %
/// above its value at the centre (`1 + 6 (x/g₀)²`), the linearisation the loop was designed on,
/// and a tenth of the gap is gone before any dynamic motion.
pub const SAG_FRACTION: f64 = 0.1;

/// Newton iterations at most; the correction is below [`NEWTON_TOLERANCE`] of the displacement
/// after a few (the law is smooth and the linear solution is close).
const NEWTON_ITERATIONS: usize = 30;
const NEWTON_TOLERANCE: f64 = 1e-12;

/// One AMB at the static operating point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AmbStatic {
    pub amb: String,
    /// The displacement of the AMB's station, x and y, m.
    pub displacement_m: [f64; 2],
    /// `√(x² + y²)` over the air gap (NaN without a magnetic circuit).
    pub gap_fraction: f64,
    /// The coil current command per axis, x and y: the static current plus the controller's, A.
    pub current_a: [f64; 2],
    /// The bias current (None without a magnetic circuit) and the current limit, A.
    pub bias_current_a: Option<f64>,
    pub current_limit_a: Option<f64>,
    /// `i_0 + |i|` beyond the current limit on either axis.
    pub over_limit: bool,
    /// Beyond [`SAG_FRACTION`] of the air gap.
    pub beyond_sag_fraction: bool,
}

/// One sensor's reading at the static operating point, x and y, m.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensorStatic {
    pub sensor: String,
    pub displacement_m: [f64; 2],
}

/// The static operating point of one controller's loop (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticPoint {
    pub controller: ControllerKind,
    /// The speed the gains were taken at, Hz (the run's start).
    pub speed_hz: f64,
    pub ambs: Vec<AmbStatic>,
    pub sensors: Vec<SensorStatic>,
    /// The largest change of an AMB station's displacement from the linear loop's point to the
    /// nonlinear one, m (the refinement by the force law), and Newton's iterations.
    pub nonlinear_correction_m: f64,
    pub newton_iterations: usize,
    /// The spectral radius of the linearised sampled loop at the speed: with `ρ ≥ 1` the loop
    /// cannot hold the rotor at this point (the equilibrium exists but is unstable).
    pub spectral_radius: f64,
}

impl StaticPoint {
    /// The AMBs flagged, in words (empty when none is).
    pub fn words(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.spectral_radius >= 1.0 {
            let at = match self.speed_hz {
                s if s > 0.0 => format!("at {s:.1} Hz"),
                _ => "at rest".to_string(),
            };
            out.push(format!(
                "the loop is unstable {at} (|z| {:.5}): it cannot hold the rotor at its static \
                 point",
                self.spectral_radius
            ));
        }
        for a in &self.ambs {
            let [x, y] = a.displacement_m;
            if a.beyond_sag_fraction {
                out.push(format!(
                    "at rest {} hangs at ({:.1}, {:.1}) µm, {:.0} % of its air gap (beyond \
                     {:.0} %: the static point is off the centre the loop was designed at)",
                    a.amb,
                    1e6 * x,
                    1e6 * y,
                    100.0 * a.gap_fraction,
                    100.0 * SAG_FRACTION
                ));
            }
            if a.over_limit {
                let i = a.current_a[0].abs().max(a.current_a[1].abs());
                out.push(format!(
                    "at rest {} needs {:.3} A of static current on its {:.3} A bias, beyond its \
                     {:.3} A current limit",
                    a.amb,
                    i,
                    a.bias_current_a.unwrap_or(0.0),
                    a.current_limit_a.unwrap_or(f64::INFINITY)
                ));
            }
        }
        out
    }
}

/// The loop's fixed-point equations `R(z) = L z + r₀ + N(z)` in `z = (q, x_c, x̂)` (module doc).
struct Equations {
    l: Mat<f64>,
    r0: Vec<f64>,
    /// `u = U z + u₀`.
    u: Mat<f64>,
    u0: Vec<f64>,
    /// Per AMB axis: its displacement row on `q`, its unit force `m_k` on the plant rows.
    rows: Vec<Vec<f64>>,
    unit: Vec<Vec<f64>>,
    static_a: Vec<f64>,
    nd: usize,
}

/// The static operating point of `kind`'s loop in `sim` at `speed_hz` (module doc).
pub fn static_point(
    sim: &Simulation,
    kind: ControllerKind,
    speed_hz: f64,
) -> Result<StaticPoint, SimError> {
    let ctrl = sim.controller(kind)?;
    let lin = LinearErom::new(&sim.design.erom);
    let eq = equations(sim, &ctrl, &lin, speed_hz)?;
    let singular = || SimError::StaticPoint(kind);
    let rhs = Mat::from_fn(eq.r0.len(), 1, |i, _| -eq.r0[i]);
    let z0 = solve_nonsingular(eq.l.as_ref(), rhs.as_ref()).ok_or_else(singular)?;
    let mut z: Vec<f64> = (0..z0.nrows()).map(|i| z0[(i, 0)]).collect();
    let linear = amb_displacements(&eq, &z);
    let mut iterations = 0;
    let mut converged = false;
    while !converged {
        if iterations == NEWTON_ITERATIONS {
            return Err(singular());
        }
        iterations += 1;
        let (r, j) = eq.residual(sim, &z);
        let rhs = Mat::from_fn(r.len(), 1, |i, _| -r[i]);
        let dz = solve_nonsingular(j.as_ref(), rhs.as_ref()).ok_or_else(singular)?;
        let (mut step, mut size) = (0.0f64, 0.0f64);
        for (i, v) in z.iter_mut().enumerate() {
            *v += dz[(i, 0)];
            if i < eq.nd {
                step = step.max(dz[(i, 0)].abs());
                size = size.max(v.abs());
            }
        }
        converged = step <= NEWTON_TOLERANCE * size.max(1e-9);
    }
    let nonlinear = amb_displacements(&eq, &z);
    let correction = linear
        .iter()
        .zip(&nonlinear)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let u = eq.currents(&z);
    let ambs = sim
        .ambs
        .iter()
        .enumerate()
        .map(|(a, name)| amb_static(sim, name, a, &nonlinear, &u))
        .collect();
    let mut sensors = Vec::with_capacity(sim.sensors.len());
    for (name, &zs) in sim.sensors.iter().zip(&sim.rotor.sensor_z) {
        let x = dot(&station(&lin, zs, Direction::X)?, &z[..eq.nd]);
        let y = dot(&station(&lin, zs, Direction::Y)?, &z[..eq.nd]);
        sensors.push(SensorStatic {
            sensor: name.clone(),
            displacement_m: [x, y],
        });
    }
    Ok(StaticPoint {
        controller: kind,
        speed_hz,
        ambs,
        sensors,
        nonlinear_correction_m: correction,
        newton_iterations: iterations,
        spectral_radius: super::stability::transition(&sim.design, &ctrl, speed_hz)
            .and_then(|m| super::stability::spectral_radius(&m))
            .unwrap_or(f64::NAN),
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Per AMB axis its station's displacement at `z`.
fn amb_displacements(eq: &Equations, z: &[f64]) -> Vec<f64> {
    eq.rows.iter().map(|r| dot(r, &z[..eq.nd])).collect()
}

/// AMB `a` of the point: its axes' displacements `x` and coil currents `i`.
fn amb_static(sim: &Simulation, name: &str, a: usize, x: &[f64], i: &[f64]) -> AmbStatic {
    let act = &sim.rotor.actuators[2 * a];
    let (dx, dy) = (x[2 * a], x[2 * a + 1]);
    let gap = act.circuit.map_or(f64::NAN, |c| c.2);
    let bias = act.circuit.map(|c| c.1);
    let fraction = dx.hypot(dy) / gap;
    let current = [i[2 * a], i[2 * a + 1]];
    let need = bias.unwrap_or(0.0) + current[0].abs().max(current[1].abs());
    AmbStatic {
        amb: name.to_string(),
        displacement_m: [dx, dy],
        gap_fraction: fraction,
        current_a: current,
        bias_current_a: bias,
        current_limit_a: act.current_limit,
        over_limit: act.current_limit.is_some_and(|l| need > l),
        beyond_sag_fraction: fraction > SAG_FRACTION,
    }
}

impl Equations {
    /// The coil current command of every axis at `z`: static plus the controller's, A.
    fn currents(&self, z: &[f64]) -> Vec<f64> {
        (0..self.u.nrows())
            .map(|k| {
                let u: f64 = (0..z.len()).map(|j| self.u[(k, j)] * z[j]).sum();
                self.static_a[k] + u + self.u0[k]
            })
            .collect()
    }

    /// `R(z)` and its Jacobian with the force law of `sim` (module doc).
    fn residual(&self, sim: &Simulation, z: &[f64]) -> (Vec<f64>, Mat<f64>) {
        let n = z.len();
        let mut r: Vec<f64> = (0..n)
            .map(|i| self.r0[i] + (0..n).map(|j| self.l[(i, j)] * z[j]).sum::<f64>())
            .collect();
        let mut jac = self.l.clone();
        let i = self.currents(z);
        for (k, mag) in sim.rotor.magnets.iter().enumerate() {
            let x = dot(&self.rows[k], &z[..self.nd]);
            let design = design_axis(sim, k);
            let (ki, ks) = (design.current_gain, design.negative_stiffness);
            let (hx, hi) = (1e-9, 1e-6);
            let f = mag.force(i[k], x);
            let fx = (mag.force(i[k], x + hx) - mag.force(i[k], x - hx)) / (2.0 * hx);
            let fi = (mag.force(i[k] + hi, x) - mag.force(i[k] - hi, x)) / (2.0 * hi);
            let extra = f - ks * x - ki * i[k];
            for (row, &m) in self.unit[k].iter().enumerate() {
                r[row] += m * extra;
                for j in 0..n {
                    let dq = if j < self.nd { self.rows[k][j] } else { 0.0 };
                    jac[(row, j)] += m * ((fi - ki) * self.u[(k, j)] + (fx - ks) * dq);
                }
            }
        }
        (r, jac)
    }
}

/// `l[o + r, ·] += Σ_k g[r, k] c[k, ·]` and `r0[o + r] += Σ_k g[r, k] c0[k]` over the rows `r` of
/// `g` (columns `g_cols` of it): a block of rows fed by a signal `c z + c0`.
fn add_rows(
    (l, r0): (&mut Mat<f64>, &mut [f64]),
    (o, g, g_cols): (usize, faer::MatRef<'_, f64>, std::ops::Range<usize>),
    (c, c0): (&Mat<f64>, &[f64]),
) {
    for r in 0..g.nrows() {
        for (k, gc) in g_cols.clone().enumerate() {
            let w = g[(r, gc)];
            for j in 0..c.ncols() {
                l[(o + r, j)] += w * c[(k, j)];
            }
            r0[o + r] += w * c0[k];
        }
    }
}

/// The Kalman filter's rows `(Φ_o − I) x̂ + Γ_o [u; C q]` from row (and column) `o` on.
fn observer_rows(
    (l, r0): (&mut Mat<f64>, &mut [f64]),
    (phi_o, gamma_o): &(Mat<f64>, Mat<f64>),
    (c_p, o): (&Mat<f64>, usize),
    (u, u0): (&Mat<f64>, &[f64]),
) {
    let (np, na, nd) = (phi_o.nrows(), u.nrows(), c_p.ncols() / 2);
    for r in 0..np {
        l[(o + r, o + r)] -= 1.0;
        for j in 0..np {
            l[(o + r, o + j)] += phi_o[(r, j)];
        }
    }
    let y = Mat::from_fn(na, u.ncols(), |k, j| if j < nd { c_p[(k, j)] } else { 0.0 });
    add_rows((l, r0), (o, gamma_o.as_ref(), 0..na), (u, u0));
    let zero = vec![0.0; na];
    add_rows((l, r0), (o, gamma_o.as_ref(), na..2 * na), (&y, &zero));
}

/// Per AMB axis, its station's displacement row on `q` and its unit force `m_k` on the plant
/// rows (`B₂ e_k / k_i`).
#[allow(clippy::type_complexity)]
fn amb_rows(
    sim: &Simulation,
    lin: &LinearErom,
    b_i: &Mat<f64>,
) -> Result<(Vec<Vec<f64>>, Vec<Vec<f64>>), SimError> {
    let nd = lin.n_dof();
    let (mut rows, mut unit) = (Vec::new(), Vec::new());
    for (a, &za) in sim.rotor.amb_z.iter().enumerate() {
        for (d, dir) in [Direction::X, Direction::Y].into_iter().enumerate() {
            let k = 2 * a + d;
            rows.push(station(lin, za, dir)?);
            let ki = sim.rotor.magnets[k].actuator.current_gain;
            unit.push((0..nd).map(|r| b_i[(nd + r, k)] / ki).collect());
        }
    }
    Ok((rows, unit))
}

/// `e = E z + e₀` of `ctrl`'s law (module doc; `hung`: the LQ's linearisation state).
fn error_signal(
    ctrl: &DigitalController,
    law: &crate::closedloop::sampled_loop::DigitalLaw,
    c_p: &Mat<f64>,
    (nd, n): (usize, usize),
    hung: &[f64],
) -> (Mat<f64>, Vec<f64>) {
    let (na, nc) = (ctrl.n_axes, ctrl.n_controller);
    let np = ctrl.n_plant;
    let mut e = Mat::<f64>::zeros(na, n);
    let mut e0 = vec![0.0; na];
    for k in 0..na {
        for j in 0..nd {
            e[(k, j)] = -c_p[(k, j)];
        }
        let Some(kk) = &law.k else { continue };
        for j in 0..nc {
            e[(k, nd + j)] = -kk[(k, j)];
        }
        for j in 0..np {
            let g = kk[(k, nc + j)];
            match ctrl.kind {
                ControllerKind::Lqg => e[(k, nd + nc + j)] = -g,
                _ => {
                    if j < nd {
                        e[(k, j)] -= g;
                    }
                    e0[k] += g * hung.get(j).copied().unwrap_or(0.0);
                }
            }
        }
    }
    (e, e0)
}

/// The linear part of the fixed-point equations of `ctrl`'s loop at `speed_hz` (module doc).
fn equations(
    sim: &Simulation,
    ctrl: &DigitalController,
    lin: &LinearErom,
    speed_hz: f64,
) -> Result<Equations, SimError> {
    let (a_p, b_i, c_p) = plant_at(&sim.design, speed_hz);
    let law = law_at(ctrl, speed_hz);
    let (nd, na, nc) = (lin.n_dof(), ctrl.n_axes, ctrl.n_controller);
    let np = a_p.nrows();
    let no = if ctrl.kind == ControllerKind::Lqg {
        np
    } else {
        0
    };
    let n = nd + nc + no;
    let static_a: Vec<f64> = (0..na)
        .map(|k| sim.static_current_a.get(k).copied().unwrap_or(0.0))
        .collect();
    // The state the LQ gain is linearised at (the engine's: the hung rotor).
    let mut hung = vec![0.0; 4 * (2 + sim.rotor.model.n_modes())];
    if ctrl.needs_plant_state() && !sim.static_current_a.is_empty() {
        let mut rotor = sim.rotor.clone();
        rotor.hung_radial_state(2.0 * PI * speed_hz, &static_a, &mut hung)?;
    }
    let (e, e0) = error_signal(ctrl, &law, &c_p, (nd, n), &hung);
    // u = U z + u₀ = C_c x_c + D_c e.
    let mut u = Mat::from_fn(na, n, |k, j| {
        if (nd..nd + nc).contains(&j) {
            law.c_c[(k, j - nd)]
        } else {
            0.0
        }
    });
    let mut u0 = vec![0.0; na];
    add_rows((&mut u, &mut u0), (0, law.d_c.as_ref(), 0..na), (&e, &e0));
    let mut l = Mat::<f64>::zeros(n, n);
    let mut r0 = vec![0.0; n];
    for r in 0..nd {
        for j in 0..nd {
            l[(r, j)] = a_p[(nd + r, j)];
        }
    }
    let drive: Vec<f64> = (0..na).map(|k| static_a[k] + u0[k]).collect();
    let b2 = b_i.as_ref().subrows(nd, nd);
    add_rows((&mut l, &mut r0), (0, b2, 0..na), (&u, &drive));
    for (w, &zw) in sim.rotor.weights.iter().zip(&sim.rotor.weight_z) {
        let col = force_column(lin, &station(lin, zw, Direction::Y)?)?;
        for r in 0..nd {
            r0[r] -= w * col[nd + r];
        }
    }
    for r in 0..nc {
        l[(nd + r, nd + r)] -= 1.0;
        for j in 0..nc {
            l[(nd + r, nd + j)] += law.phi_c[(r, j)];
        }
    }
    add_rows(
        (&mut l, &mut r0),
        (nd, law.gamma_c.as_ref(), 0..na),
        (&e, &e0),
    );
    if let Some(obs) = &law.observer {
        observer_rows((&mut l, &mut r0), obs, (&c_p, nd + nc), (&u, &u0));
    }
    let (rows, unit) = amb_rows(sim, lin, &b_i)?;
    Ok(Equations {
        l,
        r0,
        u,
        u0,
        rows,
        unit,
        static_a,
        nd,
    })
}
