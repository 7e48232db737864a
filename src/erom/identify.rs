//! Identification of the EROM (paper eq. 1-4, docs/method.md §2).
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
//! with the residual reported and a warning. Both by the rank-checked SVD of
//! [`crate::linalg::lstsq`], which also detects a singular set: a rank-deficient constraint
//! matrix. The rows, the reference body (eq. 2-3) and the springs (eq. 4) are built in
//! [`super::constraints`]; this file finds the free-free modes at the stations and runs the
//! stages.

use super::constraints::{
    mass_inertia_rows, polar_rows, reference_body, solve_rows, spring_matrix, Constraint,
};
use super::stations::{candidate_stations, station_names};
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
    #[error("the EROM's default stations z = {tried:?} m (the ends, AMBs, sensors and disks) fail with {modes} elastic modes: {cause}. {suggestion}")]
    DefaultStations {
        /// The default stations, m.
        tried: Vec<f64>,
        modes: usize,
        /// Why they fail.
        cause: Box<EromError>,
        /// The first candidate set that works (None: none of them).
        working: Option<Vec<f64>>,
        /// The suggestion in words: the set to write, or the candidates tried.
        suggestion: String,
    },
}

/// One rigid body (element or reference body).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RigidElement {
    pub name: String,
    /// Station above the bottom end, m.
    pub z_m: f64,
    /// Distance from the rotor's centre of gravity, `z − z_G`, m.
    pub distance_m: f64,
    pub mass_kg: f64,
    /// Diametral inertias about the X and Y axes (equal), kg m².
    pub inertia_x_kg_m2: f64,
    pub inertia_y_kg_m2: f64,
    /// Polar inertia about the spin axis Z, kg m².
    pub inertia_z_kg_m2: f64,
}

