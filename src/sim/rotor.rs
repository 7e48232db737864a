//! The continuous plant of the simulation: the nonlinear multibody EROM (eq. 5-20, speed
//! prescribed) with the forces that act on it between two controller samples.
//!
//! - AMB axis k (current `i_k` held): the nonlinear differential law of
//!   [`crate::control::Actuator::force`] at the axis displacement `x_k` of the AMB station,
//!   `x_k` clipped to ±0.99 g0 (the law is singular at the pole face; a backup bearing keeps
//!   the rotor away from it).
//! - Unbalance `U` at angle φ (spin angle θ, speed Ω, acceleration α), the inertial reaction of
//!   the eccentric mass: `F_x = U (Ω² cos ψ + α sin ψ)`, `F_y = U (Ω² sin ψ − α cos ψ)`,
//!   `ψ = θ + φ`.
//! - Backup bearing (clearance c, stiffness k, damping d, friction μ, journal radius R): with
//!   the station's radial displacement `r` and unit normal `n`, penetration `δ = r − c`,
//!   `F_n = max(0, k δ + d δ̇)` for `δ > 0`, zero inside the clearance; Coulomb friction
//!   `F_t = −μ F_n tanh(v_s / v_0)` along the tangent `t = e_z × n`, at the slip speed
//!   `v_s = ṙ·t + Ω R` of the rotor surface (`v_0` = 1 mm/s regularises the sign). The station
//!   velocity is the linear one, `(row of the station) · q̇` in the radial coordinates (its error
//!   is second order in the tilt). The friction torque on the spin is taken by the speed drive.

use super::chain::SignalChain;
use super::design::ControlDesign;
use super::SimError;
use crate::control::Actuator;
use crate::erom::{Direction, Erom, LinearErom};
use crate::input::{BackupBearing, RotorSpec};
use crate::multibody::{MultibodyModel, MultibodyWork, SpinDrive};
use std::f64::consts::PI;

/// Slip speed scale of the friction regularisation, m/s.
pub const SLIP_SCALE: f64 = 1e-3;

