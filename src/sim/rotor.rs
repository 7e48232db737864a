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

use super::design::ControlDesign;
use super::SimError;
use crate::control::Actuator;
use crate::erom::{Direction, Erom, LinearErom};
use crate::input::{BackupBearing, RotorSpec};
use crate::multibody::{MultibodyModel, SpinDrive};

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
    /// Contact force magnitude (normal) at each backup, at the last force evaluation.
    pub contact: Vec<f64>,
}

const DIRS: [Direction; 2] = [Direction::X, Direction::Y];

impl NonlinearRotor {
    /// The rotor of `spec` (its AMBs, `[[unbalance]]`, `[[backup_bearing]]`) on its EROM.
    pub fn new(spec: &RotorSpec, erom: &Erom) -> Result<Self, SimError> {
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
        sim.resolve_unbalance(erom.target.mass);
        let nu = model.n_inputs();
        let nr = 2 * lin.n_dof();
        Ok(Self {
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

    /// Sensor readings (x, y per sensor) of a state.
    pub fn sensors(&self, x: &[f64], out: &mut [f64]) {
        let y = self.model.output(x);
        out.copy_from_slice(&y[..self.n_sensor_outputs]);
    }

    /// The radial state of the linear plant (`LinearErom` coordinates and rates).
    pub fn radial_state(&self, x: &[f64], out: &mut [f64]) {
        self.model.radial_state(x, out);
    }

    /// Fills the model inputs for state `x`, held currents and spin acceleration `alpha`.
    fn forces(&mut self, x: &[f64], current: &[f64], alpha: f64) {
        let y = self.model.output(x);
        let na = self.actuators.len();
        let ns = self.n_sensor_outputs;
        for (k, a) in self.actuators.iter().enumerate() {
            let g = a.circuit.map_or(f64::INFINITY, |c| 0.99 * c.2);
            self.u[k] = a.force(current[k], y[ns + k].clamp(-g, g));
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

    /// `dx/dt` with the currents held and spin acceleration `alpha` (rad/s²).
    pub fn derivative(&mut self, x: &[f64], current: &[f64], alpha: f64, dx: &mut [f64]) {
        self.forces(x, current, alpha);
        let f = self.model.rhs(x, &self.u);
        dx.copy_from_slice(&f);
    }

    /// Whether any backup station is beyond `fraction` of its clearance.
    pub fn near_contact(&self, x: &[f64], fraction: f64) -> bool {
        if self.backups.is_empty() {
            return false;
        }
        let y = self.model.output(x);
        let yb = self.n_sensor_outputs + self.actuators.len();
        self.backups
            .iter()
            .enumerate()
            .any(|(b, bb)| y[yb + 2 * b].hypot(y[yb + 2 * b + 1]) > fraction * bb.clearance)
    }

    /// The contact forces at state `x` (normal, per backup bearing).
    pub fn contact_at(&mut self, x: &[f64], current: &[f64]) -> &[f64] {
        self.forces(x, current, 0.0);
        &self.contact
    }

    /// The state of the rotor at rest, spinning at `speed` rad/s, its centre offset by
    /// `(dx, dy)` (a rigid translation).
    pub fn initial_state(&self, speed: f64, dx: f64, dy: f64) -> Result<Vec<f64>, SimError> {
        let (mut x, _) = self.model.equilibrium(speed)?;
        let o = self.model.q_offset();
        x[o] += dx;
        x[o + 1] += dy;
        Ok(x)
    }

    /// `1 / m_eff` of a lateral force at `z` on the free rotor (rigid translation and tilt and
    /// every retained mode): `1/M + ℓ²/J + Σ u_r(z)²/μ_r`.
    pub fn inverse_mass_at(design: &ControlDesign, z: f64) -> Option<f64> {
        let e = &design.erom;
        let w = e.mesh.translation_weights(z)?;
        let l = z - e.target.cg_z;
        let modal: f64 = e
            .modes
            .iter()
            .map(|m| {
                let u: f64 = w.iter().map(|&(i, c)| c * m.shape[i]).sum();
                u * u / m.modal_mass_kg
            })
            .sum();
        Some(1.0 / e.target.mass + l * l / e.target.diametral_inertia + modal)
    }
}