/// A retained elastic mode, normalised to a largest translation of 1.
#[derive(Clone, Debug)]
pub struct EromMode {
    /// Undamped natural frequency, rad/s.
    pub omega_rad_s: f64,
    /// `φᵀ M_p φ`, kg.
    pub modal_mass_kg: f64,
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
        match Self::identify_with(model, n, &z, &names, spec.erom.damping_ratio) {
            Err(e @ (EromError::NonPhysical { .. } | EromError::Singular { .. }))
                if spec.erom.stations.is_none() =>
            {
                Err(default_failed(spec, model, z, e))
            }
            r => r,
        }
    }

    /// [`Erom::identify`], refused if it does not reproduce the FE frequencies at rest within
    /// `[erom] max_frequency_error` ([`Erom::check_frequencies`]): what a design builds on.
    pub fn identify_checked(spec: &RotorSpec, model: &FeModel) -> Result<Self, EromError> {
        let erom = Self::identify(spec, model)?;
        match erom.check_frequencies(spec.erom.max_frequency_error) {
            Err(e) if spec.erom.stations.is_none() => {
                let z = erom.elements.iter().map(|e| e.z_m).collect();
                Err(default_failed(spec, model, z, e))
            }
            r => r.map(|_| erom),
        }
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
            .map(|(m, e)| (m.omega_rad_s / (2.0 * std::f64::consts::PI), e))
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

    /// Identifies the EROM with `n` elastic modes per plane and elements at `z` (each a node):
    /// free-free modes at the stations, then the (m, J) system, the polar inertias, the
    /// reference body and the springs.
    pub fn identify_with(
        model: &FeModel,
        n: usize,
        z: &[f64],
        names: &[String],
        damping_ratio: f64,
    ) -> Result<Self, EromError> {
        let mut warnings = Vec::new();
        let free = free_free(model, &mut warnings);
        let modes = station_modes(&free, n, z)?;
        let target = free.mass_properties();
        let ell: Vec<f64> = z.iter().map(|v| v - target.cg_z_m).collect();
        let ne = z.len();

        // (m, J) system.
        let mref = target.mass_kg / ne as f64;
        let jref = target.diametral_inertia_kg_m2 / ne as f64;
        let mut rows = mass_inertia_rows(&modes, &ell, mref, jref);
        let mj = solve_rows(&rows, "mass and inertia", HINT)?;
        if mj.overdetermined {
            warnings.push(format!(
                "{} stations give {} unknowns for {} constraints: least-squares solution, constraints not met exactly",
                ne,
                2 * ne,
                rows.len()
            ));
        }

        // Polar inertias from gyroscopic agreement with the FE model.
        let gyroscopic_fe = modal_gyroscopic(&free, &modes, target.cg_z_m);
        // The polar inertia the FE model's gyroscopic matrix holds (the rigid tilt's
        // `tᵀ G t`): the mass polar inertia for a gyroscopic model, less (or none) without.
        let polar_total = if free.options.gyroscopic {
            target.polar_inertia_kg_m2
        } else {
            gyroscopic_fe[(0, 0)]
        };
        let mut all_res = mj.residuals.clone();
        let polars = polar_inertias(
            &modes,
            &gyroscopic_fe,
            polar_total,
            ne,
            &mut rows,
            &mut all_res,
            &mut warnings,
        )?;
        let residuals: Vec<(String, f64)> = rows.into_iter().map(|r| r.name).zip(all_res).collect();
        let residual = residuals.iter().map(|r| r.1).fold(0.0, f64::max);

        let elements = rigid_elements(names, z, &ell, &mj.x, (mref, jref), &polars);
        let reference = reference_body(&target, polar_total, &elements)?;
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

/// The failure `cause` of the default stations `tried`, with the first of the candidate sets
/// ([`candidate_stations`]) that works: identified with a physical reference body and every
/// retained mode's frequency at rest within `[erom] max_frequency_error`.
fn default_failed(
    spec: &RotorSpec,
    model: &FeModel,
    tried: Vec<f64>,
    cause: EromError,
) -> EromError {
    let n = spec.erom.modes;
    let candidates = candidate_stations(spec, &model.mesh.nodes, n);
    let works = |z: &Vec<f64>| {
        let names = station_names(z, None);
        Erom::identify_with(model, n, z, &names, spec.erom.damping_ratio)
            .and_then(|e| e.check_frequencies(spec.erom.max_frequency_error))
            .is_ok()
    };
    let working = candidates.iter().find(|z| works(z)).cloned();
    let suggestion =
        match &working {
            Some(z) => format!(
            "Stations that work (the first of {} candidate sets tried: the rotor's masses with \
             their gaps split, then evenly spaced; positive reference body, frequencies within \
             max_frequency_error): write `[erom] stations = [{}]` in the rotor file",
            candidates.len(),
            z.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", ")
        ),
            None => format!(
            "None of {} candidate sets (the rotor's masses with their gaps split, evenly spaced \
             sets of {} to {} stations) works either: give `[erom] stations = [...]` (distinct \
             stations spread over the rotor), or fewer [erom] modes",
            candidates.len(),
            n + 2,
            2 * n + 4
        ),
        };
    EromError::DefaultStations {
        tried,
        modes: n,
        cause: Box::new(cause),
        working,
        suggestion,
    }
}

/// Why a constraint system can be singular.
const HINT: &str = "stations may sit on nodes of a retained mode (zero displacement and slope), or be too few to tell the modes apart";

/// The rotor of `model` without its supports (the EROM is identified from the free-free modes),
/// with a warning when it had some.
fn free_free(model: &FeModel, warnings: &mut Vec<String>) -> FeModel {
    let mut free = model.clone();
    if !free.bearings.is_empty() {
        warnings.push("the supports of the rotor file are left out: the EROM is identified from the free-free modes".into());
        free.bearings.clear();
    }
    free
}

/// The polar inertias `P_j` of the `ne` elements from gyroscopic agreement with the FE modal
/// gyroscopic matrix (module doc), scaled by `P/N` (`polar_total` the `P`): their rows are
/// appended to `rows`, their residuals to `residuals`. Zeros when the model holds no polar
/// inertia.
fn polar_inertias(
    modes: &[EromMode],
    gyroscopic_fe: &Mat<f64>,
    polar_total: f64,
    ne: usize,
    rows: &mut Vec<Constraint>,
    residuals: &mut Vec<f64>,
    warnings: &mut Vec<String>,
) -> Result<Vec<f64>, EromError> {
    if polar_total > 0.0 {
        let pref = polar_total / ne as f64;
        let prow = polar_rows(modes, gyroscopic_fe, pref);
        let ps = solve_rows(&prow, "polar inertia", HINT)?;
        if ps.overdetermined {
            warnings.push(format!(
                "{ne} stations for {} gyroscopic constraints: least-squares polar inertias",
                prow.len()
            ));
        }
        residuals.extend(ps.residuals);
        rows.extend(prow);
        Ok(ps.x.iter().map(|v| v * pref).collect())
    } else {
        Ok(vec![0.0; ne])
    }
}

/// The rigid elements at the stations `z` (names from `names`, else `B1`, `B2`, ...), `ell` from
/// the centre of gravity: masses and diametral inertias from the scaled unknowns `mj`
/// (`[m_j / mref..., J_j / jref...]`), polar inertias `polars`.
fn rigid_elements(
    names: &[String],
    z: &[f64],
    ell: &[f64],
    mj: &[f64],
    (mref, jref): (f64, f64),
    polars: &[f64],
) -> Vec<RigidElement> {
    let ne = z.len();
    (0..ne)
        .map(|j| RigidElement {
            name: names
                .get(j)
                .cloned()
                .unwrap_or_else(|| format!("B{}", j + 1)),
            z_m: z[j],
            distance_m: ell[j],
            mass_kg: mj[j] * mref,
            inertia_x_kg_m2: mj[ne + j] * jref,
            inertia_y_kg_m2: mj[ne + j] * jref,
            inertia_z_kg_m2: polars[j],
        })
        .collect()
}

/// The `n` lowest free-free elastic modes of `free` at the stations `z`, each normalised to a
/// largest translation of 1; refused when a station is off the rotor or doubled, or when the
/// stations cannot see a mode.
fn station_modes(free: &FeModel, n: usize, z: &[f64]) -> Result<Vec<EromMode>, EromError> {
    let pm = PlaneModes::lowest(free, 2 + n)?;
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
                omega_rad_s: pm.omega[2 + r],
                modal_mass_kg: scale * scale, // Φᵀ M Φ = 1 before scaling
                u: nodes.iter().map(|&i| shape[2 * i]).collect(),
                s: nodes.iter().map(|&i| shape[2 * i + 1]).collect(),
                shape,
            }
        })
        .collect();
    for (r, m) in modes.iter().enumerate() {
        let singular = |hint: String| EromError::Singular {
            what: "mass and inertia",
            rank: 0,
            needed: 1,
            ratio: 0.0,
            hint,
        };
        let reach = m.u.iter().chain(&m.s).fold(0.0f64, |a, v| a.max(v.abs()));
        if reach < 1e-9 {
            return Err(singular(format!("every station sits on a node of mode {} (no displacement, no slope): it cannot be represented", r + 1)));
        }
        if m.u.iter().fold(0.0f64, |a, v| a.max(v.abs())) < 1e-9 {
            return Err(singular(format!("every station sits on a translation node of mode {}: its momentum constraint is empty", r + 1)));
        }
    }
    Ok(modes)
}

/// The FE modal gyroscopic matrix per unit speed `g = Φᵀ G_p Φ` in `(β, q_1..q_n)`, Φ the
/// rigid tilt about the CG (at `cg_z`) and the modes' plane shapes.
fn modal_gyroscopic(free: &FeModel, modes: &[EromMode], cg_z: f64) -> Mat<f64> {
    let mut tilt = vec![0.0; 2 * free.n_nodes()];
    for i in 0..free.n_nodes() {
        tilt[2 * i] = free.mesh.nodes[i] - cg_z;
        tilt[2 * i + 1] = 1.0;
    }
    let mut basis: Vec<&[f64]> = vec![&tilt];
    basis.extend(modes.iter().map(|m| m.shape.as_slice()));
    let n = basis.len();
    let phi = Mat::from_fn(tilt.len(), n, |p, a| basis[a][p]);
    phi.transpose() * free.gp.mul(&phi)
}
