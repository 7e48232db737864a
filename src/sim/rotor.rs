//! The continuous plant of the simulation: the nonlinear multibody EROM (eq. 5-20, speed
//! prescribed) with the forces that act on it between two controller samples.
//!
//! - AMB axis k (current `i_k` held): the saturating differential law of [`super::magnet`] at
//!   the axis displacement `x_k` of the AMB station (bounded at and beyond the pole faces);
//!   zero once the amplifiers have lost power ([`NonlinearRotor::power_lost`]).
//! - Unbalance `U` at angle φ (spin angle θ, speed Ω, acceleration α), the inertial reaction of
//!   the eccentric mass: `F_x = U (Ω² cos ψ + α sin ψ)`, `F_y = U (Ω² sin ψ − α cos ψ)`,
//!   `ψ = θ + φ`.
//! - Backup bearings: the penalty contact with Coulomb friction of [`super::contact`]. The
//!   station velocity is the linear one, `(row of the station) · q̇` in the radial coordinates
//!   (its error is second order in the tilt). The friction torque on the spin is taken by the
//!   speed drive.
//! - Gravity of a horizontal rotor (`[rotor] orientation = "horizontal"`): `−m_j g e_y` at the
//!   centre of every EROM body j (the weight of the bodies the EROM lumps the rotor into; a
//!   vertical rotor's weight is axial, carried by the thrust bearing, and acts on no radial
//!   coordinate).
//!
//! Beside the rotor and the chain the state carries energy integrals (integrated by the same
//! RK4 steps, so they are the run's quadratures): per backup bearing the friction heat
//! `∫ −F_t v_s dt` and the work of the normal force on the bearing `∫ F_n δ̇ dt` (its spring
//! energy plus its damping's heat), and the work of the AMB, unbalance and gravity forces on
//! the rotor `∫ Σ F_k · v_k dt`; the layout of that state and its read-outs are [`state`]'s.

use super::contact::ContactForce;
use super::design::ControlDesign;
use super::lags::LagStep;
use super::magnet::{MagnetAxis, DEFAULT_SATURATION_T};
use super::SimError;
use crate::closedloop::gravity::GRAVITY_M_S2;
use crate::control::Actuator;
use crate::control::{AxisChain, SignalChain};
use crate::erom::{Direction, Erom, LinearErom};
use crate::input::{BackupBearing, Orientation, RotorSpec};
use crate::multibody::{MultibodyModel, MultibodyWork, SpinDrive};
use std::f64::consts::PI;

pub use super::contact::SLIP_SCALE;

mod state;

