//! The rotating, damped eigenproblem `(λ² M + λ (C + Ω G) + K) q = 0`, solved in the basis of the
//! undamped plane modes (`basis.rs`).
//!
//! *Isotropic supports* (`kxx = kyy`, `kxy = −kyx`, same for damping): with `w = x + i y` the two
//! planes merge into one complex plane, `M_p ẅ + (C_c − i Ω G_p) ẇ + K_c w = 0`,
//! `K_c = K_p + Σ (kxx − i kxy)`, `C_c = Σ (cxx − i cxy)`. An eigenvalue `λ = σ + i ω` is a forward
//! whirl when `ω > 0` and a backward whirl when `ω < 0`: the split is exact, even at zero speed.
//!
//! *General supports*: both planes, real matrices; the whirl direction of a mode with
//! `x = Re(X e^{iωt})`, `y = Re(Y e^{iωt})` follows from its forward and backward circular parts,
//! `Σ|X + iY|²` against `Σ|X − iY|²`.
//!
//! In modal coordinates `q = Φ η` (`Φᵀ M Φ = I`) the first-order state is scaled,
//! `z = (S η, η̇)` with `S = diag(ω_r)`, which keeps the companion matrix of norm `~ω_max` instead
//! of `ω_max²`. The basis is truncated to the lowest modes (documented accuracy in
//! BENCHMARKS.md); with the whole basis the solve is exact.

use super::basis::{ModalError, PlaneModes};
use super::conservative::Conservative;
use crate::fe::FeModel;
use faer::{c64, Mat};

mod mode;
pub use mode::{Mode, SpeedModes, Whirl};

/// A root from its eigenvalue alone: `λ` with `Im λ > 0`, and the whirl when known.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Guess {
    pub lambda: c64,
    pub whirl: Option<Whirl>,
}

/// The rotor reduced to `m` plane modes, ready to be solved at any speed.
#[derive(Clone, Debug)]
pub struct ReducedRotor {
    pub basis: PlaneModes,
    isotropic: bool,
    n_nodes: usize,
    /// Isotropic: m×m complex `K`, `C`; general: 2m×2m real (as complex with zero imaginary).
    k: Mat<c64>,
    c: Mat<c64>,
    /// Gyroscopic per unit speed, same layout, already including `−i` (isotropic) or the skew
    /// plane coupling (general).
    g: Mat<c64>,
    /// Each support: the basis shapes' translation at its node (`Φ` row, one plane) and its
    /// stiffness `[[kxx, kxy], [kyx, kyy]]`, N/m: with the basis frequencies, the stiffness and
    /// strain energies of a mode in `O(m)` (`support_energies`) instead of `O(m²)`.
    supports: Vec<(Vec<f64>, [[f64; 2]; 2])>,
    scale: Vec<f64>,
    /// `Φ_tᵀ Φ_t` over the translation rows: the whirl ratio from modal coordinates.
    translation_gram: Mat<f64>,
    /// The Hermitian form when the rotor is conservative (no damping, symmetric supports).
    conservative: Option<Conservative>,
    /// Every plane mode is in the basis.
    complete: bool,
    /// `M_p Φ` (n × m), for the modal coordinates of full-model vectors (`coords.rs`).
    mass_shapes: std::sync::OnceLock<Mat<f64>>,
}

/// The static equilibrium of the general (two-plane) form: in modal coordinates (`M = I`) a real
/// negative eigenvalue of the stiffness `K` is a divergence, `ω² < 0`, of the rotor on its
/// supports (a negative stiffness in one plane that the isotropic basis does not see).
fn static_stability(k: &Mat<c64>) -> Result<(), ModalError> {
    let re = Mat::from_fn(k.nrows(), k.ncols(), |i, j| k[(i, j)].re);
    let lam = crate::linalg::balance::balanced_eigenvalues(re.as_ref()).map_err(|source| {
        ModalError::Eigen {
            of: "the stiffness",
            source,
        }
    })?;
    let scale = lam.iter().fold(0.0f64, |a, l| a.max(l.norm()));
    let tol = 1e3 * f64::EPSILON * scale;
    match lam
        .iter()
        .filter(|l| l.re < -tol && l.im.abs() <= 1e-9 * l.norm())
        .map(|l| l.re)
        .min_by(f64::total_cmp)
    {
        Some(omega2) => Err(ModalError::Unstable(omega2)),
        None => Ok(()),
    }
}

/// The lowest non-zero basis frequency (1 rad/s if there is none).
pub(super) fn lowest_elastic(omega: &[f64]) -> f64 {
    omega.iter().copied().find(|&w| w > 0.0).unwrap_or(1.0)
}

