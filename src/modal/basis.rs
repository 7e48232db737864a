//! The undamped, non-rotating modes of one lateral plane: `(K_p + K_s) φ = ω² M_p φ`, with `K_s`
//! the isotropic part of the supports. Shapes are `M_p`-orthonormal: `Φᵀ M_p Φ = I`,
//! `Φᵀ (K_p + K_s) Φ = Λ`.
//!
//! These modes are the basis in which the gyroscopic, damped problem is solved (`solver.rs`), and
//! the modes of the free-free rotor that the EROM is identified from.
//!
//! # Why the problem is scaled first (the fine-mesh defect)
//! A plane mixes translations (m) and rotations (rad). On an element of length `ℓ` the mass and
//! stiffness entries of a rotation are `ℓ²` times those of a translation, so the condition number
//! of `M_p` grows like `1/ℓ²` and that of the reduced matrix `L⁻¹ K L⁻ᵀ` (`M = L Lᵀ`) far beyond
//! its eigenvalue spread: the rounding error of the reduction is of order
//! `ε ‖K‖ ‖M⁻¹‖ ≈ ε λ_max / ℓ²` (in metres), which for a 1 m beam reached the first eigenvalue
//! at ~200 elements (the first mode 30 % off, then a false "negative stiffness" verdict). The
//! symmetric Jacobi scaling `D = diag(M_ii)^{-1/2}`, `K̃ = D K D`, `M̃ = D M D` makes the problem
//! unit-free (`M̃_ii = 1`), bounds `cond(M̃)` independently of the mesh, and leaves the eigenvalues
//! unchanged (`φ = D φ̃`).
//!
//! The dense eigen-solve is by Jacobi rotations (`linalg/jacobi.rs`): faer's `self_adjoint_eigen`
//! returned eigenpairs with large residuals on these reduced matrices from about a hundred
//! elements, which was the defect's main cause: the first mode off by a fraction of a percent
//! at 100 elements and by tens of percent at 200, and a spurious negative eigenvalue on
//! supported rotors (`tests/suite/mesh_convergence.rs` guards it).
//!
//! What remains is the round-off of any full solve, `ε λ_max`, with `λ_max/λ_1 ∝ N⁴` for `N`
//! elements. The lowest modes are therefore found by shift-invert subspace iteration on the banded
//! `L D Lᵀ` of `K̃ − σ M̃` (`partial.rs`), whose error is set by the solve, not by `λ_max`; the
//! dense path serves small models. A negative eigenvalue is reported as a static instability only
//! when the inertia of `K̃ + τ M̃` (Sturm count, `τ` above round-off) proves it; otherwise a lost
//! accuracy is reported as such.
//!
//! Neither solve escapes the rounding of the assembled `K`: it perturbs each eigenvalue by
//! `~ε λ_max` whatever the algorithm (BENCHMARKS.md, beam accuracy at scale). The elastic
//! frequencies are therefore finally taken from the Rayleigh quotient of each converged shape in
//! the elements' deformation coordinates (`energy.rs`), accurate to `~ε N²` plus the square of
//! the shape's error; the shapes are kept as solved.

use super::energy::StrainForm;
use super::partial;
use crate::fe::FeModel;
use crate::linalg::band::SymBand;
use crate::linalg::inertia::Inertia;
use crate::linalg::jacobi::checked_symmetric_eigen;
use faer::{Mat, Side};