/// The rotor with its AMBs, unbalances and backup bearings.
#[derive(Clone, Debug)]
pub struct NonlinearRotor {
    pub model: MultibodyModel,
    pub actuators: Vec<Actuator>,
    /// The force law of each axis (saturating, [`super::magnet`]).
    pub magnets: Vec<MagnetAxis>,
    pub backups: Vec<BackupBearing>,
    /// `1 / m_eff` of each backup station (1/kg, [`NonlinearRotor::inverse_mass_at`]), for the
    /// step in contact; 0 until the simulation sets it.
    pub backup_inverse_mass: Vec<f64>,
    /// The weight on each EROM body, N (`m_j g` along −y; empty for a vertical rotor), and
    /// each body's station, m.
    pub weights: Vec<f64>,
    pub weight_z: Vec<f64>,
    /// The amplifiers have lost power: every coil current is zero.
    pub power_lost: bool,
    /// `μ_r ω_r²` of each retained mode, N/m.
    modal_stiffness: Vec<f64>,
    /// The sensors' and the AMBs' stations, m (file order).
    pub sensor_z: Vec<f64>,
    pub amb_z: Vec<f64>,
    /// `(U kg m, φ rad)` of each unbalance.
    pub unbalances: Vec<(f64, f64)>,
    /// Velocity rows (x, y) of each backup station on the radial rates.
    pub(super) backup_rows: Vec<[Vec<f64>; 2]>,
    /// Velocity rows of the AMB, unbalance and gravity inputs (in input order), for their work.
    work_rows: Vec<Vec<f64>>,
    pub(super) n_sensor_outputs: usize,
    pub(super) radial: Vec<f64>,
    u: Vec<f64>,
    /// Outputs of the multibody model (sensors, AMB stations, backup stations) at the last
    /// evaluation.
    pub(super) y: Vec<f64>,
    pub(super) coil: Vec<f64>,
    work: MultibodyWork,
    /// Per axis: amplifier bandwidth ω_a and sensor bandwidth ω_s (rad/s; None ideal), and the
    /// sensor signal the axis reads.
    amplifier_rad_s: Vec<Option<f64>>,
    sensor_rad_s: Vec<Option<f64>>,
    axis_sensor: Vec<usize>,
    /// The exact step of the lags over one RK4 step ([`super::lags`]).
    pub(super) lags: LagStep,
    /// Contact force magnitude (normal) at each backup, at the last force evaluation.
    pub contact: Vec<f64>,
    /// The whole contact force of each backup at the last force evaluation.
    pub contact_detail: Vec<ContactForce>,
    /// The friction's regularisation speed of each backup for the current sample, m/s
    /// ([`super::contact::slip_scale`]).
    pub slip_scale: Vec<f64>,
}

const DIRS: [Direction; 2] = [Direction::X, Direction::Y];

impl NonlinearRotor {
    /// The rotor of `spec` (its AMBs, `[[unbalance]]`, `[[backup_bearing]]`) on its EROM with
    /// an ideal signal chain.
    pub fn new(spec: &RotorSpec, erom: &Erom) -> Result<Self, SimError> {
        let axis_sensor = (0..2 * spec.ambs.len()).map(|k| k % 2).collect();
        Self::with_chain(spec, erom, &SignalChain::default(), axis_sensor)
    }

    /// The rotor with the amplifier and sensor lags of `chain`; `axis_sensor[k]` is the sensor
    /// signal (x, y per sensor in file order) that axis `k` reads.
    pub fn with_chain(
        spec: &RotorSpec,
        erom: &Erom,
        chain: &SignalChain,
        axis_sensor: Vec<usize>,
    ) -> Result<Self, SimError> {
        let lin = LinearErom::new(erom);
        let (inputs, outputs, bodies) = stations(spec, erom);
        let model = MultibodyModel::new(erom, &inputs, &outputs)?.with_drive(SpinDrive::Speed);
        let (backup_rows, work_rows) = velocity_rows(spec, &lin, &inputs, bodies.len())?;
        let mut sim = spec.sim.clone();
        sim.resolve_unbalance(erom.target.mass_kg);
        let nu = model.n_inputs();
        let nr = 2 * lin.n_dof();
        let na = 2 * spec.ambs.len();
        if axis_sensor.len() != na || axis_sensor.iter().any(|&s| s >= 2 * spec.sensors.len()) {
            return Err(SimError::AxisSensors {
                signals: axis_sensor.len(),
                axes: na,
                sensor_signals: 2 * spec.sensors.len(),
            });
        }
        let rad = |f: Option<f64>| f.map(|f| 2.0 * PI * f);
        let lag = |f: fn(&AxisChain) -> Option<f64>| -> Vec<Option<f64>> {
            (0..na).map(|k| rad(f(&chain.axis(k)))).collect()
        };
        let amplifier_rad_s = lag(|a| a.amplifier_bandwidth_hz);
        let sensor_rad_s = lag(|a| a.sensor_bandwidth_hz);
        Ok(Self {
            lags: LagStep::new(amplifier_rad_s.clone(), sensor_rad_s.clone()),
            amplifier_rad_s,
            sensor_rad_s,
            axis_sensor,
            y: vec![0.0; model.n_outputs()],
            coil: vec![0.0; na],
            work: model.work(),
            actuators: spec
                .ambs
                .iter()
                .flat_map(|a| [Actuator::new(a), Actuator::new(a)])
                .collect(),
            magnets: spec
                .ambs
                .iter()
                .flat_map(|a| [0, 1].map(|_| MagnetAxis::new(a, DEFAULT_SATURATION_T)))
                .collect(),
            backup_inverse_mass: vec![0.0; sim.backup_bearings.len()],
            weights: bodies.iter().map(|b| b.1).collect(),
            weight_z: bodies.iter().map(|b| b.0).collect(),
            power_lost: false,
            modal_stiffness: erom
                .modes
                .iter()
                .map(|m| m.modal_mass_kg * m.omega_rad_s * m.omega_rad_s)
                .collect(),
            sensor_z: spec.sensors.iter().map(|s| s.z).collect(),
            amb_z: spec.ambs.iter().map(|a| a.z).collect(),
            work_rows,
            backups: sim.backup_bearings.clone(),
            unbalances: sim
                .unbalances
                .iter()
                .map(|u| (u.amount, u.angle_deg.to_radians()))
                .collect(),
            backup_rows,
            n_sensor_outputs: 2 * spec.sensors.len(),
            radial: vec![0.0; nr],
            u: vec![0.0; nu],
            contact: vec![0.0; spec.sim.backup_bearings.len()],
            contact_detail: vec![ContactForce::default(); spec.sim.backup_bearings.len()],
            slip_scale: vec![SLIP_SCALE; spec.sim.backup_bearings.len()],
            model,
        })
    }