/// `Φᵀ S Φ` for a support acting on the translation of one node, `S` the value `f` gives for
/// each bearing of `model` (`phi`: the basis shapes).
fn plane_support(
    model: &FeModel,
    phi: &Mat<f64>,
    f: &dyn Fn(&crate::input::Bearing) -> f64,
) -> Mat<f64> {
    let m = phi.ncols();
    let mut s = Mat::<f64>::zeros(m, m);
    for b in &model.bearings {
        let v = f(&b.bearing);
        if v != 0.0 {
            let row = phi.row(2 * b.node);
            for i in 0..m {
                for j in 0..m {
                    s[(i, j)] += v * row[i] * row[j];
                }
            }
        }
    }
    s
}

/// `Φᵀ (K_p + K_s) Φ = Λ` exactly by construction: Λ rather than a projection that carries the
/// round-off of a very stiff shaft.
fn basis_stiffness(basis: &PlaneModes) -> Mat<f64> {
    let m = basis.len();
    Mat::from_fn(
        m,
        m,
        |i, j| if i == j { basis.omega[i].powi(2) } else { 0.0 },
    )
}

/// `K`, `C` and `G` (per unit speed) of the reduced rotor in modal coordinates.
type ModalKcg = (Mat<c64>, Mat<c64>, Mat<c64>);

/// The isotropic rotor's complex plane matrices `K_c = Λ − i Φᵀ K_xy Φ`, `C_c = Φᵀ (C_xx −
/// i C_xy) Φ` and `−i Φᵀ G_p Φ` (`gm`), m × m.
fn plane_matrices(model: &FeModel, basis: &PlaneModes, gm: &Mat<f64>) -> ModalKcg {
    let (m, phi) = (basis.len(), &basis.shapes);
    let kt = basis_stiffness(basis);
    let kxy = plane_support(model, phi, &|b| b.k[0][1]);
    let cxx = plane_support(model, phi, &|b| b.c[0][0]);
    let cxy = plane_support(model, phi, &|b| b.c[0][1]);
    let k = Mat::from_fn(m, m, |i, j| c64::new(kt[(i, j)], -kxy[(i, j)]));
    let c = Mat::from_fn(m, m, |i, j| c64::new(cxx[(i, j)], -cxy[(i, j)]));
    let g = Mat::from_fn(m, m, |i, j| c64::new(0.0, -gm[(i, j)]));
    (k, c, g)
}

/// The general rotor's matrices of both planes (2m × 2m, real as complex): the shaft's part
/// `Λ − Φᵀ K_s Φ` (the basis holds the mean support stiffness) plus each plane's own supports,
/// the support damping, and the skew plane coupling of `Φᵀ G_p Φ` (`gm`).
fn both_plane_matrices(model: &FeModel, basis: &PlaneModes, gm: &Mat<f64>) -> ModalKcg {
    let (m, phi) = (basis.len(), &basis.shapes);
    let ks =
        &basis_stiffness(basis) - plane_support(model, phi, &|b| 0.5 * (b.k[0][0] + b.k[1][1]));
    let sup = |r: usize, s: usize, damp: bool| {
        plane_support(model, phi, &|b| if damp { b.c[r][s] } else { b.k[r][s] })
    };
    let block = |xx: Mat<f64>, xy: Mat<f64>, yx: Mat<f64>, yy: Mat<f64>| {
        Mat::from_fn(2 * m, 2 * m, |i, j| {
            let v = match (i < m, j < m) {
                (true, true) => xx[(i, j)],
                (true, false) => xy[(i, j - m)],
                (false, true) => yx[(i - m, j)],
                (false, false) => yy[(i - m, j - m)],
            };
            c64::new(v, 0.0)
        })
    };
    let kx = &ks + sup(0, 0, false);
    let ky = &ks + sup(1, 1, false);
    let k = block(kx, sup(0, 1, false), sup(1, 0, false), ky);
    let c = block(
        sup(0, 0, true),
        sup(0, 1, true),
        sup(1, 0, true),
        sup(1, 1, true),
    );
    let z = Mat::<f64>::zeros(m, m);
    let g = block(z.clone(), gm.clone(), -gm, z);
    (k, c, g)
}

/// `Φ_tᵀ Φ_t` over the translation rows of `phi`.
fn translation_gram(model: &FeModel, phi: &Mat<f64>) -> Mat<f64> {
    let m = phi.ncols();
    Mat::from_fn(m, m, |i, j| {
        (0..model.n_nodes())
            .map(|k| phi[(2 * k, i)] * phi[(2 * k, j)])
            .sum()
    })
}

