//! The nonlinear multibody EROM by the constraint addition method (eq. 9-20).
//!
//! Per body (A and every B_j, see `body`), with `H_j = H_S,j(Q) S` and `M^H_j = diag(m I₃, J)`,
//! `J = diag(J_j, J_j, P_j)`:
//!
//! ```text
//! M^S = Σ_j H_S,jᵀ M^H_j H_S,j                                              (16)
//! F^S = Σ_j H_S,jᵀ (F^H_j − M^H_j (dH_S,j/dt) S) + Σ_k J_kᵀ F_k − K q − D q̇   (17)
//! F^H_j = (m_j g,  N_j − ω_E,j × J ω_j)                                     (11), Euler (6, 8)
//! ```
//!
//! `J_k = ∂V(z_k)/∂S` is the partial velocity of the axis point at a force station `z_k` (any z:
//! the modal translations `u_r(z)` are interpolated from the FE shapes), `F_k` the inertial
//! lateral force there; `K = diag(μ_r ω_r²)`, `D = diag(2 ζ μ_r ω_r)` are the springs of eq. 4
//! in modal form, acting on both planes. The motor torque `T` acts on A about its axis
//! (`N_A = T e_z` in N), the axial (thrust) force on A along inertial z, gravity `−g e_z` on
//! every body. Then `M^S Ṡ = F^S` (14) and `Q̇ = L S` (19):
//!
//! ```text
//! ṙ_O = V_O,   ė = ½ e ⊗ (0, Ω_x, Ω_y, 0),   θ̇ = Ω_z,   q̇ = q̇
//! ```
//!
//! so `X = (S, Q)` (eq. 23) with `S = (V_O, Ω, q̇_x, q̇_y)` (6 + 2n) and
//! `Q = (r_O, e, θ, q_x, q_y)` (8 + 2n): 14 + 4n states. The spin angle θ is cyclic (nothing
//! depends on it), so steady spin `Ω = (0, 0, Ω)` with everything else at rest is an
//! equilibrium of every other state.
//!
//! With [`SpinDrive::Speed`] the speed is prescribed instead: `Ω̇_z` is the input, the spin
//! row of eq. 14 is dropped and its known acceleration moved to the right-hand side (this is
//! eq. 15 with `H_S̄ = H_S,Ω_z Ω(t)`, the speed carried as a state).

use super::assembly::{add_rotation, add_station_force, Loads, MassMoments};
use super::body::{add, cross, dot, mul, mul_t, rotation, scale, Body, Frame};
use super::elastic::{ElasticBodies, ElasticWork};
use super::reduced::Partitioned;
use super::MultibodyError;
use crate::erom::{Direction, Erom};

/// How the spin is driven: the last input is a motor torque (N m) or the prescribed spin
/// acceleration (rad/s²).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpinDrive {
    Torque,
    Speed,
}

/// A force or sensor station: lateral direction at `z` (m above the bottom end).
#[derive(Clone, Debug)]
pub struct Station {
    pub z: f64,
    pub direction: Direction,
    /// `u_r(z)` of every retained mode.
    u: Vec<f64>,
}

/// The nonlinear multibody model of an EROM.
#[derive(Clone, Debug)]
pub struct MultibodyModel {
    bodies: Vec<Body>,
    body_names: Vec<String>,
    n: usize,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    cg_z: f64,
    length: f64,
    /// Lowest retained elastic frequency, rad/s (scale for zero roots).
    pub(crate) lowest_omega: f64,
    inputs: Vec<Station>,
    outputs: Vec<Station>,
    gravity: f64,
    drive: SpinDrive,
    /// The bodies' mass moments (`assembly`) and the elastic bodies across (`elastic`), fixed
    /// by the bodies.
    moments: MassMoments,
    elastic: ElasticBodies,
}

fn check(what: &str, v: f64) -> Result<f64, MultibodyError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(MultibodyError::NonFinite {
            what: what.to_string(),
            value: v,
        })
    }
}

/// The station at `z` along `direction`, its mode translations interpolated from the FE shapes.
fn station(
    erom: &Erom,
    &(z, direction): &(f64, Direction),
    length: f64,
) -> Result<Station, MultibodyError> {
    check("station z", z)?;
    let w = erom
        .mesh
        .translation_weights(z)
        .ok_or(MultibodyError::Outside { z, length })?;
    let u = erom
        .modes
        .iter()
        .map(|m| w.iter().map(|&(i, c)| c * m.shape[i]).sum())
        .collect();
    Ok(Station { z, direction, u })
}