/// Why a modal analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum ModalError {
    #[error("the mass matrix is not positive definite (a node without mass or inertia?)")]
    MassNotPositive,
    #[error("the eigenvalue solver did not converge")]
    NoConvergence,
    #[error("the stiffness matrix has a negative eigenvalue ω² = {0:e} (confirmed by its inertia): the rotor is statically unstable on its supports")]
    Unstable(f64),
    /// A computed `ω²` below zero that the stiffness's Sturm count does not confirm.
    #[error(
        "the modal solve lost accuracy: an eigenvalue ω² = {omega2:e} came out negative, but the \
         stiffness has no eigenvalue below −{bound:.1e} (Sturm count): round-off of a badly \
         conditioned model (very short elements against the rotor's length, or very stiff \
         supports)"
    )]
    NegativeByRoundOff { omega2: f64, bound: f64 },
    /// The partial eigensolver found fewer modes than the Sturm count shows.
    #[error(
        "the modal solve lost accuracy: the partial eigensolver missed modes that the Sturm \
         count shows (repeated frequencies?)"
    )]
    MissedModes,
    /// The eigenvalues of a modal matrix could not be computed.
    #[error("the modal solve lost accuracy: the eigenvalues of {of}: {source}")]
    Eigen {
        of: &'static str,
        source: crate::linalg::error::LinalgError,
    },
    /// [`ModalError::Unstable`] with the supports of negative stiffness that cause it.
    #[error("the stiffness matrix has a negative eigenvalue ω² = {omega2:e} (confirmed by its inertia): the rotor is statically unstable on its supports ({supports})")]
    UnstableSupports { omega2: f64, supports: String },
    /// Every plane mode asked of a model beyond [`DENSE_LIMIT`] DOF.
    #[error(
        "the model is too large: all {dof} plane modes were asked for (a dense solve needs \
         {gigabytes:.1} GB, the limit is {limit} DOF); ask for the lowest modes instead"
    )]
    TooLarge {
        dof: usize,
        gigabytes: f64,
        limit: usize,
    },
    /// Speeds that are empty or not finite.
    #[error("invalid request: the speeds must be finite and not empty")]
    SpeedsNotFinite,
    /// Speeds that do not increase.
    #[error("invalid request: the speeds must increase")]
    SpeedsNotIncreasing,
    /// A spin speed that is not finite, rad/s.
    #[error("invalid request: the spin speed must be finite, got {0} rad/s")]
    SpeedNotFinite(f64),
    /// More modes than the partial solver's subspace can hold for this model.
    #[error("invalid request: {count} modes of {dof} DOF: too many for the partial solver")]
    TooManyForPartial { count: usize, dof: usize },
    /// The harmonic (both-plane) pencil of an anisotropic model could not be formed.
    #[error("invalid request: {0}")]
    Harmonic(#[source] crate::fe::HarmonicError),
    /// The AMBs' negative stiffness overcomes the static stiffness of the modes a truncated
    /// model leaves out (`λ_max(K_s R) ≥ 1`, `static_correction.rs`): they must be kept.
    #[error(
        "the modes left out of {kept} plane modes are statically unstable against the AMBs' \
         negative stiffness (λ_max(k_s R) = {ratio:.3} ≥ 1 at the AMB stations): keep more modes"
    )]
    ResidualUnstable { kept: usize, ratio: f64 },
}

/// Above this many plane DOF the dense solve of every mode is refused (memory `8 n²` bytes per
/// matrix and `n³` work); the lowest modes are always available through [`PlaneModes::lowest`].
pub const DENSE_LIMIT: usize = 4000;

/// The partial solver is used when the plane has more DOF than this and its subspace is under a
/// third of them.
const PARTIAL_FROM: usize = 100;

/// The distinct nodes on which an isotropic support stiffness acts, ascending.
fn supported_nodes(model: &FeModel) -> Vec<usize> {
    let mut supported: Vec<usize> = model
        .bearings
        .iter()
        .filter(|b| b.bearing.k[0][0] + b.bearing.k[1][1] != 0.0)
        .map(|b| b.node)
        .collect();
    supported.sort_unstable();
    supported.dedup();
    supported
}

/// A static instability with the supports that can cause it (negative direct stiffness) named.
pub(crate) fn name_supports(model: &FeModel, e: ModalError) -> ModalError {
    let ModalError::Unstable(omega2) = e else {
        return e;
    };
    let negative: Vec<String> = model
        .bearings
        .iter()
        .filter(|b| b.bearing.k[0][0] < 0.0 || b.bearing.k[1][1] < 0.0)
        .map(|b| {
            format!(
                "bearing \"{}\" at z = {} m: kxx = {:e}, kyy = {:e} N/m",
                b.bearing.name, b.bearing.z, b.bearing.k[0][0], b.bearing.k[1][1]
            )
        })
        .collect();
    if negative.is_empty() {
        return ModalError::Unstable(omega2);
    }
    ModalError::UnstableSupports {
        omega2,
        supports: format!("negative support stiffness: {}", negative.join("; ")),
    }
}

/// The plane modes of the non-rotating rotor, lowest first.
#[derive(Clone, Debug)]
pub struct PlaneModes {
    /// Angular frequencies ω_r, rad/s (0 for rigid-body modes).
    pub omega: Vec<f64>,
    /// `M_p`-orthonormal shapes, one column per mode, plane coordinates `(w, θ)` per node.
    pub shapes: Mat<f64>,
    /// Number of rigid-body (zero-frequency) modes.
    pub rigid: usize,
}