/// The Hermitian form of a conservative rotor (supports without damping, symmetric, and without
/// cross stiffness when isotropic): the plane form from the basis frequencies and `gm`, or the
/// real form of both planes' `k`, `g`; None otherwise.
fn conservative_form(
    model: &FeModel,
    basis: &PlaneModes,
    isotropic: bool,
    gm: Mat<f64>,
    k: &Mat<c64>,
    g: &Mat<c64>,
) -> Option<Conservative> {
    let conservative_supports = model.bearings.iter().all(|b| {
        let (k, c) = (&b.bearing.k, &b.bearing.c);
        c.iter().flatten().all(|&v| v == 0.0)
            && k[0][1] == k[1][0]
            && (!isotropic || k[0][1] == 0.0)
    });
    match (conservative_supports, isotropic) {
        (false, _) => None,
        (true, true) => Some(Conservative::Plane {
            s: basis.omega.clone(),
            gm,
        }),
        (true, false) => {
            let re = |a: &Mat<c64>| Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].re);
            Conservative::real(&re(k), &re(g))
        }
    }
}

/// The scale `S = diag(ω_r)` of the first-order state (module doc), each `ω_r` at least 1e-4 of
/// the lowest elastic one; twice over for both planes.
fn coordinate_scale(omega: &[f64], isotropic: bool) -> Vec<f64> {
    let floor = 1e-4 * lowest_elastic(omega);
    let mut scale: Vec<f64> = omega.iter().map(|&w| w.max(floor)).collect();
    if !isotropic {
        scale = scale.iter().chain(scale.iter()).copied().collect();
    }
    scale
}

impl ReducedRotor {
    /// Builds the reduced rotor from the `basis_size` lowest plane modes (None: all, for small
    /// models). Every projection is made on the banded matrices: `O(n m²)` for `n` DOF and `m`
    /// modes, no dense `n × n` matrix.
    pub fn new(model: &FeModel, basis_size: Option<usize>) -> Result<Self, ModalError> {
        let basis = match basis_size {
            Some(m) => PlaneModes::lowest(model, m)?,
            None => PlaneModes::new(model)?,
        };
        let phi = &basis.shapes;
        let gm = phi.transpose() * model.gp.mul(phi);
        let isotropic = model.is_isotropic();
        let (k, c, g) = if isotropic {
            plane_matrices(model, &basis, &gm)
        } else {
            both_plane_matrices(model, &basis, &gm)
        };
        if !isotropic {
            static_stability(&k).map_err(|e| super::basis::name_supports(model, e))?;
        }
        let supports = model
            .bearings
            .iter()
            .map(|b| {
                let row = (0..basis.len()).map(|r| phi[(2 * b.node, r)]).collect();
                (row, b.bearing.k)
            })
            .collect();
        let translation_gram = translation_gram(model, phi);
        let conservative = conservative_form(model, &basis, isotropic, gm, &k, &g);
        let scale = coordinate_scale(&basis.omega, isotropic);
        Ok(Self {
            complete: basis.len() == model.mp.n(),
            mass_shapes: std::sync::OnceLock::new(),
            basis,
            isotropic,
            n_nodes: model.n_nodes(),
            k,
            c,
            g,
            supports,
            scale,
            translation_gram,
            conservative,
        })
    }

    /// `M_p Φ` of `model` (the model this rotor was reduced from), computed once.
    pub(crate) fn mass_shapes(&self, model: &FeModel) -> &Mat<f64> {
        self.mass_shapes
            .get_or_init(|| model.mp.mul(&self.basis.shapes))
    }

    /// True when the isotropic (complex-plane) formulation is used.
    pub fn is_isotropic(&self) -> bool {
        self.isotropic
    }

    /// Size of the modal basis per plane.
    pub fn basis_size(&self) -> usize {
        self.basis.len()
    }

    /// A free isotropic conservative rotor's reduced plane form for its low (rigid-body) roots
    /// (`low.rs`), with the frequency (rad/s) below which a root is low: half the lowest elastic
    /// basis frequency. None for other rotors.
    pub(crate) fn low_roots(&self) -> Option<(super::low::ReducedPlane, f64)> {
        match &self.conservative {
            Some(Conservative::Plane { s, gm }) if self.basis.rigid > 0 => Some((
                super::low::ReducedPlane::new(s, gm),
                0.5 * lowest_elastic(&self.basis.omega),
            )),
            _ => None,
        }
    }

    /// Below this |λ| an eigenvalue is a zero rigid-body root: 1e-6 of the lowest elastic basis
    /// frequency (the defective zero roots scatter by ~1e-10 of it, see `new`); none without
    /// rigid basis modes.
    pub(crate) fn zero_tolerance(&self) -> f64 {
        if self.basis.rigid == 0 {
            0.0
        } else {
            1e-6 * lowest_elastic(&self.basis.omega)
        }
    }