/// The reference body A and the elements B_j with their names, checked finite and
/// axisymmetric.
fn bodies_of(erom: &Erom) -> Result<(Vec<Body>, Vec<String>), MultibodyError> {
    let a = &erom.reference;
    let mut bodies = vec![Body {
        mass: a.mass_kg,
        diametral: a.inertia_x_kg_m2,
        polar: a.inertia_z_kg_m2,
        ell: a.distance_m,
        u: Vec::new(),
        s: Vec::new(),
    }];
    let mut body_names = vec![a.name.clone()];
    for (j, el) in erom.elements.iter().enumerate() {
        bodies.push(Body {
            mass: el.mass_kg,
            diametral: el.inertia_x_kg_m2,
            polar: el.inertia_z_kg_m2,
            ell: el.distance_m,
            u: erom.modes.iter().map(|m| m.u[j]).collect(),
            s: erom.modes.iter().map(|m| m.s[j]).collect(),
        });
        body_names.push(el.name.clone());
    }
    for b in &bodies {
        for v in [b.mass, b.diametral, b.polar, b.ell]
            .iter()
            .chain(&b.u)
            .chain(&b.s)
        {
            check("EROM body parameter", *v)?;
        }
    }
    if erom
        .elements
        .iter()
        .any(|e| e.inertia_x_kg_m2 != e.inertia_y_kg_m2)
        || a.inertia_x_kg_m2 != a.inertia_y_kg_m2
    {
        return Err(MultibodyError::NotAxisymmetric);
    }
    Ok((bodies, body_names))
}

/// The modal springs `μ_r ω_r²` and dampers `2 ζ μ_r ω_r` of eq. 4.
fn modal_springs(erom: &Erom) -> Result<(Vec<f64>, Vec<f64>), MultibodyError> {
    let stiffness: Vec<f64> = erom
        .modes
        .iter()
        .map(|m| m.modal_mass_kg * m.omega_rad_s * m.omega_rad_s)
        .collect();
    let damping: Vec<f64> = erom
        .modes
        .iter()
        .map(|m| 2.0 * erom.damping_ratio * m.modal_mass_kg * m.omega_rad_s)
        .collect();
    for v in stiffness.iter().chain(&damping) {
        check("modal stiffness or damping", *v)?;
    }
    Ok((stiffness, damping))
}

impl MultibodyModel {
    /// The model of `erom` with lateral forces at `inputs` and displacement sensors at
    /// `outputs` (any z on the rotor), torque-driven, without gravity.
    pub fn new(
        erom: &Erom,
        inputs: &[(f64, Direction)],
        outputs: &[(f64, Direction)],
    ) -> Result<Self, MultibodyError> {
        let n = erom.n_modes();
        let length = erom.mesh.nodes.last().copied().unwrap_or(0.0);
        let inputs = inputs
            .iter()
            .map(|s| station(erom, s, length))
            .collect::<Result<Vec<_>, _>>()?;
        let outputs = outputs
            .iter()
            .map(|s| station(erom, s, length))
            .collect::<Result<Vec<_>, _>>()?;
        let (bodies, body_names) = bodies_of(erom)?;
        let (stiffness, damping) = modal_springs(erom)?;
        let lowest_omega = erom
            .modes
            .iter()
            .map(|m| m.omega_rad_s)
            .fold(f64::INFINITY, f64::min);
        let moments = MassMoments::new(&bodies, n);
        let elastic = ElasticBodies::new(&bodies[1..], n);
        Ok(Self {
            moments,
            elastic,
            bodies,
            body_names,
            n,
            stiffness,
            damping,
            cg_z: erom.target.cg_z_m,
            length,
            lowest_omega,
            inputs,
            outputs,
            gravity: 0.0,
            drive: SpinDrive::Torque,
        })
    }

    /// Gravity `g` (m/s²) along −z on every body.
    pub fn with_gravity(mut self, g: f64) -> Result<Self, MultibodyError> {
        self.gravity = check("gravity", g)?;
        Ok(self)
    }

