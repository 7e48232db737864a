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
//! ([`crate::plant::OperatingPoint`]), as in the EROM plant: a horizontal rotor's loaded y axes
//! have a larger `k_s` than its x axes, so every matrix below is one plane's, with that plane's
//! `K_i`, `K_s`.
//!
//! *The modes left out* carry their static flexibility between the stations, the residual
//! flexibility `R` ([`ResidualFlexibility`]: `R_ab = Σ_{r > m} φ_r(a) φ_r(b) / ω_r²`, the
//! same for every speed), as a quasi-static deflection that adds no state: per plane, with
//! `x_a` the AMBs' and `y` the sensors' deflections and `f` the AMBs' forces,
//!
//! ```text
//! x_a = T_a q + R_aa f,   y = T_s q + R_sa f,   f = K_i i + K_s x_a + f_in
//! ⇒ f = F (K_s T_a q + K_i i + f_in),   F = (I − K_s R_aa)⁻¹,
//!   q̈ + … + K q = T_aᵀ F (K_s T_a q + K_i i + f_in),
//!   y = (T_s + R_sa F K_s T_a) q + R_sa F (K_i i + f_in)
//! ```
//!
//! (`K_i`, `K_s` the AMBs' current gains and negative stiffnesses; `T_aᵀ F K_s T_a` is
//! symmetric). The plant has then a feed-through `D = R_sa F [K_i, I]` from the currents and
//! forces to the sensors: the loop sees the rotor's whole static compliance between the
//! stations, and truncation leaves the left-out modes' dynamic part only (`O(ω² / ω_{m+1}²)` of
//! `R`). A loop is closed through it without an algebraic loop: behind an amplifier or sensor
//! lag the feed-through lands on the lag's state; with an ideal chain a sampled reading sees
//! the force held over the sample before, and the analog loop solves `(I + D_k D) u = …`
//! (`design/whole_rotor.rs`). The quasi-static model needs
//! the left-out modes statically stable against the AMBs' negative stiffness in each plane
//! (`λ_max(K_s R_aa) < 1` with that plane's `K_s`), else the plant is refused with
//! [`ModalError::ResidualUnstable`]. Kept to all its modes this is
//! the FE rotor itself (without the modal damping, exactly; `R = 0`); truncated, it is converged
//! when adding modes no longer moves the closed-loop poles below a given frequency
//! (`design/whole_rotor.rs`).
//!
//! Written here rather than reusing `plant::rotor_plant`: that builder takes the EROM's own
//! kinematics (a reference body and rigid elements), where this model has none.

