//! Identification of the EROM (paper eq. 1-4, method.md §2).
//!
//! Per plane, unknowns `m_j` (mass) and `J_j` (diametral inertia) of every element, from the
//! constraints, for retained elastic modes `r, k` (shapes `u_r`, slopes `s_r` at the stations,
//! modal masses `μ_r`):
//!
//! ```text
//! kinetic energy     Σ_j m_j u_rj² + J_j s_rj²          = μ_r
//! orthogonality      Σ_j m_j u_rj u_kj + J_j s_rj s_kj  = 0        (r < k)
//! momentum           Σ_j m_j u_rj                       = 0
//! angular momentum   Σ_j m_j ℓ_j u_rj + J_j s_rj        = 0        (about the CG)
//! first moment       Σ_j m_j ℓ_j                        = 0        (A sits at the CG, Table 1)
//! ```
//!
//! and the polar inertias `P_j` from gyroscopic agreement with the FE modal gyroscopic matrix
//! `g = Φᵀ G_p Φ` (Φ: rigid tilt about the CG and the retained modes):
//! `Σ_j P_j s_rj s_kj = g_rk` (r ≤ k), `Σ_j P_j s_rj = g_r0`.
//!
//! With more unknowns than constraints (the paper: 9 elements, 2 modes) the solution is the
//! exact one of minimum norm in scaled unknowns `m_j / (M/N)`, `J_j / (J/N)`, `P_j / (P/N)`
//! (N elements): the smallest elements that satisfy the constraints, leaving most of the mass to
//! the reference body, as Table 1 does. With fewer, least squares on rows scaled to unit norm,
//! with the residual reported and a warning. Both by SVD (faer), which also detects a singular
//! set: a rank-deficient constraint matrix.
//!
//! Reference body (eq. 2-3): `M_A = M − Σ m_j`, `J_A = J − Σ (J_j + m_j ℓ_j²) − M_A ℓ_A²`,
//! `P_A = P − Σ P_j`, at `ℓ_A = −Σ m_j ℓ_j / M_A` (0 when the constraints hold).
//! Springs (eq. 4): `k = Φ⁺ᵀ diag(μ ω²) Φ⁺` with Φ the station displacements of the modes.

use super::stations::station_names;
use crate::fe::{FeModel, MassProperties};
use crate::input::RotorSpec;
use crate::modal::{ModalError, PlaneModes};
use faer::Mat;

/// Why the EROM could not be identified.
#[derive(Debug, thiserror::Error)]
pub enum EromError {
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error("the EROM needs the free-free modes; the free rotor has {0} rigid-body modes per plane instead of 2")]
    NotFree(usize),
    #[error("{requested} elastic modes per plane asked for, the FE model has {available}")]
    TooManyModes { requested: usize, available: usize },
    #[error("stations {0} m and {1} m coincide: every element needs its own station")]
    DuplicateStation(f64, f64),
    #[error("station z = {0} m is not on the rotor")]
    StationOutside(f64),
    #[error("the {what} constraints are singular (rank {rank} of {needed}, σ_min/σ_max = {ratio:.1e}): {hint}")]
    Singular {
        what: &'static str,
        rank: usize,
        needed: usize,
        ratio: f64,
        hint: String,
    },
    #[error("the EROM does not reproduce the FE model: mode {mode} is at {erom_hz:.2} Hz against the FE's {fe_hz:.2} Hz ({error:+.1} %; largest constraint residual {residual:.2e}); choose other [erom] stations, or set [erom] max_frequency_error above {limit} to go on with it")]
    NotReproduced {
        mode: usize,
        fe_hz: f64,
        erom_hz: f64,
        error: f64,
        limit: f64,
        residual: f64,
    },
    #[error("the EROM reference body has {what} = {value:.4e} {unit}, which is not physical: the elements take more than the rotor has; choose other [erom] stations")]
    NonPhysical {
        what: &'static str,
        value: f64,
        unit: &'static str,
    },
}