/// The plane problem of a model, in the Jacobi-scaled coordinates.
pub(crate) struct ScaledPencil {
    pub k: SymBand,
    pub m: SymBand,
    /// `D`: physical = `D` × scaled.
    pub d: Vec<f64>,
    pub rigid: usize,
}

impl ScaledPencil {
    pub fn new(k: &SymBand, m: &SymBand, rigid: usize) -> Result<Self, ModalError> {
        let diag = m.diagonal();
        if diag.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
            return Err(ModalError::MassNotPositive);
        }
        let d: Vec<f64> = diag.iter().map(|v| 1.0 / v.sqrt()).collect();
        Ok(Self {
            k: k.scaled(&d),
            m: m.scaled(&d),
            d,
            rigid: rigid.min(k.n()),
        })
    }

    /// Largest diagonal ratio `K̃_ii`: the scale of `λ_max`.
    pub fn lambda_scale(&self) -> f64 {
        self.k.diagonal().iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }

    /// Round-off level of an eigenvalue of this pencil.
    pub fn roundoff(&self) -> f64 {
        1e3 * f64::EPSILON * self.lambda_scale()
    }

    /// The number of eigenvalues below `sigma`, if the factorisation is reliable.
    pub fn count_below(&self, sigma: f64) -> Option<usize> {
        let f = self.k.ldlt_shifted(sigma, Some(&self.m));
        f.trusted_count()
    }

    /// Confirms a computed negative eigenvalue `lam` by the inertia: `Unstable` when the pencil
    /// really has an eigenvalue below `−τ`, else a lost-accuracy error.
    pub fn negative_verdict(&self, lam: f64) -> ModalError {
        let tau = self.roundoff();
        match self.count_below(-tau) {
            Some(c) if c > 0 => {
                // Bisect the lowest eigenvalue between lam·2 − τ and −τ for the message.
                let (mut lo, mut hi) = (2.0 * lam.min(-tau) - tau, -tau);
                for _ in 0..40 {
                    if self.count_below(lo).is_none_or(|c| c == 0) {
                        break;
                    }
                    lo *= 4.0;
                }
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    match self.count_below(mid) {
                        Some(c) if c > 0 => hi = mid,
                        _ => lo = mid,
                    }
                }
                ModalError::Unstable(0.5 * (lo + hi))
            }
            _ => ModalError::NegativeByRoundOff {
                omega2: lam,
                bound: tau,
            },
        }
    }

    /// Physical shapes from scaled ones.
    pub fn unscale(&self, x: &Mat<f64>) -> Mat<f64> {
        Mat::from_fn(x.nrows(), x.ncols(), |i, j| self.d[i] * x[(i, j)])
    }
}

impl PlaneModes {
    /// All plane modes of `model` (stiffness `kp + ks`: shaft + isotropic supports), by a dense
    /// solve. Refused above [`DENSE_LIMIT`] DOF: use [`PlaneModes::lowest`].
    ///
    /// The number of rigid-body modes is structural, not a threshold on ω²: a plane of the rotor
    /// has 2 (translation, tilt) less one per distinct supported node, at least 0.
    pub fn new(model: &FeModel) -> Result<Self, ModalError> {
        let p = Self::pencil(model)?;
        Ok(Self::dense(&p)
            .map_err(|e| name_supports(model, e))?
            .accurate_frequencies(model))
    }

    /// The `count` lowest plane modes of `model`: shift-invert subspace iteration on the banded
    /// matrices for large models, a dense solve for small ones (the same results to ~1e-12).
    pub fn lowest(model: &FeModel, count: usize) -> Result<Self, ModalError> {
        let p = Self::pencil(model)?;
        let n = p.k.n();
        let count = count.clamp(1, n);
        let modes = if n > PARTIAL_FROM && 3 * partial::subspace_size(count, n) < n {
            partial::lowest(&p, count).map_err(|e| name_supports(model, e))?
        } else {
            let mut all = Self::dense(&p).map_err(|e| name_supports(model, e))?;
            all.truncate(count);
            all
        };
        Ok(modes.accurate_frequencies(model))
    }

    /// The `count` lowest modes by the partial solver (for tests and benches); refused when its
    /// subspace would exceed half the DOF (then the dense solve is the right tool).
    pub fn lowest_partial(model: &FeModel, count: usize) -> Result<Self, ModalError> {
        let p = Self::pencil(model)?;
        let n = p.k.n();
        if 2 * partial::subspace_size(count, n) > n {
            return Err(ModalError::TooManyForPartial { count, dof: n });
        }
        Ok(partial::lowest(&p, count.max(1))?.accurate_frequencies(model))
    }