use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::linalg::dense::solve_nonsingular;
use crate::modal::{ModalError, PlaneModes, ResidualFlexibility};
use crate::plant::PlantError;
use crate::statespace::{StateSpace, StateSpaceError};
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
    /// The left-out modes' static flexibility at the rotor's AMB stations.
    residual: ResidualFlexibility,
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
        let stations: Vec<f64> = model.ambs.iter().map(|(_, a)| a.z).collect();
        let residual = modes.residual_flexibility(model, &stations)?;
        Ok(Self {
            omega: modes.omega.clone(),
            rigid: modes.rigid,
            gyro: project(&model.gp, phi),
            damping,
            shapes: modes.shapes.clone(),
            residual,
            mesh: model.mesh.clone(),
            mass: model.mass_properties(),
        })
    }

    /// `R_ab` between the stations `z` (rows) and the residual's own stations (columns).
    fn station_residual(&self, z: &[f64]) -> Mat<f64> {
        let rows: Vec<Vec<f64>> = z
            .iter()
            .map(|&z| self.residual.at(&self.mesh, z).unwrap_or_default())
            .collect();
        let cols = self.residual.stations.len();
        Mat::from_fn(z.len(), cols, |a, b| rows[a].get(b).copied().unwrap_or(0.0))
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

    /// `R_aa` and `R_sa` between the AMB and sensor stations of `spec` (columns: its AMBs).
    fn station_residuals(&self, spec: &RotorSpec) -> Result<(Mat<f64>, Mat<f64>), PlantError> {
        let na = spec.ambs.len();
        let col: Vec<usize> = (spec.ambs.iter())
            .map(|a| {
                let at = self.residual.stations.iter().position(|&z| z == a.z);
                at.ok_or(PlantError::Station(a.z))
            })
            .collect::<Result<_, _>>()?;
        let r_of = |z: &[f64]| {
            let r = self.station_residual(z);
            Mat::from_fn(z.len(), na, |i, b| r[(i, col[b])])
        };
        let r_aa = r_of(&spec.ambs.iter().map(|a| a.z).collect::<Vec<_>>());
        let r_sa = r_of(&spec.sensors.iter().map(|s| s.z).collect::<Vec<_>>());
        Ok((r_aa, r_sa))
    }

    /// Plane `plane` (0: x, 1: y) of the stations of `spec` with the residual flexibility
    /// condensed (module doc), each AMB axis at its operating point `op`; refused
    /// ([`ModalError::ResidualUnstable`]) when the left-out modes are statically unstable against
    /// that plane's `K_s`.
    fn condensed(
        &self,
        spec: &RotorSpec,
        op: &crate::plant::OperatingPoint,
        plane: usize,
    ) -> Result<Condensed, PlantError> {
        let rows = |z: f64| self.row(z).ok_or(PlantError::Station(z));
        let amb_rows: Vec<Vec<f64>> = (spec.ambs.iter())
            .map(|a| rows(a.z))
            .collect::<Result<_, _>>()?;
        let sensor_rows: Vec<Vec<f64>> = (spec.sensors.iter())
            .map(|s| rows(s.z))
            .collect::<Result<_, _>>()?;
        let (na, ns) = (spec.ambs.len(), spec.sensors.len());
        let axis = |k: usize| op.axes[2 * k + plane];
        let ks: Vec<f64> = (0..na).map(|k| axis(k).negative_stiffness).collect();
        let current_gain = (0..na).map(|k| axis(k).current_gain).collect();
        if self.residual.is_empty() {
            return Ok(Condensed {
                force: amb_rows.clone(),
                amb_rows,
                sensor_rows,
                feed: vec![vec![0.0; na]; ns],
                current_gain,
                negative_stiffness: ks,
            });
        }
        let (r_aa, r_sa) = self.station_residuals(spec)?;
        let ratio = residual_stiffness_ratio(&r_aa, &ks);
        if ratio >= 1.0 {
            let kept = self.len();
            return Err(ModalError::ResidualUnstable { kept, ratio }.into());
        }
        let lhs = Mat::from_fn(na, na, |a, b| {
            f64::from(u8::from(a == b)) - ks[a] * r_aa[(a, b)]
        });
        let f =
            solve_nonsingular(lhs.as_ref(), Mat::<f64>::identity(na, na).as_ref())
                .ok_or(StateSpaceError::Singular(
                "I − K_s R (the AMBs' negative stiffness against the static flexibility of the \
                 modes left out)",
            ))?;
        let m = self.len();
        let force: Vec<Vec<f64>> = (0..na)
            .map(|b| {
                (0..m)
                    .map(|i| (0..na).map(|a| amb_rows[a][i] * f[(a, b)]).sum())
                    .collect()
            })
            .collect();
        let feed = &r_sa * &f;
        let sensor_rows = (0..ns)
            .map(|s| {
                (0..m)
                    .map(|i| {
                        let res: f64 = (0..na).map(|b| feed[(s, b)] * ks[b] * amb_rows[b][i]).sum();
                        sensor_rows[s][i] + res
                    })
                    .collect()
            })
            .collect();
        let feed = (0..ns)
            .map(|s| (0..na).map(|b| feed[(s, b)]).collect())
            .collect();
        Ok(Condensed {
            amb_rows,
            force,
            sensor_rows,
            feed,
            current_gain,
            negative_stiffness: ks,
        })
    }

    /// The plane modes' own part of the plant matrix at spin `omega_rad_s`: `(q, q̇)` with
    /// stiffness, damping and gyroscopic coupling (module doc), AMBs not yet added.
    fn modal_dynamics(&self, omega_rad_s: f64) -> Mat<f64> {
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
        a
    }

    /// The AMB plant at spin `omega_rad_s`: inputs `i_<AMB>_<d>` then `f_<AMB>_<d>`, outputs
    /// `<sensor>_<d>`, as [`crate::plant::rotor_plant`] names them; states `(q, q̇)`; the
    /// residual flexibility condensed into it (module doc).
    pub fn plant(&self, spec: &RotorSpec, omega_rad_s: f64) -> Result<StateSpace, PlantError> {
        if spec.ambs.is_empty() {
            return Err(PlantError::Missing("[[amb]]"));
        }
        if spec.sensors.is_empty() {
            return Err(PlantError::Missing("[[sensor]]"));
        }
        let m = self.len();
        let n = 2 * m;
        let mut a = self.modal_dynamics(omega_rad_s);
        let op = crate::plant::OperatingPoint::of(spec, &self.mass);
        let st = [self.condensed(spec, &op, 0)?, self.condensed(spec, &op, 1)?];
        let na = 2 * spec.ambs.len();
        let ns = 2 * spec.sensors.len();
        let mut b = Mat::<f64>::zeros(2 * n, 2 * na);
        let mut d = Mat::<f64>::zeros(ns, 2 * na);
        let mut inputs = Vec::new();
        let mut forces = Vec::new();
        for (k, amb) in spec.ambs.iter().enumerate() {
            for (p, plane) in ["x", "y"].iter().enumerate() {
                let st = &st[p];
                let (t, h) = (&st.amb_rows[k], &st.force[k]);
                let (ki, ks) = (st.current_gain[k], st.negative_stiffness[k]);
                let col = 2 * k + p;
                for i in 0..m {
                    let g = ks * h[i];
                    for j in 0..m {
                        a[(n + p * m + i, p * m + j)] += g * t[j];
                    }
                    b[(n + p * m + i, col)] = ki * h[i];
                    b[(n + p * m + i, na + col)] = h[i];
                }
                for s in 0..spec.sensors.len() {
                    d[(2 * s + p, col)] = ki * st.feed[s][k];
                    d[(2 * s + p, na + col)] = st.feed[s][k];
                }
                inputs.push(format!("i_{}_{plane}", amb.name));
                forces.push(format!("f_{}_{plane}", amb.name));
            }
        }
        inputs.extend(forces);
        let mut c = Mat::<f64>::zeros(ns, 2 * n);
        let mut outputs = Vec::new();
        for (k, s) in spec.sensors.iter().enumerate() {
            for (p, plane) in ["x", "y"].iter().enumerate() {
                for i in 0..m {
                    c[(2 * k + p, p * m + i)] = st[p].sensor_rows[k][i];
                }
                outputs.push(format!("{}_{plane}", s.name));
            }
        }
        let mut states: Vec<String> = ["x", "y"]
            .iter()
            .flat_map(|p| (0..m).map(move |r| Self::state_name(p, r)))
            .collect();
        states.extend(states.clone().iter().map(|s| format!("d{s}")));
        Ok(StateSpace::new(a, b, c, d, None)?
            .with_state_names(&states)?
            .with_input_names(&inputs)?
            .with_output_names(&outputs)?)
    }
}