    pub fn with_drive(mut self, drive: SpinDrive) -> Self {
        self.drive = drive;
        self
    }

    pub fn drive(&self) -> SpinDrive {
        self.drive
    }

    /// Retained elastic modes per plane.
    pub fn n_modes(&self) -> usize {
        self.n
    }

    /// `dim S = 6 + 2n`.
    pub fn n_velocities(&self) -> usize {
        6 + 2 * self.n
    }

    /// `dim X = dim S + dim Q = 14 + 4n`.
    pub fn n_states(&self) -> usize {
        14 + 4 * self.n
    }

    /// Lateral forces, then the axial force on A, then the spin drive.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len() + 2
    }

    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    pub fn inputs(&self) -> &[Station] {
        &self.inputs
    }

    pub fn outputs(&self) -> &[Station] {
        &self.outputs
    }

    /// Names of the bodies, A first.
    pub fn body_names(&self) -> &[String] {
        &self.body_names
    }

    /// Index in X of the first entry of `Q`.
    pub fn q_offset(&self) -> usize {
        self.n_velocities()
    }

    /// Names of the states X = (S, Q).
    pub fn state_names(&self) -> Vec<String> {
        let mut v: Vec<String> = ["V_x", "V_y", "V_z", "Omega_x", "Omega_y", "Omega_z"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        v.extend((1..=self.n).map(|r| format!("dq_x{r}")));
        v.extend((1..=self.n).map(|r| format!("dq_y{r}")));
        v.extend(
            ["r_x", "r_y", "r_z", "e_w", "e_x", "e_y", "e_z", "theta"]
                .iter()
                .map(|s| s.to_string()),
        );
        v.extend((1..=self.n).map(|r| format!("q_x{r}")));
        v.extend((1..=self.n).map(|r| format!("q_y{r}")));
        v
    }

    pub fn input_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.inputs.iter().map(|s| station_name("F", s)).collect();
        v.push("F_axial".into());
        v.push(match self.drive {
            SpinDrive::Torque => "T_motor".into(),
            SpinDrive::Speed => "dOmega_spin".into(),
        });
        v
    }

    pub fn output_names(&self) -> Vec<String> {
        self.outputs.iter().map(|s| station_name("d", s)).collect()
    }

    /// Steady spin at `omega_rad_s`: the rotor upright with O on the axis at `z = z_G`, all at
    /// rest but the spin; the input holds it (the axial force carries the weight).
    pub fn equilibrium(&self, omega_rad_s: f64) -> Result<(Vec<f64>, Vec<f64>), MultibodyError> {
        check("spin speed", omega_rad_s)?;
        let mut x = vec![0.0; self.n_states()];
        x[5] = omega_rad_s;
        let o = self.q_offset();
        x[o + 2] = self.cg_z;
        x[o + 3] = 1.0;
        let mut u = vec![0.0; self.n_inputs()];
        u[self.inputs.len()] = self.total_mass() * self.gravity;
        Ok((x, u))
    }

    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// `Σ P_j` over all bodies: the real polar inertia when the EROM holds.
    pub fn polar_inertia(&self) -> f64 {
        self.bodies.iter().map(|b| b.polar).sum()
    }

    #[inline(always)]
    fn frame<'a>(&self, x: &'a [f64]) -> Frame<'a> {
        let n = self.n;
        let o = self.q_offset();
        Frame {
            r_o: [x[o], x[o + 1], x[o + 2]],
            v_o: [x[0], x[1], x[2]],
            r_n: rotation(&x[o + 3..o + 7]),
            omega_n: [x[3], x[4], 0.0],
            spin: x[5],
            qx: &x[o + 8..o + 8 + n],
            qy: &x[o + 8 + n..o + 8 + 2 * n],
            dqx: &x[6..6 + n],
            dqy: &x[6 + n..6 + 2 * n],
        }
    }

    fn check_lengths(&self, x: &[f64], u: &[f64]) {
        assert_eq!(x.len(), self.n_states(), "state length");
        assert_eq!(u.len(), self.n_inputs(), "input length");
    }

    /// Evaluates the elastic bodies on packs of four (`true`) or two (`false`, the default) in
    /// [`Self::rhs_into`]: the same numbers bit for bit; four for code compiled with AVX2.
    pub fn set_wide_packs(&mut self, wide: bool) {
        self.elastic.wide = wide;
    }

    /// The work space of [`Self::rhs_into`] for this model.
    pub fn work(&self) -> MultibodyWork {
        MultibodyWork {
            parts: Partitioned::new(self.n, self.moments.mass()),
            elastic: self.elastic.work(),
        }
    }

    /// The generalised mass matrix `M^S` (row-major, eq. 16) and force `F^S` (eq. 17).
    pub fn generalized(&self, x: &[f64], u: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let ns = self.n_velocities();
        let (mut m, mut fs) = (vec![0.0; ns * ns], vec![0.0; ns]);
        self.check_lengths(x, u);
        let mut w = self.work();
        let f = self.frame(x);
        self.partitioned_into(&f, u, &mut w);
        w.parts.expand(&f.r_n, &mut m, &mut fs);
        (m, fs)
    }

    /// `M^S` and `F^S` in the partitioned form of `reduced` into `g` (no allocation), in
    /// closed form from the mass moments and each body's tilt (`assembly`).
    #[inline(always)]
    fn partitioned_into(&self, f: &Frame, u: &[f64], w: &mut MultibodyWork) {
        let n = self.n;
        let g = &mut w.parts;
        g.clear();
        let axial = u[self.inputs.len()];
        let torque = if self.drive == SpinDrive::Torque {
            u[self.inputs.len() + 1]
        } else {
            0.0
        };
        let loads = Loads {
            gravity_n: mul_t(&f.r_n, [0.0, 0.0, -self.gravity]),
            axial_n: mul_t(&f.r_n, [0.0, 0.0, axial]),
            ell_a: self.bodies[0].ell,
        };
        self.moments.add_translation(f, &loads, g);
        let a = &self.bodies[0];
        add_rotation(a, &a.tilt(f), [0.0, 0.0, torque], g);
        self.elastic.add_rotation(f, &mut w.elastic, g);
        for (k, s) in self.inputs.iter().enumerate() {
            if u[k] != 0.0 {
                let i = usize::from(s.direction == Direction::Y);
                add_station_force(&s.u, s.z - self.cg_z, i, u[k], f, g);
            }
        }
        for r in 0..n {
            g.f_r[3 + r] -= self.stiffness[r] * f.qx[r] + self.damping[r] * f.dqx[r];
            g.f_r[3 + n + r] -= self.stiffness[r] * f.qy[r] + self.damping[r] * f.dqy[r];
        }
    }

    /// The right-hand side of eq. 20, `dX/dt = f(X, U)`. NaN entries if `M^S` is singular.
    ///
    /// # Panics
    /// If `x` or `u` has the wrong length ([`Self::n_states`], [`Self::n_inputs`]).
    pub fn rhs(&self, x: &[f64], u: &[f64]) -> Vec<f64> {
        let mut dx = vec![0.0; self.n_states()];
        self.rhs_into(x, u, &mut dx, &mut self.work());
        dx
    }

    /// [`Self::rhs`] into `dx` with the work space `w` of [`Self::work`]: no allocation (the
    /// hot path of the time simulation).
    ///
    /// # Panics
    /// If `x`, `u` or `dx` has the wrong length.
    #[inline(always)]
    pub fn rhs_into(&self, x: &[f64], u: &[f64], dx: &mut [f64], w: &mut MultibodyWork) {
        assert_eq!(dx.len(), self.n_states(), "derivative length");
        self.check_lengths(x, u);
        let ns = self.n_velocities();
        let f = self.frame(x);
        self.partitioned_into(&f, u, w);
        let spin_acc = match self.drive {
            SpinDrive::Torque => None,
            SpinDrive::Speed => Some(u[self.inputs.len() + 1]),
        };
        w.parts.solve(&f.r_n, spin_acc, &mut dx[..ns]);
        let o = self.q_offset();
        dx[o..o + 3].copy_from_slice(&x[0..3]);
        let e = &x[o + 3..o + 7];
        let om = [x[3], x[4], 0.0];
        let v = [e[1], e[2], e[3]];
        let ev = add(scale(e[0], om), cross(v, om));
        dx[o + 3] = -0.5 * dot(v, om);
        for i in 0..3 {
            dx[o + 4 + i] = 0.5 * ev[i];
        }
        dx[o + 7] = x[5];
        dx[o + 8..].copy_from_slice(&x[6..ns]);
    }

    /// The sensor readings: inertial lateral displacement of the axis at each output station.
    pub fn output(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.outputs.len()];
        self.output_into(x, &mut y);
        y
    }

    /// [`Self::output`] into `y` (length [`Self::n_outputs`]), no allocation: the axis point
    /// `a = (u·q_x, u·q_y, ℓ)` of each station, read along its direction.
    #[inline(always)]
    pub fn output_into(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.n_states(), "state length");
        let (n, o) = (self.n, self.q_offset());
        let r_n = rotation(&x[o + 3..o + 7]);
        let (qx, qy) = (&x[o + 8..o + 8 + n], &x[o + 8 + n..o + 8 + 2 * n]);
        // The x and y stations of one z share their axis point (`u` is a function of z).
        let (mut a, mut at) = ([0.0; 3], f64::NAN);
        for (s, out) in self.outputs.iter().zip(y.iter_mut()) {
            if s.z != at {
                at = s.z;
                a = [0.0, 0.0, s.z - self.cg_z];
                for ((&ur, &px), &py) in s.u.iter().zip(qx).zip(qy) {
                    a[0] += ur * px;
                    a[1] += ur * py;
                }
            }
            // The inertial component of `r_O + R_N a` along the station's direction.
            let i = usize::from(s.direction == Direction::Y);
            *out = x[o + i] + dot(r_n[i], a);
        }
    }

    /// Kinetic energy `Σ ½ m V² + ½ ωᵀ J ω`, modal strain energy `½ Σ μ_r ω_r² (q_xr² + q_yr²)`
    /// and gravity potential `Σ m g p_z`.
    pub fn energy(&self, x: &[f64]) -> Energy {
        assert_eq!(x.len(), self.n_states(), "state length");
        let f = self.frame(x);
        let ns = self.n_velocities();
        let (mut kinetic, mut potential) = (0.0, 0.0);
        for b in &self.bodies {
            let st = b.state(&f, ns);
            kinetic += 0.5 * b.mass * dot(st.v, st.v) + 0.5 * dot(st.w, b.inertia_times(st.w));
            potential += b.mass * self.gravity * st.p[2];
        }
        let strain = (0..self.n)
            .map(|r| 0.5 * self.stiffness[r] * (f.qx[r].powi(2) + f.qy[r].powi(2)))
            .sum();
        Energy {
            kinetic,
            strain,
            gravity: potential,
        }
    }

    /// Linear momentum `Σ m V` and angular momentum about the inertial origin
    /// `Σ (m p × V + R_E J ω)`, inertial components.
    pub fn momentum(&self, x: &[f64]) -> ([f64; 3], [f64; 3]) {
        assert_eq!(x.len(), self.n_states(), "state length");
        let f = self.frame(x);
        let ns = self.n_velocities();
        let (mut lin, mut ang) = ([0.0; 3], [0.0; 3]);
        for b in &self.bodies {
            let st = b.state(&f, ns);
            lin = add(lin, scale(b.mass, st.v));
            ang = add(ang, scale(b.mass, cross(st.p, st.v)));
            ang = add(ang, mul(&st.r_e, b.inertia_times(st.w)));
        }
        (lin, ang)
    }

    /// Rotor length (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Centre of gravity above the bottom end (m).
    pub fn cg_z(&self) -> f64 {
        self.cg_z
    }
}

/// Work space of [`MultibodyModel::rhs_into`]: the partitioned `M^S`, `F^S` and the reduced
/// solve's buffers (`reduced`).
#[derive(Clone, Debug)]
pub struct MultibodyWork {
    parts: Partitioned,
    /// The elastic bodies' rotational terms of one evaluation (`elastic`).
    elastic: ElasticWork,
}

/// Energy of a state, J.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    pub strain: f64,
    pub gravity: f64,
}

impl Energy {
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.gravity
    }
}

fn station_name(prefix: &str, s: &Station) -> String {
    let d = match s.direction {
        Direction::X => "x",
        Direction::Y => "y",
    };
    format!("{prefix}_{d}@{}", s.z)
}

#[cfg(test)]
mod reference;
