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
//! axis adds `f = k_i i + k_s x` at its station, as in the EROM plant. Kept to all its modes this
//! is the FE rotor itself (without the modal damping, exactly); truncated, it is converged when
//! adding modes no longer moves the closed-loop poles below a given frequency
//! (`design/whole_rotor.rs`).
//!
//! *The static correction of the truncated modes.* A truncated rotor is too stiff at the AMBs:
//! it misses the static flexibility `F_o = Σ_omitted φ_r φ_rᵀ / ω_r²` of the modes it leaves out,
//! which the AMB forces (collocated, high loop gain) feel at every frequency below those modes.
//! The kept shapes are augmented by the *residual vectors* `x_j = F_o b_j` of a unit force
//! `b_j` at each AMB (modal truncation augmentation: the static response to the AMB loads that
//! the kept modes do not carry), `M_p`-orthonormalised and diagonalised by Rayleigh–Ritz
//! (`ψᵀ K ψ = Ω_ψ²`). With them the model's static compliance between any two stations, for
//! loads at the AMBs, is the FE rotor's exactly (`G(0) = Σ_kept + (G_static − Σ_kept static)`),
//! and its kept modes are unchanged (`ψ` is `M_p`- and `K`-orthogonal to them). The residual
//! coordinates carry the modal damping ratio and the gyroscopic and support couplings as the
//! modes do; they are states `res_<plane><j>` of the plant, not plane modes: [`ModalRotor::len`]
//! and [`ModalRotor::omega`] count the kept modes only. `F_o b` is found without the omitted
//! modes: `X = Q (K + σ M)⁻¹ Q̃ b` (`Q = I − Φ Φᵀ M` removes the kept modes, `Q̃ = Qᵀ` their
//! forces) has `1/(ω_r² + σ)` on each omitted mode, and `F_o = Σ_j σʲ X (M X)ʲ` (a geometric
//! series of ratio `σ / (ω_r² + σ)`, with `σ` far below the omitted modes) restores `1/ω_r²`.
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
    /// Angular frequencies of the residual coordinates (module doc), rad/s.
    residual_omega: Vec<f64>,
    /// `Φᵀ G_p Φ` per unit speed over the kept shapes then the residual ones.
    gyro: Mat<f64>,
    /// `D` of one plane, over the kept shapes then the residual ones.
    damping: Mat<f64>,
    /// The kept shapes, then the residual ones.
    shapes: Mat<f64>,
    mesh: crate::fe::Mesh,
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
        let (psi, residual_omega) = residual_shapes(model, &modes);
        let kept = modes.len();
        let phi = Mat::from_fn(modes.shapes.nrows(), kept + psi.ncols(), |i, j| {
            if j < kept {
                modes.shapes[(i, j)]
            } else {
                psi[(i, j - kept)]
            }
        });
        let all_omega: Vec<f64> = modes.omega.iter().chain(&residual_omega).copied().collect();
        let m = phi.ncols();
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
            damping[(r, r)] += 2.0 * damping_ratio * all_omega[r];
        }
        Ok(Self {
            omega: modes.omega.clone(),
            rigid: modes.rigid,
            residual_omega,
            gyro: project(&model.gp, &phi),
            damping,
            shapes: phi,
            mesh: model.mesh.clone(),
        })
    }

    /// The number of residual coordinates (module doc): one per AMB station whose residual
    /// vector is independent, none when every mode is kept.
    pub fn residual_len(&self) -> usize {
        self.residual_omega.len()
    }

    /// The number of plane modes kept.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// The static compliance of the elastic shapes kept (modes and residual vectors) between
    /// stations `z_a` and `z_b`, m/N: `Σ φ(z_a) φ(z_b) / ω²` over the non-rigid columns (the
    /// rigid modes, free, have none). With every mode kept it is the FE rotor's elastic
    /// compliance; the residual vectors make a truncated model's equal to it for loads at the
    /// AMBs (module doc). None outside the rotor.
    pub fn elastic_compliance(&self, z_a: f64, z_b: f64) -> Option<f64> {
        self.compliance_over(z_a, z_b, self.shapes.ncols())
    }

    /// The same over the kept modes alone, without the residual vectors: what the truncated
    /// modal sum gives.
    pub fn kept_compliance(&self, z_a: f64, z_b: f64) -> Option<f64> {
        self.compliance_over(z_a, z_b, self.len())
    }

    fn compliance_over(&self, z_a: f64, z_b: f64, columns: usize) -> Option<f64> {
        let (a, b) = (self.row(z_a)?, self.row(z_b)?);
        let w = self.omega.iter().chain(&self.residual_omega);
        Some(
            a.iter()
                .zip(&b)
                .zip(w)
                .take(columns)
                .skip(self.rigid)
                .map(|((p, q), w)| p * q / (w * w))
                .sum(),
        )
    }

    /// The highest plane mode kept, Hz.
    pub fn top_hz(&self) -> f64 {
        self.omega.last().copied().unwrap_or(0.0) / (2.0 * std::f64::consts::PI)
    }

    /// The plane row `φ_r(z)` of the translation at `z` (None outside the rotor).
    fn row(&self, z: f64) -> Option<Vec<f64>> {
        let w = self.mesh.translation_weights(z)?;
        Some(
            (0..self.shapes.ncols())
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
        let m = self.shapes.ncols();
        let n = 2 * m;
        let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            let r = i % m;
            let w = self.omega.get(r).unwrap_or_else(|| &self.residual_omega[r - self.len()]);
            a[(n + i, i)] = -w * w;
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
        let mut b = Mat::<f64>::zeros(2 * n, 2 * na);
        let mut inputs = Vec::new();
        let mut forces = Vec::new();
        for (k, amb) in spec.ambs.iter().enumerate() {
            let t = self.row(amb.z).ok_or(PlantError::Station(amb.z))?;
            for (p, plane) in ["x", "y"].iter().enumerate() {
                let col = 2 * k + p;
                for i in 0..m {
                    for j in 0..m {
                        a[(n + p * m + i, p * m + j)] += amb.negative_stiffness * t[i] * t[j];
                    }
                    b[(n + p * m + i, col)] = amb.current_gain * t[i];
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
        let kept = self.len();
        let mut states: Vec<String> = ["x", "y"]
            .iter()
            .flat_map(|p| {
                (0..m).map(move |r| match r.checked_sub(kept) {
                    None => Self::state_name(p, r),
                    Some(j) => format!("res_{p}{}", j + 1),
                })
            })
            .collect();
        states.extend(states.clone().iter().map(|s| format!("d{s}")));
        let d = Mat::zeros(ns, 2 * na);
        Ok(StateSpace::new(a, b, c, d, None)?
            .with_state_names(&states)?
            .with_input_names(&inputs)?
            .with_output_names(&outputs)?)
    }
}

/// The residual vectors of the AMB loads that the kept `modes` leave out, `M_p`-orthonormal and
/// diagonal in the stiffness, with their angular frequencies (module doc); none when every mode
/// is kept or the omitted modes carry no compliance at the AMBs.
fn residual_shapes(model: &FeModel, modes: &PlaneModes) -> (Mat<f64>, Vec<f64>) {
    let n = modes.shapes.nrows();
    let none = (Mat::zeros(n, 0), Vec::new());
    let loads: Vec<Vec<(usize, f64)>> = model
        .ambs
        .iter()
        .filter_map(|(_, a)| model.mesh.translation_weights(a.z))
        .collect();
    if modes.len() >= n || loads.is_empty() {
        return none;
    }
    let (phi, mass, k) = (&modes.shapes, &model.mp, model.plane_stiffness());
    let b = Mat::from_fn(n, loads.len(), |i, j| {
        loads[j].iter().filter(|l| l.0 == i).map(|l| l.1).sum::<f64>()
    });
    let top = modes.omega.last().copied().unwrap_or(0.0);
    let sigma = if top > 0.0 { (1e-2 * top).powi(2) } else { 1.0 };
    let shifted = k.ldlt_shifted(-sigma, Some(mass));
    let remove_kept = |x: &mut Mat<f64>| {
        let c = phi.transpose() * mass.mul(x);
        *x -= phi * &c;
    };
    let mut forces = &b - mass.mul(&(phi * (phi.transpose() * &b)));
    shifted.solve_in_place(&mut forces);
    remove_kept(&mut forces);
    let (mut flex, mut term) = (forces.clone(), forces);
    for _ in 0..60 {
        let mut next = mass.mul(&term) * sigma;
        shifted.solve_in_place(&mut next);
        remove_kept(&mut next);
        term = next;
        flex += &term;
        if term.norm_l2() <= 1e-15 * flex.norm_l2() {
            break;
        }
    }
    // The share of the AMBs' elastic compliance the omitted modes carry; below round-off of
    // the kept part there is nothing left to correct.
    let residual: f64 = (0..b.ncols()).map(|j| b.col(j).transpose() * flex.col(j)).sum();
    let kept: f64 = (modes.rigid..modes.len())
        .map(|r| {
            let w2 = modes.omega[r] * modes.omega[r];
            (0..b.ncols()).map(|j| (b.col(j).transpose() * phi.col(r)).powi(2) / w2).sum::<f64>()
        })
        .sum();
    if residual.is_nan() || residual <= 1e-12 * kept {
        return none;
    }
    let gram = flex.transpose() * mass.mul(&flex);
    let (s, u) = crate::linalg::jacobi::symmetric_eigen(&gram);
    let smax = s.iter().copied().fold(0.0, f64::max);
    let keep: Vec<usize> = (0..s.len()).filter(|&i| s[i] > 1e-14 * smax).collect();
    let basis = Mat::from_fn(keep.len(), s.len(), |i, j| u[(j, keep[i])] / s[keep[i]].sqrt());
    let v = &flex * basis.transpose();
    let (lam, w) = crate::linalg::jacobi::symmetric_eigen(&(v.transpose() * k.mul(&v)));
    (&v * &w, lam.iter().map(|l| l.max(0.0).sqrt()).collect())
}