    /// x and y of every sensor.
    pub fn n_sensor_outputs(&self) -> usize {
        self.n_sensor_outputs
    }

    pub fn n_axes(&self) -> usize {
        self.actuators.len()
    }

    /// Advances the race spins of `x` over a step `h` just taken (backward Euler,
    /// [`super::contact::race_step`]).
    #[inline(always)]
    pub fn spin_races(&mut self, x: &mut [f64], h: f64) {
        if self.backups.iter().all(|b| b.race_inertia.is_none()) {
            return;
        }
        self.contact_at(x);
        for b in 0..self.backups.len() {
            let c = self.contact_detail[b];
            let i = self.race_index(b);
            x[i] = super::contact::race_step(
                &self.backups[b],
                x[i],
                c.slip,
                c.normal,
                h,
                self.slip_scale[b],
            );
        }
    }

    /// Displacement `(x, y)` of backup station `b` at the last [`Self::observe`], m.
    #[inline(always)]
    pub fn backup_position(&self, b: usize) -> (f64, f64) {
        let yb = self.n_sensor_outputs + self.actuators.len();
        (self.y[yb + 2 * b], self.y[yb + 2 * b + 1])
    }

    /// Speed of backup station `b` in state `x` (the linear station rows), m/s.
    #[inline(always)]
    pub fn backup_speed(&mut self, x: &[f64], b: usize) -> f64 {
        self.model.radial_state(x, &mut self.radial);
        let nr = self.radial.len() / 2;
        let rates = &self.radial[nr..];
        let v = |row: &[f64]| -> f64 { row.iter().zip(rates).map(|(a, b)| a * b).sum() };
        let rows = &self.backup_rows[b];
        v(&rows[0]).hypot(v(&rows[1]))
    }

    /// Evaluates the model outputs at `x` (read by the accessors below).
    #[inline(always)]
    pub fn observe(&mut self, x: &[f64]) {
        let n = self.model.n_states();
        self.model.output_into(&x[..n], &mut self.y);
    }

    /// The displacement of AMB axis `k`'s station at the last [`Self::observe`], m.
    #[inline(always)]
    pub fn amb_position(&self, k: usize) -> f64 {
        self.y[self.n_sensor_outputs + k]
    }

    /// Sensor signals (x, y per sensor) at the last [`Self::observe`].
    #[inline(always)]
    pub fn sensors(&self) -> &[f64] {
        &self.y[..self.n_sensor_outputs]
    }