/// The rotor with its AMBs, unbalances and backup bearings.
#[derive(Clone, Debug)]
pub struct NonlinearRotor {
    pub model: MultibodyModel,
    pub actuators: Vec<Actuator>,
    pub backups: Vec<BackupBearing>,
    /// `(U kg m, φ rad)` of each unbalance.
    pub unbalances: Vec<(f64, f64)>,
    /// Velocity rows (x, y) of each backup station on the radial rates.
    backup_rows: Vec<[Vec<f64>; 2]>,
    n_sensor_outputs: usize,
    radial: Vec<f64>,
    u: Vec<f64>,
    /// Outputs of the multibody model (sensors, AMB stations, backup stations) at the last
    /// evaluation.
    y: Vec<f64>,
    coil: Vec<f64>,
    work: MultibodyWork,
    /// Per axis: amplifier bandwidth ω_a and sensor bandwidth ω_s (rad/s; None ideal), and the
    /// sensor signal the axis reads.
    amplifier_rad_s: Vec<Option<f64>>,
    sensor_rad_s: Vec<Option<f64>>,
    axis_sensor: Vec<usize>,
    /// Contact force magnitude (normal) at each backup, at the last force evaluation.
    pub contact: Vec<f64>,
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
        let pairs = |z: f64| DIRS.map(|d| (z, d));
        let mut inputs: Vec<(f64, Direction)> = spec.ambs.iter().flat_map(|a| pairs(a.z)).collect();
        inputs.extend(spec.sim.unbalances.iter().flat_map(|u| pairs(u.z)));
        inputs.extend(spec.sim.backup_bearings.iter().flat_map(|b| pairs(b.z)));
        let mut outputs: Vec<(f64, Direction)> =
            spec.sensors.iter().flat_map(|s| pairs(s.z)).collect();
        outputs.extend(spec.ambs.iter().flat_map(|a| pairs(a.z)));
        outputs.extend(spec.sim.backup_bearings.iter().flat_map(|b| pairs(b.z)));
        let model = MultibodyModel::new(erom, &inputs, &outputs)?.with_drive(SpinDrive::Speed);
        let backup_rows = spec
            .sim
            .backup_bearings
            .iter()
            .map(|b| {
                let row = |d| lin.station_row(b.z, d).ok_or(SimError::Station(b.z));
                Ok([row(Direction::X)?, row(Direction::Y)?])
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        let mut sim = spec.sim.clone();
        sim.resolve_unbalance(erom.target.mass_kg);
        let nu = model.n_inputs();
        let nr = 2 * lin.n_dof();
        let na = 2 * spec.ambs.len();
        if axis_sensor.len() != na || axis_sensor.iter().any(|&s| s >= 2 * spec.sensors.len()) {
            return Err(SimError::Invalid(format!(
                "{} axis sensor signals for {na} axes and {} sensor signals",
                axis_sensor.len(),
                2 * spec.sensors.len()
            )));
        }
        let rad = |f: Option<f64>| f.map(|f| 2.0 * PI * f);
        Ok(Self {
            amplifier_rad_s: (0..na)
                .map(|k| rad(chain.axis(k).amplifier_bandwidth_hz))
                .collect(),
            sensor_rad_s: (0..na)
                .map(|k| rad(chain.axis(k).sensor_bandwidth_hz))
                .collect(),
            axis_sensor,
            y: vec![0.0; model.n_outputs()],
            coil: vec![0.0; na],
            work: model.work(),
            actuators: spec
                .ambs
                .iter()
                .flat_map(|a| [Actuator::new(a), Actuator::new(a)])
                .collect(),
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

    /// States: the multibody model's, then per axis the amplifier's coil current (A) and the
    /// sensor's filtered reading (m) (unused, constant, for an ideal element).
    pub fn n_states(&self) -> usize {
        self.model.n_states() + 2 * self.actuators.len()
    }

    /// Evaluates the model outputs at `x` (read by the accessors below).
    pub fn observe(&mut self, x: &[f64]) {
        let n = self.model.n_states();
        self.model.output_into(&x[..n], &mut self.y);
    }

    /// Sensor signals (x, y per sensor) at the last [`Self::observe`].
    pub fn sensors(&self) -> &[f64] {
        &self.y[..self.n_sensor_outputs]
    }

    /// What each axis reads (m): its sensor signal through the sensor lag, at the last
    /// [`Self::observe`] of `x`.
    pub fn readings(&self, x: &[f64], out: &mut [f64]) {
        let base = self.model.n_states() + self.actuators.len();
        for (k, o) in out.iter_mut().enumerate() {
            *o = match self.sensor_rad_s[k] {
                Some(_) => x[base + k],
                None => self.y[self.axis_sensor[k]],
            };
        }
    }

    /// The coil currents (A) for a state and the held command: the amplifier states, or the
    /// command itself for an ideal amplifier.
    pub fn coil_currents(&self, x: &[f64], command: &[f64], out: &mut [f64]) {
        let base = self.model.n_states();
        for (k, o) in out.iter_mut().enumerate() {
            *o = match self.amplifier_rad_s[k] {
                Some(_) => x[base + k],
                None => command[k],
            };
        }
    }

    /// The radial state of the linear plant (`LinearErom` coordinates and rates).
    pub fn radial_state(&self, x: &[f64], out: &mut [f64]) {
        self.model.radial_state(x, out);
    }

    /// The state at which the chain is at rest for the rotor state `x` (coil currents zero,
    /// sensor states equal to the signals).
    pub fn settle_chain(&mut self, x: &mut [f64]) {
        self.observe(x);
        let (n, na) = (self.model.n_states(), self.actuators.len());
        for k in 0..na {
            x[n + k] = 0.0;
            x[n + na + k] = self.y[self.axis_sensor[k]];
        }
    }

    /// Fills the model inputs for state `x` (outputs observed), coil currents and spin
    /// acceleration `alpha`.
    fn forces(&mut self, x: &[f64], alpha: f64) {
        let y = &self.y;
        let na = self.actuators.len();
        let ns = self.n_sensor_outputs;
        for (k, a) in self.actuators.iter().enumerate() {
            let g = a.circuit.map_or(f64::INFINITY, |c| 0.99 * c.2);
            self.u[k] = a.force(self.coil[k], y[ns + k].clamp(-g, g));
        }
        let (theta, omega) = (x[self.model.q_offset() + 7], x[5]);
        let mut j = na;
        for &(amount, phi) in &self.unbalances {
            let (s, c) = (theta + phi).sin_cos();
            self.u[j] = amount * (omega * omega * c + alpha * s);
            self.u[j + 1] = amount * (omega * omega * s - alpha * c);
            j += 2;
        }
        if !self.backups.is_empty() {
            self.model.radial_state(x, &mut self.radial);
        }
        let nr = self.radial.len() / 2;
        let yb = ns + na;
        for (b, bb) in self.backups.iter().enumerate() {
            let (dx, dy) = (y[yb + 2 * b], y[yb + 2 * b + 1]);
            let r = dx.hypot(dy);
            let (mut fx, mut fy, mut fn_) = (0.0, 0.0, 0.0);
            if r > bb.clearance {
                let (nx, ny) = (dx / r, dy / r);
                let v =
                    |row: &[f64]| -> f64 { (0..nr).map(|i| row[i] * self.radial[nr + i]).sum() };
                let rows = &self.backup_rows[b];
                let (vx, vy) = (v(&rows[0]), v(&rows[1]));
                let dr = vx * nx + vy * ny;
                fn_ = (bb.stiffness * (r - bb.clearance) + bb.damping * dr).max(0.0);
                let (tx, ty) = (-ny, nx);
                let slip = vx * tx + vy * ty + omega * bb.journal_radius;
                let ft = -bb.friction * fn_ * (slip / SLIP_SCALE).tanh();
                fx = -fn_ * nx + ft * tx;
                fy = -fn_ * ny + ft * ty;
            }
            self.u[j] = fx;
            self.u[j + 1] = fy;
            self.contact[b] = fn_;
            j += 2;
        }
        self.u[j] = 0.0;
        self.u[j + 1] = alpha;
    }

    /// `dx/dt` with the current commands held and spin acceleration `alpha` (rad/s²); `x` and
    /// `dx` of length [`Self::n_states`]. No allocation.
    pub fn derivative(&mut self, x: &[f64], command: &[f64], alpha: f64, dx: &mut [f64]) {
        let (n, na) = (self.model.n_states(), self.actuators.len());
        self.model.output_into(&x[..n], &mut self.y);
        let mut coil = std::mem::take(&mut self.coil);
        self.coil_currents(x, command, &mut coil);
        self.coil = coil;
        self.forces(x, alpha);
        self.model
            .rhs_into(&x[..n], &self.u, &mut dx[..n], &mut self.work);
        for k in 0..na {
            dx[n + k] = self.amplifier_rad_s[k].map_or(0.0, |w| w * (command[k] - x[n + k]));
            dx[n + na + k] = self.sensor_rad_s[k]
                .map_or(0.0, |w| w * (self.y[self.axis_sensor[k]] - x[n + na + k]));
        }
    }

    /// Whether any backup station is beyond `fraction` of its clearance (at the last
    /// [`Self::observe`]).
    pub fn near_contact(&self, fraction: f64) -> bool {
        let yb = self.n_sensor_outputs + self.actuators.len();
        self.backups.iter().enumerate().any(|(b, bb)| {
            self.y[yb + 2 * b].hypot(self.y[yb + 2 * b + 1]) > fraction * bb.clearance
        })
    }

    /// The normal contact forces (N, per backup bearing) at state `x` with the held commands.
    pub fn contact_at(&mut self, x: &[f64], command: &[f64]) -> &[f64] {
        let n = self.model.n_states();
        self.model.output_into(&x[..n], &mut self.y);
        let mut coil = std::mem::take(&mut self.coil);
        self.coil_currents(x, command, &mut coil);
        self.coil = coil;
        self.forces(x, 0.0);
        &self.contact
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