/// One rigid body (element or reference body).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RigidElement {
    pub name: String,
    /// Station above the bottom end, m.
    pub z: f64,
    /// Distance from the rotor's centre of gravity, `z − z_G`, m.
    pub distance: f64,
    pub mass: f64,
    /// Diametral inertias about the X and Y axes (equal), kg m².
    pub inertia_x: f64,
    pub inertia_y: f64,
    /// Polar inertia about the spin axis Z, kg m².
    pub inertia_z: f64,
}

/// A retained elastic mode, normalised to a largest translation of 1.
#[derive(Clone, Debug)]
pub struct EromMode {
    /// rad/s
    pub omega: f64,
    /// `φᵀ M_p φ`, kg.
    pub modal_mass: f64,
    /// Translations and slopes at the element stations.
    pub u: Vec<f64>,
    pub s: Vec<f64>,
    /// The FE plane shape (2 per node), for displacements at any z.
    pub shape: Vec<f64>,
}

/// The identified EROM.
#[derive(Clone, Debug)]
pub struct Erom {
    pub rotor: String,
    pub elements: Vec<RigidElement>,
    pub reference: RigidElement,
    pub modes: Vec<EromMode>,
    /// Mass properties of the FE rotor the model must reproduce.
    pub target: MassProperties,
    /// FE modal gyroscopic matrix per unit speed in `(β, q_1..q_n)`.
    pub gyroscopic_fe: Mat<f64>,
    /// Largest relative residual of all constraints.
    pub residual: f64,
    /// Per constraint: name and relative residual.
    pub residuals: Vec<(String, f64)>,
    pub warnings: Vec<String>,
    /// Physical spring matrix of eq. 4 between the stations, N/m.
    pub springs: Mat<f64>,
    pub damping_ratio: f64,
    /// The FE model's mesh, for displacements at any z.
    pub mesh: crate::fe::Mesh,
}

struct Solved {
    x: Vec<f64>,
    residuals: Vec<f64>,
    overdetermined: bool,
}

/// Solves `C x = d` exactly with minimum norm (underdetermined) or by least squares, by SVD.
fn solve(c: &Mat<f64>, d: &[f64], what: &'static str, hint: &str) -> Result<Solved, EromError> {
    let (rows, cols) = (c.nrows(), c.ncols());
    // Rows scaled to unit norm: relative residuals, well-balanced least squares.
    let norms: Vec<f64> = (0..rows)
        .map(|i| {
            (0..cols)
                .map(|j| c[(i, j)].powi(2))
                .sum::<f64>()
                .sqrt()
                .max(1e-300)
        })
        .collect();
    let cs = Mat::from_fn(rows, cols, |i, j| c[(i, j)] / norms[i]);
    let ds: Vec<f64> = d.iter().zip(&norms).map(|(v, n)| v / n).collect();
    let svd = cs.thin_svd().map_err(|_| EromError::Singular {
        what,
        rank: 0,
        needed: rows.min(cols),
        ratio: 0.0,
        hint: "the SVD did not converge".into(),
    })?;
    let sv = svd.S();
    let k = rows.min(cols);
    let smax = (0..k).map(|i| sv[i]).fold(0.0, f64::max);
    let rank = (0..k).filter(|&i| sv[i] > 1e-10 * smax).count();
    if rank < k {
        let smin = (0..k).map(|i| sv[i]).fold(f64::INFINITY, f64::min);
        return Err(EromError::Singular {
            what,
            rank,
            needed: k,
            ratio: smin / smax,
            hint: hint.to_string(),
        });
    }
    let (u, v) = (svd.U(), svd.V());
    let mut x = vec![0.0; cols];
    for i in 0..k {
        let coef = (0..rows).map(|r| u[(r, i)] * ds[r]).sum::<f64>() / sv[i];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += coef * v[(j, i)];
        }
    }
    let residuals = (0..rows)
        .map(|i| {
            let lhs: f64 = (0..cols).map(|j| c[(i, j)] * x[j]).sum();
            let scale: f64 = (0..cols)
                .map(|j| (c[(i, j)] * x[j]).abs())
                .sum::<f64>()
                .max(d[i].abs());
            if scale > 0.0 {
                (lhs - d[i]).abs() / scale
            } else {
                0.0
            }
        })
        .collect();
    Ok(Solved {
        x,
        residuals,
        overdetermined: rows > cols,
    })
}