    /// The radial state of the linear plant (`LinearErom` coordinates and rates).
    #[inline(always)]
    pub fn radial_state(&self, x: &[f64], out: &mut [f64]) {
        self.model.radial_state(x, out);
    }

    /// Puts the rotor of state `x` (at rest, centred, straight) at its static equilibrium under
    /// its weight and the AMB forces of the static currents `current` (A per axis) at the centre:
    /// each mode at `μ_r ω_r² q_r = Q_r` (`Q_r` the modal force of the weights and the AMB
    /// forces), then the rigid translation and tilt that bring the y reading of the first two
    /// sensors back to zero (of the first one only, by translation, with a single sensor).
    /// Nothing for a vertical rotor.
    pub fn hang(&mut self, x: &mut [f64], current: &[f64]) {
        if self.weights.is_empty() || current.len() != self.actuators.len() {
            return;
        }
        let n = self.model.n_modes();
        let (p, o) = (2 + n, self.model.q_offset());
        let (na, nw, nr) = (
            self.actuators.len(),
            self.weights.len(),
            self.work_rows.len(),
        );
        for r in 0..n {
            let amb: f64 = (0..na)
                .map(|k| self.work_rows[k][p + 2 + r] * self.magnets[k].force(current[k], 0.0))
                .sum();
            let weight: f64 = (0..nw)
                .map(|j| self.work_rows[nr - nw + j][p + 2 + r] * self.weights[j])
                .sum();
            x[o + 8 + n + r] = (amb - weight) / self.modal_stiffness[r];
        }
        self.observe(x);
        let cg = self.model.cg_z();
        let (dy, dpsi) = match self.sensor_z.as_slice() {
            [] => (0.0, 0.0),
            [_] => (-self.y[1], 0.0),
            [z1, z2, ..] => {
                // y_s + Δy + (z_s − z_G) Δψ = 0 at both sensors.
                let (y1, y2) = (self.y[1], self.y[3]);
                let dpsi = -(y2 - y1) / (z2 - z1);
                (-y1 - (z1 - cg) * dpsi, dpsi)
            }
        };
        self.place_rigid(x, dy, dpsi);
    }

    /// Fills the model inputs for state `x` (outputs observed), coil currents and spin
    /// acceleration `alpha`.
    #[inline(always)]
    fn forces(&mut self, x: &[f64], alpha: f64) {
        let y = &self.y;
        let na = self.actuators.len();
        let ns = self.n_sensor_outputs;
        for (k, a) in self.magnets.iter().enumerate() {
            self.u[k] = if self.power_lost {
                0.0
            } else {
                a.force(self.coil[k], y[ns + k])
            };
        }
        let (theta, omega) = (x[self.model.q_offset() + 7], x[5]);
        let mut j = na;
        for &(amount, phi) in &self.unbalances {
            let (s, c) = (theta + phi).sin_cos();
            self.u[j] = amount * (omega * omega * c + alpha * s);
            self.u[j + 1] = amount * (omega * omega * s - alpha * c);
            j += 2;
        }
        self.model.radial_state(x, &mut self.radial);
        self.contact_forces(x);
        for b in 0..self.backups.len() {
            self.u[j] = self.contact_detail[b].fx;
            self.u[j + 1] = self.contact_detail[b].fy;
            j += 2;
        }
        for w in &self.weights {
            self.u[j] = -w;
            j += 1;
        }
        self.u[j] = 0.0;
        self.u[j + 1] = alpha;
    }

    /// Power of the AMB, unbalance and gravity forces on the rotor (W), after [`Self::forces`].
    #[inline(always)]
    fn external_power(&self) -> f64 {
        let nr = self.radial.len() / 2;
        let rates = &self.radial[nr..];
        let nb2 = 2 * self.backups.len();
        let n_before = self.u.len() - 2 - self.weights.len() - nb2;
        let forces = self.u[..n_before]
            .iter()
            .chain(&self.u[n_before + nb2..self.u.len() - 2]);
        forces
            .zip(&self.work_rows)
            .map(|(f, row)| f * row.iter().zip(rates).map(|(a, b)| a * b).sum::<f64>())
            .sum()
    }

