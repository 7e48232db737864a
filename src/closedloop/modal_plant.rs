//! The whole flexible rotor as an AMB plant: the FE rotor reduced to its lowest non-rotating
//! plane modes (rigid and elastic, as many as asked), with the same AMB and sensor stations and
//! the same signal names as [`crate::plant::rotor_plant`], so that the loops designed on the
//! EROM close around it unchanged.
//!
//! With `Φ` the `M_p`-orthonormal plane shapes of the shaft and its isotropic supports
//! ([`PlaneModes`], `Φᵀ M_p Φ = I`, `Φᵀ (K_p + K_s) Φ = Ω_r²`) and `q = (η_x, η_y)` the modal
//! coordinates of both planes, the rotor is
//!
//! ```text
//! q̈ + (D + Ω G) q̇ + K q = Tᵀ f,   K = diag(Ω_r², Ω_r²),
//! G = [0, Φᵀ G_p Φ; −Φᵀ G_p Φ, 0]       (the FE convention: +Ω G_p ẏ in the x rows),
//! D = diag(2 ζ ω_r) + Φᵀ C_s Φ          (ζ the file's modal damping on every elastic mode,
//!                                        C_s the isotropic part of the supports' damping),
//! ```
//!
//! `T` the rows `φ_r(z)` of the translation at a station (cubic Hermite between nodes). Each AMB
//! axis adds `f = k_i i + k_s x` at its station with the `k_i`, `k_s` of its operating point
//! ([`crate::plant::OperatingPoint`]), as in the EROM plant. Kept to all its modes this
//! is the FE rotor itself (without the modal damping, exactly); truncated, it is converged when
//! adding modes no longer moves the closed-loop poles below a given frequency
//! (`design/whole_rotor.rs`).
//!
//! Written here rather than reusing `plant::rotor_plant`: that builder takes the EROM's own
//! kinematics (a reference body and rigid elements), where this model has none.

use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::modal::{ModalError, PlaneModes};
use crate::plant::PlantError;
use crate::statespace::StateSpace;
use faer::Mat;

/// The FE rotor in its lowest plane modes (module doc).
#[derive(Clone, Debug)]
pub struct ModalRotor {
    /// Angular frequencies of the plane modes, rad/s (0 for the rigid ones), lowest first.
    pub omega: Vec<f64>,
    /// The number of rigid plane modes (2 for a free rotor).
    pub rigid: usize,
    /// `Φᵀ G_p Φ` per unit speed, modes × modes.
    gyro: Mat<f64>,
    /// `D` of one plane, modes × modes.
    damping: Mat<f64>,
    shapes: Mat<f64>,
    mesh: crate::fe::Mesh,
    /// The FE rotor's mass properties: its weight sets the AMBs' operating point.
    mass: crate::fe::MassProperties,
}

/// `Φᵀ B Φ` for a banded symmetric plane matrix `B`.
fn project(b: &crate::linalg::band::SymBand, phi: &Mat<f64>) -> Mat<f64> {
    let bp = b.mul(phi);
    phi.transpose() * &bp
}

impl ModalRotor {
    /// The `count` lowest plane modes of `model` (rigid included), modal damping ratio
    /// `damping_ratio` on the elastic ones.
    pub fn new(model: &FeModel, count: usize, damping_ratio: f64) -> Result<Self, ModalError> {
        let modes = PlaneModes::lowest(model, count)?;
        let phi = &modes.shapes;
        let m = modes.len();
        let mut damping = Mat::<f64>::zeros(m, m);
        for b in &model.bearings {
            let c = 0.5 * (b.bearing.c[0][0] + b.bearing.c[1][1]);
            let w = 2 * b.node;
            for i in 0..m {
                for j in 0..m {
                    damping[(i, j)] += c * phi[(w, i)] * phi[(w, j)];
                }
            }
        }
        for r in modes.rigid..m {
            damping[(r, r)] += 2.0 * damping_ratio * modes.omega[r];
        }
        Ok(Self {
            omega: modes.omega.clone(),
            rigid: modes.rigid,
            gyro: project(&model.gp, phi),
            damping,
            shapes: modes.shapes.clone(),
            mesh: model.mesh.clone(),
            mass: model.mass_properties(),
        })
    }