impl Erom {
    /// Identifies the EROM of `model` from `spec.erom` (modes per plane, stations, names).
    pub fn identify(spec: &RotorSpec, model: &FeModel) -> Result<Self, EromError> {
        let n = spec.erom.modes;
        let z: Vec<f64> = spec
            .erom
            .stations
            .clone()
            .unwrap_or_else(|| super::default_stations(spec));
        let names = station_names(&z, spec.erom.names.as_deref());
        Self::identify_with(model, n, &z, &names, spec.erom.damping_ratio)
    }

    /// [`Erom::identify`], refused if it does not reproduce the FE frequencies at rest within
    /// `[erom] max_frequency_error` ([`Erom::check_frequencies`]): what a design builds on.
    pub fn identify_checked(spec: &RotorSpec, model: &FeModel) -> Result<Self, EromError> {
        let erom = Self::identify(spec, model)?;
        erom.check_frequencies(spec.erom.max_frequency_error)?;
        Ok(erom)
    }

    /// The natural frequencies at rest of the FE modes retained and of the linear EROM, Hz, mode
    /// by mode (x/y pairs counted once).
    pub fn frequencies_at_rest_hz(&self) -> Result<Vec<(f64, f64)>, EromError> {
        let ef: Vec<f64> = super::LinearErom::new(self)
            .frequencies(0.0)?
            .iter()
            .step_by(2)
            .map(|p| p.0)
            .collect();
        Ok(self
            .modes
            .iter()
            .zip(ef)
            .map(|(m, e)| (m.omega / (2.0 * std::f64::consts::PI), e))
            .collect())
    }

    /// Refuses an EROM whose frequency at rest differs from its FE mode by more than `limit`
    /// (relative).
    pub fn check_frequencies(&self, limit: f64) -> Result<(), EromError> {
        for (r, (fe, e)) in self.frequencies_at_rest_hz()?.into_iter().enumerate() {
            let error = e / fe - 1.0;
            if error.is_nan() || error.abs() > limit {
                return Err(EromError::NotReproduced {
                    mode: r + 1,
                    fe_hz: fe,
                    erom_hz: e,
                    error: 100.0 * error,
                    limit,
                    residual: self.residual,
                });
            }
        }
        Ok(())
    }