    /// `dx/dt` with the current commands held and spin acceleration `alpha` (rad/s²); `x` and
    /// `dx` of length [`Self::n_states`]. No allocation.
    pub fn derivative(&mut self, x: &[f64], command: &[f64], alpha: f64, dx: &mut [f64]) {
        self.derivative_with(x, command, alpha, dx, false);
    }

    /// [`Self::derivative`] at the next RK4 stage of the step begun by
    /// [`Self::start_lag_step`]: the coil currents of the stage's time, the lag states held
    /// (their derivatives zero) and the sensor signal recorded for the exact step.
    #[inline(always)]
    pub fn derivative_exact_lags(
        &mut self,
        x: &[f64],
        command: &[f64],
        alpha: f64,
        dx: &mut [f64],
    ) {
        self.derivative_with(x, command, alpha, dx, true);
        self.lags.stage += 1;
    }

    #[inline(always)]
    fn derivative_with(
        &mut self,
        x: &[f64],
        command: &[f64],
        alpha: f64,
        dx: &mut [f64],
        exact_lags: bool,
    ) {
        let (n, na) = (self.model.n_states(), self.actuators.len());
        self.model.output_into(&x[..n], &mut self.y);
        let mut coil = std::mem::take(&mut self.coil);
        self.coil_currents(x, command, &mut coil);
        if exact_lags {
            for k in (0..na).filter(|&k| self.lags.has_amplifier(k)) {
                coil[k] = self.lags.current(k, command[k]);
            }
            for k in 0..na {
                if self.lags.has_sensor(k) {
                    self.lags.sense(k, self.y[self.axis_sensor[k]]);
                }
            }
        }
        self.coil = coil;
        self.forces(x, alpha);
        self.model
            .rhs_into(&x[..n], &self.u, &mut dx[..n], &mut self.work);
        for k in 0..na {
            dx[n + k] = match self.amplifier_rad_s[k] {
                Some(w) if !exact_lags => w * (command[k] - x[n + k]),
                _ => 0.0,
            };
            dx[n + na + k] = match self.sensor_rad_s[k] {
                Some(w) if !exact_lags => w * (self.y[self.axis_sensor[k]] - x[n + na + k]),
                _ => 0.0,
            };
        }
        let e = n + 2 * na;
        for (b, c) in self.contact_detail.iter().enumerate() {
            dx[e + 2 * b] = c.friction_power;
            dx[e + 2 * b + 1] = -c.normal_power;
        }
        dx[e + 2 * self.backups.len()] = self.external_power();
        for b in 0..self.backups.len() {
            dx[e + 2 * self.backups.len() + 1 + b] = 0.0;
        }
    }

    /// Whether any backup station is beyond `fraction` of its clearance (at the last
    /// [`Self::observe`]).
    #[inline(always)]
    pub fn near_contact(&self, fraction: f64) -> bool {
        let yb = self.n_sensor_outputs + self.actuators.len();
        self.backups.iter().enumerate().any(|(b, bb)| {
            self.y[yb + 2 * b].hypot(self.y[yb + 2 * b + 1]) > fraction * bb.clearance
        })
    }

    /// The state of the rotor at rest, spinning at `omega_rad_s`, its centre offset by
    /// `(dx, dy)` m (a rigid translation), the chain at rest (length [`Self::n_states`]).
    pub fn initial_state(
        &mut self,
        omega_rad_s: f64,
        dx: f64,
        dy: f64,
    ) -> Result<Vec<f64>, SimError> {
        let (mut x, _) = self.model.equilibrium(omega_rad_s)?;
        let o = self.model.q_offset();
        x[o] += dx;
        x[o + 1] += dy;
        x.resize(self.n_states(), 0.0);
        self.settle_chain(&mut x);
        Ok(x)
    }