    /// The number of plane modes kept.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// The highest plane mode kept, Hz.
    pub fn top_hz(&self) -> f64 {
        self.omega.last().copied().unwrap_or(0.0) / (2.0 * std::f64::consts::PI)
    }

    /// The plane row `φ_r(z)` of the translation at `z` (None outside the rotor).
    fn row(&self, z: f64) -> Option<Vec<f64>> {
        let w = self.mesh.translation_weights(z)?;
        Some(
            (0..self.len())
                .map(|r| w.iter().map(|&(i, c)| c * self.shapes[(i, r)]).sum())
                .collect(),
        )
    }

    /// The name of the state of plane mode `r` (from 0) in plane `x` or `y`; `d` prefixed for
    /// its velocity.
    pub fn state_name(plane: &str, r: usize) -> String {
        format!("eta_{plane}{}", r + 1)
    }

    /// The AMB plant at spin `omega_rad_s`: inputs `i_<AMB>_<d>` then `f_<AMB>_<d>`, outputs
    /// `<sensor>_<d>`, as [`crate::plant::rotor_plant`] names them; states `(q, q̇)`.
    pub fn plant(&self, spec: &RotorSpec, omega_rad_s: f64) -> Result<StateSpace, PlantError> {
        if spec.ambs.is_empty() {
            return Err(PlantError::Missing("[[amb]]"));
        }
        if spec.sensors.is_empty() {
            return Err(PlantError::Missing("[[sensor]]"));
        }
        let m = self.len();
        let n = 2 * m;
        let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            let r = i % m;
            a[(n + i, i)] = -self.omega[r] * self.omega[r];
        }
        for i in 0..m {
            for j in 0..m {
                let (d, g) = (self.damping[(i, j)], omega_rad_s * self.gyro[(i, j)]);
                a[(n + i, n + j)] = -d;
                a[(n + m + i, n + m + j)] = -d;
                a[(n + i, n + m + j)] = -g;
                a[(n + m + i, n + j)] = g;
            }
        }
        let na = 2 * spec.ambs.len();
        let op = crate::plant::OperatingPoint::of(spec, &self.mass);
        let mut b = Mat::<f64>::zeros(2 * n, 2 * na);
        let mut inputs = Vec::new();
        let mut forces = Vec::new();
        for (k, amb) in spec.ambs.iter().enumerate() {
            let t = self.row(amb.z).ok_or(PlantError::Station(amb.z))?;
            for (p, plane) in ["x", "y"].iter().enumerate() {
                let col = 2 * k + p;
                for i in 0..m {
                    for j in 0..m {
                        a[(n + p * m + i, p * m + j)] +=
                            op.axes[col].negative_stiffness * t[i] * t[j];
                    }
                    b[(n + p * m + i, col)] = op.axes[col].current_gain * t[i];
                    b[(n + p * m + i, na + col)] = t[i];
                }
                inputs.push(format!("i_{}_{plane}", amb.name));
                forces.push(format!("f_{}_{plane}", amb.name));
            }
        }
        inputs.extend(forces);
        let ns = 2 * spec.sensors.len();
        let mut c = Mat::<f64>::zeros(ns, 2 * n);
        let mut outputs = Vec::new();
        for (k, s) in spec.sensors.iter().enumerate() {
            let t = self.row(s.z).ok_or(PlantError::Station(s.z))?;
            for (p, plane) in ["x", "y"].iter().enumerate() {
                for i in 0..m {
                    c[(2 * k + p, p * m + i)] = t[i];
                }
                outputs.push(format!("{}_{plane}", s.name));
            }
        }
        let mut states: Vec<String> = ["x", "y"]
            .iter()
            .flat_map(|p| (0..m).map(move |r| Self::state_name(p, r)))
            .collect();
        states.extend(states.clone().iter().map(|s| format!("d{s}")));
        let d = Mat::zeros(ns, 2 * na);
        Ok(StateSpace::new(a, b, c, d, None)?
            .with_state_names(&states)?
            .with_input_names(&inputs)?
            .with_output_names(&outputs)?)
    }
}