    /// Identifies the EROM with `n` elastic modes per plane and elements at `z` (each a node).
    pub fn identify_with(
        model: &FeModel,
        n: usize,
        z: &[f64],
        names: &[String],
        damping_ratio: f64,
    ) -> Result<Self, EromError> {
        let mut warnings = Vec::new();
        let mut free = model.clone();
        if !free.bearings.is_empty() {
            warnings.push("the supports of the rotor file are left out: the EROM is identified from the free-free modes".into());
            free.bearings.clear();
        }
        let pm = PlaneModes::lowest(&free, 2 + n)?;
        if pm.rigid != 2 {
            return Err(EromError::NotFree(pm.rigid));
        }
        if pm.len() < 2 + n {
            return Err(EromError::TooManyModes {
                requested: n,
                available: pm.len() - 2,
            });
        }
        let length = free.mesh.nodes.last().copied().unwrap_or(0.0);
        let mut sorted = z.to_vec();
        sorted.sort_by(f64::total_cmp);
        for w in sorted.windows(2) {
            if (w[1] - w[0]).abs() <= 1e-9 * length {
                return Err(EromError::DuplicateStation(w[0], w[1]));
            }
        }
        let nodes: Vec<usize> = z
            .iter()
            .map(|&zz| free.mesh.node_at(zz).ok_or(EromError::StationOutside(zz)))
            .collect::<Result<_, _>>()?;
        let target = free.mass_properties();
        let ell: Vec<f64> = z.iter().map(|v| v - target.cg_z).collect();
        let ne = z.len();

        let modes: Vec<EromMode> = (0..n)
            .map(|r| {
                let col = pm.shapes.col(2 + r);
                let (mut peak, mut sign) = (0.0f64, 1.0);
                for i in 0..free.n_nodes() {
                    if col[2 * i].abs() > peak {
                        peak = col[2 * i].abs();
                        sign = col[2 * i].signum();
                    }
                }
                let scale = sign / peak;
                let shape: Vec<f64> = col.iter().map(|v| v * scale).collect();
                EromMode {
                    omega: pm.omega[2 + r],
                    modal_mass: scale * scale, // Φᵀ M Φ = 1 before scaling
                    u: nodes.iter().map(|&i| shape[2 * i]).collect(),
                    s: nodes.iter().map(|&i| shape[2 * i + 1]).collect(),
                    shape,
                }
            })
            .collect();

        for (r, m) in modes.iter().enumerate() {
            let reach = m.u.iter().chain(&m.s).fold(0.0f64, |a, v| a.max(v.abs()));
            if reach < 1e-9 {
                return Err(EromError::Singular {
                    what: "mass and inertia",
                    rank: 0,
                    needed: 1,
                    ratio: 0.0,
                    hint: format!("every station sits on a node of mode {} (no displacement, no slope): it cannot be represented", r + 1),
                });
            }
            if m.u.iter().fold(0.0f64, |a, v| a.max(v.abs())) < 1e-9 {
                return Err(EromError::Singular {
                    what: "mass and inertia",
                    rank: 0,
                    needed: 1,
                    ratio: 0.0,
                    hint: format!("every station sits on a translation node of mode {}: its momentum constraint is empty", r + 1),
                });
            }
        }
        // (m, J) system.
        let mut rows: Vec<(String, Vec<f64>, f64)> = Vec::new();
        let mref = target.mass / ne as f64;
        let jref = target.diametral_inertia / ne as f64;
        let row = |f: &dyn Fn(usize) -> (f64, f64)| -> Vec<f64> {
            let mut v = vec![0.0; 2 * ne];
            for j in 0..ne {
                let (a, b) = f(j);
                v[j] = a * mref;
                v[ne + j] = b * jref;
            }
            v
        };
        for (r, m) in modes.iter().enumerate() {
            rows.push((
                format!("kinetic energy of mode {}", r + 1),
                row(&|j| (m.u[j].powi(2), m.s[j].powi(2))),
                m.modal_mass,
            ));
        }
        for r in 0..n {
            for k in r + 1..n {
                let (a, b) = (&modes[r], &modes[k]);
                rows.push((
                    format!("orthogonality of modes {} and {}", r + 1, k + 1),
                    row(&|j| (a.u[j] * b.u[j], a.s[j] * b.s[j])),
                    0.0,
                ));
            }
        }
        for (r, m) in modes.iter().enumerate() {
            rows.push((
                format!("momentum of mode {}", r + 1),
                row(&|j| (m.u[j], 0.0)),
                0.0,
            ));
            rows.push((
                format!("angular momentum of mode {}", r + 1),
                row(&|j| (ell[j] * m.u[j], m.s[j])),
                0.0,
            ));
        }
        rows.push((
            "first moment about the CG".into(),
            row(&|j| (ell[j], 0.0)),
            0.0,
        ));
        let cmat = Mat::from_fn(rows.len(), 2 * ne, |i, j| rows[i].1[j]);
        let d: Vec<f64> = rows.iter().map(|r| r.2).collect();
        let hint = "stations may sit on nodes of a retained mode (zero displacement and slope), or be too few to tell the modes apart";
        let mj = solve(&cmat, &d, "mass and inertia", hint)?;
        if mj.overdetermined {
            warnings.push(format!(
                "{} stations give {} unknowns for {} constraints: least-squares solution, constraints not met exactly",
                ne,
                2 * ne,
                rows.len()
            ));
        }
        let masses: Vec<f64> = (0..ne).map(|j| mj.x[j] * mref).collect();
        let inertias: Vec<f64> = (0..ne).map(|j| mj.x[ne + j] * jref).collect();

        // Polar inertias from gyroscopic agreement.
        let mut tilt = vec![0.0; 2 * free.n_nodes()];
        for i in 0..free.n_nodes() {
            tilt[2 * i] = free.mesh.nodes[i] - target.cg_z;
            tilt[2 * i + 1] = 1.0;
        }
        let mut basis: Vec<&[f64]> = vec![&tilt];
        basis.extend(modes.iter().map(|m| m.shape.as_slice()));
        let gyroscopic_fe = Mat::from_fn(n + 1, n + 1, |a, b| {
            let (u, v) = (basis[a], basis[b]);
            u.iter()
                .enumerate()
                .map(|(p, up)| {
                    up * v
                        .iter()
                        .enumerate()
                        .map(|(q, vq)| free.gp[(p, q)] * vq)
                        .sum::<f64>()
                })
                .sum()
        });
        // The polar inertia the FE model's gyroscopic matrix holds (the rigid tilt's
        // `tᵀ G t`): the mass polar inertia for a gyroscopic model, less (or none) without.
        let polar_total = if free.options.gyroscopic {
            target.polar_inertia
        } else {
            gyroscopic_fe[(0, 0)]
        };
        let pref = (polar_total / ne as f64).max(1e-300);
        let mut prow: Vec<(String, Vec<f64>, f64)> = Vec::new();
        for r in 0..n {
            prow.push((
                format!("gyroscopic coupling of tilt and mode {}", r + 1),
                (0..ne).map(|j| modes[r].s[j] * pref).collect(),
                gyroscopic_fe[(0, r + 1)],
            ));
            for k in r..n {
                prow.push((
                    format!("gyroscopic term of modes {} and {}", r + 1, k + 1),
                    (0..ne)
                        .map(|j| modes[r].s[j] * modes[k].s[j] * pref)
                        .collect(),
                    gyroscopic_fe[(r + 1, k + 1)],
                ));
            }
        }
        let polar = if polar_total > 0.0 {
            let pmat = Mat::from_fn(prow.len(), ne, |i, j| prow[i].1[j]);
            let pd: Vec<f64> = prow.iter().map(|r| r.2).collect();
            let ps = solve(&pmat, &pd, "polar inertia", hint)?;
            if ps.overdetermined {
                warnings.push(format!(
                    "{ne} stations for {} gyroscopic constraints: least-squares polar inertias",
                    prow.len()
                ));
            }
            let mut res = mj.residuals.clone();
            res.extend(ps.residuals);
            rows.extend(prow);
            (ps.x.iter().map(|v| v * pref).collect::<Vec<f64>>(), res)
        } else {
            (vec![0.0; ne], mj.residuals.clone())
        };
        let (polars, all_res) = polar;
        let residuals: Vec<(String, f64)> = rows.iter().map(|r| r.0.clone()).zip(all_res).collect();
        let residual = residuals.iter().map(|r| r.1).fold(0.0, f64::max);

        let elements: Vec<RigidElement> = (0..ne)
            .map(|j| RigidElement {
                name: names
                    .get(j)
                    .cloned()
                    .unwrap_or_else(|| format!("B{}", j + 1)),
                z: z[j],
                distance: ell[j],
                mass: masses[j],
                inertia_x: inertias[j],
                inertia_y: inertias[j],
                inertia_z: polars[j],
            })
            .collect();
        let ma = target.mass - masses.iter().sum::<f64>();
        let la = -masses.iter().zip(&ell).map(|(m, l)| m * l).sum::<f64>() / ma;
        let ja = target.diametral_inertia
            - (0..ne)
                .map(|j| inertias[j] + masses[j] * ell[j].powi(2))
                .sum::<f64>()
            - ma * la * la;
        let reference = RigidElement {
            name: "A".into(),
            z: target.cg_z + la,
            distance: la,
            mass: ma,
            inertia_x: ja,
            inertia_y: ja,
            inertia_z: polar_total - polars.iter().sum::<f64>(),
        };
        // The reference body carries the rigid motion: its mass and diametral inertia must be
        // positive (its polar inertia only balances the gyroscopic constraints and may be of
        // either sign).
        for (what, value, unit) in [
            ("mass", reference.mass, "kg"),
            ("diametral inertia", reference.inertia_x, "kg m²"),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(EromError::NonPhysical { what, value, unit });
            }
        }
        let springs = spring_matrix(&modes)?;
        Ok(Self {
            rotor: model.name.clone(),
            elements,
            reference,
            modes,
            target,
            gyroscopic_fe,
            residual,
            residuals,
            warnings,
            springs,
            damping_ratio,
            mesh: free.mesh.clone(),
        })
    }

    /// Number of retained elastic modes per plane.
    pub fn n_modes(&self) -> usize {
        self.modes.len()
    }
}