    /// `1 / m_eff` of a lateral force at `z` on the free rotor (rigid translation and tilt and
    /// every retained mode): `1/M + ℓ²/J + Σ u_r(z)²/μ_r`.
    pub fn inverse_mass_at(design: &ControlDesign, z: f64) -> Option<f64> {
        let e = &design.erom;
        let w = e.mesh.translation_weights(z)?;
        let l = z - e.target.cg_z_m;
        let modal: f64 = e
            .modes
            .iter()
            .map(|m| {
                let u: f64 = w.iter().map(|&(i, c)| c * m.shape[i]).sum();
                u * u / m.modal_mass_kg
            })
            .sum();
        Some(1.0 / e.target.mass_kg + l * l / e.target.diametral_inertia_kg_m2 + modal)
    }
}

/// The multibody model's inputs (the AMBs, unbalances and backup bearings, x and y each, then
/// the weight of every EROM body of a horizontal rotor along y), its outputs (the sensors, the
/// AMB and the backup stations) and the bodies' `(z, m g)`.
#[allow(clippy::type_complexity)]
fn stations(
    spec: &RotorSpec,
    erom: &Erom,
) -> (
    Vec<(f64, Direction)>,
    Vec<(f64, Direction)>,
    Vec<(f64, f64)>,
) {
    let pairs = |z: f64| DIRS.map(|d| (z, d));
    let mut inputs: Vec<(f64, Direction)> = spec.ambs.iter().flat_map(|a| pairs(a.z)).collect();
    inputs.extend(spec.sim.unbalances.iter().flat_map(|u| pairs(u.z)));
    inputs.extend(spec.sim.backup_bearings.iter().flat_map(|b| pairs(b.z)));
    let bodies: Vec<(f64, f64)> = if spec.orientation == Orientation::Horizontal {
        std::iter::once(&erom.reference)
            .chain(&erom.elements)
            .map(|e| (e.z_m, e.mass_kg * GRAVITY_M_S2))
            .collect()
    } else {
        Vec::new()
    };
    inputs.extend(bodies.iter().map(|b| (b.0, Direction::Y)));
    let mut outputs: Vec<(f64, Direction)> = spec.sensors.iter().flat_map(|s| pairs(s.z)).collect();
    outputs.extend(spec.ambs.iter().flat_map(|a| pairs(a.z)));
    outputs.extend(spec.sim.backup_bearings.iter().flat_map(|b| pairs(b.z)));
    (inputs, outputs, bodies)
}

/// The velocity rows (x, y) of each backup station, and of every input but the backup
/// bearings' (the AMB, unbalance and gravity inputs, whose work the state integrates), on the
/// radial rates; `n_bodies` weights end `inputs`.
#[allow(clippy::type_complexity)]
fn velocity_rows(
    spec: &RotorSpec,
    lin: &LinearErom,
    inputs: &[(f64, Direction)],
    n_bodies: usize,
) -> Result<(Vec<[Vec<f64>; 2]>, Vec<Vec<f64>>), SimError> {
    let backup_rows = spec
        .sim
        .backup_bearings
        .iter()
        .map(|b| {
            let row = |d| lin.station_row(b.z, d).ok_or(SimError::Station(b.z));
            Ok([row(Direction::X)?, row(Direction::Y)?])
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let nb2 = 2 * spec.sim.backup_bearings.len();
    let n_work = inputs.len() - nb2;
    let work_rows = inputs
        .iter()
        .enumerate()
        .filter(|(j, _)| *j < n_work - n_bodies || *j >= n_work - n_bodies + nb2)
        .map(|(_, &(z, d))| lin.station_row(z, d).ok_or(SimError::Station(z)))
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok((backup_rows, work_rows))
}