    /// The elastic frequencies from the accurate Rayleigh quotient of their shapes,
    /// `ω² = Σ_e α_eᵀ K_α α_e + Σ_b k_b w_b²` over `φᵀ M_p φ` (`energy.rs`): free of the `ε λ_max`
    /// round-off of the assembled stiffness that the solve carries, and within the square of the
    /// shape's error of the exact eigenvalue. `O(n)` a mode; the modes are kept lowest first.
    fn accurate_frequencies(mut self, model: &FeModel) -> Self {
        let form = StrainForm::new(model, &supported_nodes(model));
        for k in self.rigid..self.len() {
            let lam = form.rayleigh_quotient(self.shapes.col(k), &model.mp);
            self.omega[k] = lam.max(0.0).sqrt();
        }
        if self.omega.windows(2).any(|w| w[0] > w[1]) {
            let mut order: Vec<usize> = (0..self.len()).collect();
            order[self.rigid..].sort_by(|&a, &b| self.omega[a].total_cmp(&self.omega[b]));
            self.omega = order.iter().map(|&i| self.omega[i]).collect();
            self.shapes = Mat::from_fn(self.shapes.nrows(), order.len(), |i, j| {
                self.shapes[(i, order[j])]
            });
        }
        self
    }

    pub(crate) fn pencil(model: &FeModel) -> Result<ScaledPencil, ModalError> {
        ScaledPencil::new(
            &model.plane_stiffness(),
            &model.mp,
            2usize.saturating_sub(supported_nodes(model).len()),
        )
    }

    /// Keeps the lowest `count` modes.
    pub fn truncate(&mut self, count: usize) {
        let m = count.min(self.len());
        self.omega.truncate(m);
        self.shapes = self.shapes.subcols(0, m).to_owned();
        self.rigid = self.rigid.min(m);
    }

    /// Dense solve of the scaled pencil: Cholesky `M̃ = L Lᵀ`, checked eigen-solve of
    /// `L⁻¹ K̃ L⁻ᵀ` (faer's, or Jacobi when faer's residual is too large).
    fn dense(p: &ScaledPencil) -> Result<Self, ModalError> {
        let n = p.k.n();
        if n > DENSE_LIMIT {
            return Err(ModalError::TooLarge {
                dof: n,
                gigabytes: 3.0 * 8.0 * (n * n) as f64 / 1e9,
                limit: DENSE_LIMIT,
            });
        }
        let (m, k) = (p.m.to_dense(), p.k.to_dense());
        let llt = m
            .llt(Side::Lower)
            .map_err(|_| ModalError::MassNotPositive)?;
        let l = llt.L();
        let mut x = k;
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l,
            x.as_mut(),
            faer::Par::Seq,
        );
        let mut a = x.transpose().to_owned();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l,
            a.as_mut(),
            faer::Par::Seq,
        );
        let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
        // faer's self_adjoint_eigen only when its residual shows it accurate: linalg/jacobi.rs.
        let (lam, mut phi) = checked_symmetric_eigen(&a);
        let tol = p.roundoff();
        if let Some(&neg) = lam[p.rigid..].iter().find(|&&v| v < -tol) {
            return Err(p.negative_verdict(neg));
        }
        // The structural count of rigid-body modes assumes the supports hold the rotor: a
        // negative support stiffness puts a negative eigenvalue among them. The inertia of the
        // stiffness decides (as in the partial solve), so round-off of a true zero is no verdict.
        if lam[..p.rigid].iter().any(|&v| v < -tol) && p.count_below(-tol).is_some_and(|c| c > 0) {
            return Err(p.negative_verdict(lam[0]));
        }
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            l.transpose(),
            phi.as_mut(),
            faer::Par::Seq,
        );
        Ok(Self::from_scaled(p, &lam, &phi))
    }

    /// Frequencies and physical shapes from scaled eigenpairs (lowest first).
    pub(crate) fn from_scaled(p: &ScaledPencil, lam: &[f64], x: &Mat<f64>) -> Self {
        let omega = lam
            .iter()
            .enumerate()
            .map(|(i, &v)| if i < p.rigid { 0.0 } else { v.max(0.0).sqrt() })
            .collect();
        Self {
            omega,
            shapes: p.unscale(x),
            rigid: p.rigid.min(lam.len()),
        }
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}