/// Eq. 4: `k = Φ⁺ᵀ diag(μ ω²) Φ⁺`, Φ (stations × modes) the station displacements.
fn spring_matrix(modes: &[EromMode]) -> Result<Mat<f64>, EromError> {
    let ne = modes.first().map_or(0, |m| m.u.len());
    let phi = Mat::from_fn(ne, modes.len(), |j, r| modes[r].u[j]);
    let failed = || EromError::Singular {
        what: "spring (eq. 4)",
        rank: 0,
        needed: modes.len().min(ne),
        ratio: 0.0,
        hint: "the SVD of the station mode shapes failed (not finite, or no convergence)".into(),
    };
    if (0..ne).any(|j| (0..modes.len()).any(|r| !phi[(j, r)].is_finite())) {
        return Err(failed());
    }
    let pinv = match phi.thin_svd() {
        Ok(svd) => {
            let s = svd.S();
            let k = modes.len().min(ne);
            let smax = (0..k).map(|i| s[i]).fold(0.0, f64::max);
            Mat::from_fn(modes.len(), ne, |r, j| {
                (0..k)
                    .filter(|&i| s[i] > 1e-12 * smax)
                    .map(|i| svd.V()[(r, i)] * svd.U()[(j, i)] / s[i])
                    .sum::<f64>()
            })
        }
        Err(_) => return Err(failed()),
    };
    let w: Vec<f64> = modes
        .iter()
        .map(|m| m.modal_mass * m.omega * m.omega)
        .collect();
    Ok(Mat::from_fn(ne, ne, |a, b| {
        (0..modes.len())
            .map(|r| pinv[(r, a)] * w[r] * pinv[(r, b)])
            .sum()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed SVD of the station shapes is an error; before, it silently gave a zero spring
    /// matrix (a rotor without elastic stiffness).
    #[test]
    fn failed_spring_svd_is_an_error() {
        let mode = |u: Vec<f64>| EromMode {
            omega: 1000.0,
            modal_mass: 1.0,
            s: vec![0.0; u.len()],
            shape: vec![],
            u,
        };
        let ok = spring_matrix(&[mode(vec![1.0, -0.5])]).unwrap();
        // One mode, two stations: k = Φ⁺ᵀ μω² Φ⁺ with Φ⁺ = Φᵀ / |Φ|², k₀₀ = 1e6 / 1.25².
        assert!((ok[(0, 0)] / (1e6 / 1.5625) - 1.0).abs() < 1e-12);
        assert!(matches!(
            spring_matrix(&[mode(vec![f64::NAN, 1.0])]),
            Err(EromError::Singular { .. })
        ));
    }
}