/// One plane's AMB and sensor stations with the residual flexibility condensed (module doc):
/// per AMB `b` its row `T_b` and the modal column of its force `h_b = Σ_a T_aᵀ F_ab`; per
/// sensor `s` its row `T_s + Σ_b (R_sa F)_sb k_s,b T_b` and its force feed-through `(R_sa F)_sb`.
/// Without residual `h_b = T_b`, the sensor rows are `T_s` and the feed-through is zero. Per AMB
/// the plane's `k_i` and `k_s` at the operating point.
struct Condensed {
    amb_rows: Vec<Vec<f64>>,
    force: Vec<Vec<f64>>,
    sensor_rows: Vec<Vec<f64>>,
    feed: Vec<Vec<f64>>,
    current_gain: Vec<f64>,
    negative_stiffness: Vec<f64>,
}

/// `λ_max(K_s R_aa)` for the residual `r_aa` between the AMB stations and their negative
/// stiffnesses `ks` (module doc; the eigenvalues of `R^½ K_s R^½`, `R` symmetric and positive
/// semi-definite): below 1 when the left-out modes stand statically against the AMBs.
fn residual_stiffness_ratio(r_aa: &Mat<f64>, ks: &[f64]) -> f64 {
    if ks.is_empty() {
        return 0.0;
    }
    let (lam, v) = crate::linalg::jacobi::checked_symmetric_eigen(r_aa);
    let n = lam.len();
    let half = Mat::from_fn(n, n, |i, j| {
        (0..n)
            .map(|k| v[(i, k)] * lam[k].max(0.0).sqrt() * v[(j, k)])
            .sum::<f64>()
    });
    let s = Mat::from_fn(n, n, |i, j| {
        (0..n)
            .map(|k| half[(i, k)] * ks[k] * half[(k, j)])
            .sum::<f64>()
    });
    let (mu, _) = crate::linalg::jacobi::checked_symmetric_eigen(&s);
    mu.iter().copied().fold(0.0, f64::max)
}