    /// Solves at spin speed `speed_rad_s`, with mode shapes and modal masses.
    pub fn solve_rad_s(&self, speed_rad_s: f64) -> Result<SpeedModes, ModalError> {
        self.solve_with(speed_rad_s, true)
    }

    /// As [`ReducedRotor::solve_rad_s`] without the physical shapes (`x`, `y`, `phi`, `psi` empty,
    /// `modal_mass` 0): what a Campbell diagram needs, at `O(m²)` instead of `O(n m)` a mode.
    pub fn solve_without_shapes(&self, speed_rad_s: f64) -> Result<SpeedModes, ModalError> {
        self.solve_with(speed_rad_s, false)
    }

    fn solve_with(&self, speed: f64, shapes: bool) -> Result<SpeedModes, ModalError> {
        if !speed.is_finite() {
            return Err(ModalError::SpeedNotFinite(speed));
        }
        if let Some(cons) = &self.conservative {
            return self.solve_conservative(cons, speed, shapes);
        }
        let a = self.companion(speed);
        let (d, s) = (self.k.nrows(), &self.scale);
        let eig = a.eigen().map_err(|_| ModalError::NoConvergence)?;
        let (vals, vecs) = (eig.S(), eig.U());
        Ok(self.classify(
            speed,
            shapes,
            2 * d,
            |e| vals[e],
            |e| (0..d).map(|i| vecs[(i, e)] / s[i]).collect(),
        ))
    }

    /// The first-order matrix at `speed`: with `z = (S η, η̇)`,
    /// `ż = [[0, S], [−K S⁻¹, −(C + Ω G)]] z`.
    fn companion(&self, speed: f64) -> Mat<c64> {
        let d = self.k.nrows();
        let s = &self.scale;
        Mat::from_fn(2 * d, 2 * d, |i, j| match (i < d, j < d) {
            (true, true) => c64::new(0.0, 0.0),
            (true, false) => {
                if i == j - d {
                    c64::new(s[i], 0.0)
                } else {
                    c64::new(0.0, 0.0)
                }
            }
            (false, true) => -self.k[(i - d, j)] / s[j],
            (false, false) => -(self.c[(i - d, j - d)] + self.g[(i - d, j - d)] * speed),
        })
    }

    /// The oscillating roots at `speed` (rad/s) from eigenvalues only (no eigenvectors), each
    /// once with `Im λ > 0`, ascending, with the whirl where the eigenvalue alone gives it (the
    /// sign of the frequency in the isotropic form); zero and overdamped roots left out.
    pub(crate) fn root_guesses(&self, speed: f64) -> Result<Vec<Guess>, ModalError> {
        if !speed.is_finite() {
            return Err(ModalError::SpeedNotFinite(speed));
        }
        let lams: Vec<c64> = match &self.conservative {
            Some(cons) => cons
                .frequencies(speed)?
                .into_iter()
                .map(|w| c64::new(0.0, w))
                .collect(),
            None => self
                .companion(speed)
                .eigenvalues()
                .map_err(|_| ModalError::NoConvergence)?,
        };
        let zero_tol = self.zero_tolerance();
        let mut out: Vec<Guess> = lams
            .into_iter()
            .filter(|l| l.norm() >= zero_tol && l.im.abs() > 1e-9 * l.norm())
            .filter(|l| self.isotropic || l.im > 0.0)
            .map(|l| Guess {
                lambda: c64::new(l.re, l.im.abs()),
                whirl: self.isotropic.then_some(if l.im > 0.0 {
                    Whirl::Forward
                } else {
                    Whirl::Backward
                }),
            })
            .collect();
        out.sort_by(|a, b| a.lambda.im.total_cmp(&b.lambda.im));
        Ok(out)
    }

    /// True when the basis holds every plane mode (the reduction is exact).
    pub(crate) fn is_complete(&self) -> bool {
        self.complete
    }

    /// True when the rotor is conservative (undamped, symmetric supports).
    pub(crate) fn is_conservative(&self) -> bool {
        self.conservative.is_some()
    }

    fn solve_conservative(
        &self,
        cons: &Conservative,
        speed: f64,
        shapes: bool,
    ) -> Result<SpeedModes, ModalError> {
        let roots = cons.roots(speed)?;
        Ok(self.classify(
            speed,
            shapes,
            roots.len(),
            |e| c64::new(0.0, roots[e].omega),
            |e| roots[e].eta.clone(),
        ))
    }
}
