//! The roots of the full FE model: eigenvalues of the reduced rotor (no eigenvectors) refined by
//! Newton's method on the banded matrices of the whole model, so that their accuracy is that of
//! the full model, not of the truncated basis.
//!
//! The quadratic eigenproblem `Q(λ) x = 0`, `Q(λ) = K + λ (C + Ω G) + λ² M`, with the
//! normalisation `wᴴ x = 1`, has the Newton step (Ruhe's nonlinear inverse iteration)
//!
//! ```text
//! Q(λ_k) u = Q'(λ_k) x_k,    λ_{k+1} = λ_k − 1 / (wᴴ u),    x_{k+1} = u / (wᴴ u),
//! ```
//!
//! `Q'(λ) = 2 λ M + C + Ω G`, `w = x_k / |x_k|²`: quadratic convergence from the reduced
//! solve's estimate (truncation error ~1e-6), so 2-4 factorisations of the banded `Q` a root.
//! The start vector is one inverse-iteration step `Q(λ₀)⁻¹ b` from a fixed vector `b`.
//!
//! Two forms of `Q`:
//! - *isotropic and conservative* (no damping, `kxx = kyy`, `kxy = kyx = 0`): with `w = x + i y`
//!   and `λ = i ω`, `Q_p(ω) = K_p + K_s + ω Ω G_p − ω² M_p` is real symmetric on the plane band
//!   (2 DOF per node, half-bandwidth 3); `ω > 0` forward, `ω < 0` backward whirl. Factored by the
//!   banded `L D Lᵀ` of `linalg/band.rs`; a grown factorisation falls back to the full form;
//! - *otherwise*: the complex band of the 4-DOF-per-node model (`fe::DynamicStiffness`, band LU
//!   with partial pivoting); the whirl follows from the refined vector's circular parts.
//!
//! A refinement is accepted only when it stays closer to its estimate than half the distance to
//! the nearest other estimate (it did not jump to a neighbouring root); otherwise the estimate is
//! kept and the root is marked `refined: false`. With a complete basis the reduction is exact and
//! no refinement is made.

use super::basis::ModalError;
use super::partial::start_seeded;
use super::solver::{Guess, ReducedRotor, Whirl};
use crate::fe::{BandLu, DynamicStiffness, FeModel};
use crate::linalg::band::{BandLdlt, SymBand};
use faer::{c64, Mat};
use std::f64::consts::PI;

/// A root of the rotating rotor, eigenvalue only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// `λ = σ + i ω_d`, `ω_d > 0`, rad/s.
    pub eigenvalue: c64,
    /// `ω_d / 2π`, Hz.
    pub frequency_hz: f64,
    /// `−σ / |λ|`.
    pub damping_ratio: f64,
    /// None when no vector was computed (an exact reduction of an anisotropic rotor).
    pub whirl: Option<Whirl>,
    /// Refined on the full model (or exact by a complete basis).
    pub exact: bool,
}

/// Relative Newton step at which a root counts as converged: the method converges
/// quadratically, so the error after a step of `δ` is of order `δ²`, far below round-off.
const TOL: f64 = 1e-11;
/// Accepted at the step limit when the last step is below this.
const LOOSE_TOL: f64 = 1e-10;
const MAX_STEPS: usize = 12;
/// Above this growth the plane `L D Lᵀ` is not trusted for the solve.
const MAX_GROWTH: f64 = 1e8;
/// Above this growth an inertia count is not trusted (as in `basis.rs`).
const COUNT_GROWTH: f64 = 1e6;

/// Why a factorisation of `Q` was not used.
enum Breakdown {
    /// Singular to working precision: `λ` is a root.
    Singular,
    /// Unstable (grown) factorisation or non-finite input.
    Unreliable,
}

/// What Newton's method needs of a form of `Q`.
trait Pencil {
    type T: Copy;
    type Factor;
    fn factor(&self, l: Self::T) -> Result<Self::Factor, Breakdown>;
    fn solve(&self, f: &Self::Factor, x: &mut [Self::T]);
    fn derivative_mul(&self, l: Self::T, x: &[Self::T]) -> Vec<Self::T>;
    fn dot(a: &[Self::T], b: &[Self::T]) -> Self::T;
    fn norm(a: &[Self::T]) -> f64;
    fn abs(v: Self::T) -> f64;
    fn scale(a: &mut [Self::T], s: Self::T);
    fn inv(v: Self::T) -> Self::T;
    fn sub(a: Self::T, b: Self::T) -> Self::T;
    fn real(v: f64) -> Self::T;
    fn scale_value(v: Self::T, s: f64) -> Self::T;
}

/// A conservative rotor's `Q(ω) = K + ω G − ω² M` at `λ = i ω`, real symmetric banded (`G`
/// includes the spin): the isotropic plane form, or the real form `[[Re, −Im], [Im, Re]]` of the
/// Hermitian `K − ω² M + i ω Ω G` of both planes (DOF interleaved, every root twice).
pub(crate) struct SymPencil {
    k: SymBand,
    g: SymBand,
    m: SymBand,
    /// Each root counted this many times by the inertia (2 in the real form).
    multiplicity: usize,
    /// Real form: `(re, im)` per global DOF.
    real_form: bool,
}

impl SymPencil {
    /// The isotropic plane form (`ω < 0`: backward whirl).
    fn plane(model: &FeModel, speed: f64) -> Self {
        let mut g = SymBand::zeros(model.gp.n(), model.gp.kd());
        g.add_scaled(speed, &model.gp);
        Self {
            k: model.plane_stiffness(),
            g,
            m: model.mp.clone(),
            multiplicity: 1,
            real_form: false,
        }
    }

    /// The real form of both planes from the full model's bands (undamped, symmetric supports).
    fn both_planes(full: &DynamicStiffness) -> Self {
        let n = full.n_dof();
        let kd = 2 * full.bandwidth().0 + 1;
        let band = || SymBand::zeros(2 * n, kd.min(2 * n - 1));
        let (mut k, mut g, mut m) = (band(), band(), band());
        for i in 0..n {
            for j in i.saturating_sub(full.bandwidth().0)..=i {
                let (kv, mv, gv) = full.parts(i, j);
                for (dst, v) in [(&mut k, kv), (&mut m, mv)] {
                    if v != 0.0 {
                        dst.add(2 * i, 2 * j, v);
                        dst.add(2 * i + 1, 2 * j + 1, v);
                    }
                }
                if i > j && gv != 0.0 {
                    g.add(2 * i, 2 * j + 1, -gv);
                    g.add(2 * i + 1, 2 * j, gv);
                }
            }
        }
        Self {
            k,
            g,
            m,
            multiplicity: 2,
            real_form: true,
        }
    }

    fn at(&self, w: f64) -> SymBand {
        let mut q = self.k.clone();
        q.add_scaled(w, &self.g);
        q.add_scaled(-w * w, &self.m);
        q
    }

    /// Roots in `(0, ω)` (plane form: of the whirl direction of the sign of `ω`, by `|ω|`), by
    /// the inertia of `Q(ω)`; None when the factorisation grew too much to be trusted.
    pub fn count_below(&self, w: f64) -> Option<usize> {
        let f = self.at(w).ldlt_shifted(0.0, None);
        (f.growth() < COUNT_GROWTH).then(|| f.negative_pivots() / self.multiplicity)
    }

    /// True in the real form of both planes (frequencies positive, whirl from the vector).
    pub fn is_real_form(&self) -> bool {
        self.real_form
    }

    /// The whirl of a vector of this form.
    fn whirl(&self, x: &[f64], w: f64) -> Whirl {
        if !self.real_form {
            return if w > 0.0 {
                Whirl::Forward
            } else {
                Whirl::Backward
            };
        }
        let z: Vec<c64> = (0..x.len() / 2)
            .map(|a| c64::new(x[2 * a], x[2 * a + 1]))
            .collect();
        whirl_of(&z)
    }
}

/// Forward when `Σ|x + i y|² ≥ Σ|x − i y|²` over the nodes' translations (global layout).
fn whirl_of(x: &[c64]) -> Whirl {
    let i = c64::new(0.0, 1.0);
    let (mut fwd, mut bwd) = (0.0, 0.0);
    for node in 0..x.len() / 4 {
        let (xv, yv) = (x[4 * node], x[4 * node + 1]);
        fwd += (xv + i * yv).norm_sqr();
        bwd += (xv - i * yv).norm_sqr();
    }
    if fwd >= bwd {
        Whirl::Forward
    } else {
        Whirl::Backward
    }
}

impl Pencil for SymPencil {
    type T = f64;
    type Factor = BandLdlt;
    fn factor(&self, w: f64) -> Result<BandLdlt, Breakdown> {
        let f = self.at(w).ldlt_shifted(0.0, None);
        if f.growth() >= MAX_GROWTH {
            Err(Breakdown::Unreliable)
        } else if f.is_singular() {
            Err(Breakdown::Singular)
        } else {
            Ok(f)
        }
    }
    fn solve(&self, f: &BandLdlt, x: &mut [f64]) {
        let mut m = Mat::from_fn(x.len(), 1, |i, _| x[i]);
        f.solve_in_place(&mut m);
        for (i, v) in x.iter_mut().enumerate() {
            *v = m[(i, 0)];
        }
    }
    fn derivative_mul(&self, w: f64, x: &[f64]) -> Vec<f64> {
        let xm = Mat::from_fn(x.len(), 1, |i, _| x[i]);
        let (gx, mx) = (self.g.mul(&xm), self.m.mul(&xm));
        (0..x.len())
            .map(|i| gx[(i, 0)] - 2.0 * w * mx[(i, 0)])
            .collect()
    }
    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }
    fn norm(a: &[f64]) -> f64 {
        Self::dot(a, a).sqrt()
    }
    fn abs(v: f64) -> f64 {
        v.abs()
    }
    fn scale(a: &mut [f64], s: f64) {
        a.iter_mut().for_each(|v| *v *= s);
    }
    fn inv(v: f64) -> f64 {
        1.0 / v
    }
    fn sub(a: f64, b: f64) -> f64 {
        a - b
    }
    fn real(v: f64) -> f64 {
        v
    }
    fn scale_value(v: f64, s: f64) -> f64 {
        v * s
    }
}

/// The full complex form `Q(λ)` on the 4-DOF-per-node band.
struct FullPencil(DynamicStiffness);

impl Pencil for FullPencil {
    type T = c64;
    type Factor = BandLu;
    fn factor(&self, l: c64) -> Result<BandLu, Breakdown> {
        let mut lu = BandLu::default();
        match self.0.factor_pencil_into(l, &mut lu) {
            Ok(()) => Ok(lu),
            Err(crate::fe::HarmonicError::Singular { .. }) => Err(Breakdown::Singular),
            Err(_) => Err(Breakdown::Unreliable),
        }
    }
    fn solve(&self, f: &BandLu, x: &mut [c64]) {
        f.solve_in_place(x);
    }
    fn derivative_mul(&self, l: c64, x: &[c64]) -> Vec<c64> {
        self.0.pencil_derivative_mul(l, x)
    }
    fn dot(a: &[c64], b: &[c64]) -> c64 {
        a.iter()
            .zip(b)
            .fold(c64::new(0.0, 0.0), |s, (x, y)| s + x.conj() * y)
    }
    fn norm(a: &[c64]) -> f64 {
        a.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
    }
    fn abs(v: c64) -> f64 {
        v.norm()
    }
    fn scale(a: &mut [c64], s: c64) {
        a.iter_mut().for_each(|v| *v *= s);
    }
    fn inv(v: c64) -> c64 {
        c64::new(1.0, 0.0) / v
    }
    fn sub(a: c64, b: c64) -> c64 {
        a - b
    }
    fn real(v: f64) -> c64 {
        c64::new(v, 0.0)
    }
    fn scale_value(v: c64, s: f64) -> c64 {
        v * s
    }
}

/// Newton's method from `l0` (module doc); None when it fails to converge or a solve breaks down.
fn newton<P: Pencil>(p: &P, l0: P::T, start: Vec<P::T>) -> Option<(P::T, Vec<P::T>)> {
    // An estimate that is a root to working precision (a complete basis) is moved off it by
    // 1e-8 relative, so that the start vector can be computed.
    let (l0, mut f) = match p.factor(l0) {
        Ok(f) => (l0, f),
        Err(Breakdown::Singular) => {
            let l = P::sub(l0, P::scale_value(l0, -1e-8));
            (l, p.factor(l).ok()?)
        }
        Err(Breakdown::Unreliable) => return None,
    };
    let mut x = start;
    p.solve(&f, &mut x);
    let mut l = l0;
    let mut last = f64::INFINITY;
    for _ in 0..MAX_STEPS {
        let nx = P::norm(&x);
        if !(nx.is_finite() && nx > 0.0) {
            return None;
        }
        P::scale(&mut x, P::real(1.0 / nx));
        let mut u = p.derivative_mul(l, &x);
        p.solve(&f, &mut u);
        let wu = P::dot(&x, &u);
        if !(P::abs(wu).is_finite() && P::abs(wu) > 0.0) {
            return None;
        }
        let dl = P::inv(wu);
        l = P::sub(l, dl);
        x = u;
        last = P::abs(dl) / P::abs(l).max(f64::MIN_POSITIVE);
        if last <= TOL {
            return Some((l, x));
        }
        match p.factor(l) {
            Ok(next) => f = next,
            // Q(λ) singular to working precision: λ is a root.
            Err(Breakdown::Singular) => return Some((l, x)),
            Err(Breakdown::Unreliable) => return None,
        }
    }
    (last <= LOOSE_TOL).then_some((l, x))
}

impl ReducedRotor {
    /// The `count` lowest oscillating roots at spin `speed_rad_s` with a frequency at or above
    /// `min_frequency_hz`, eigenvalues only: the reduced rotor's estimates refined on the full
    /// model (module doc). `model` must be the one this rotor was reduced from.
    pub fn roots(
        &self,
        model: &FeModel,
        speed_rad_s: f64,
        count: usize,
        min_frequency_hz: f64,
    ) -> Result<Vec<Root>, ModalError> {
        let refiner = Refiner::new(self, model, speed_rad_s)?;
        Ok(refiner
            .seed(self, count, min_frequency_hz, false)?
            .into_iter()
            .map(|(r, _)| r)
            .collect())
    }
}

pub(crate) fn root(lambda: c64, whirl: Option<Whirl>, exact: bool) -> Root {
    Root {
        eigenvalue: lambda,
        frequency_hz: lambda.im / (2.0 * PI),
        damping_ratio: Some(-lambda.re / lambda.norm())
            .filter(|z| z.abs() > 1e-12)
            .unwrap_or(0.0),
        whirl,
        exact,
    }
}

/// A refined root with its vector in the symmetric form (for continuation), if it has one.
pub(crate) type Seeded = (Root, Option<Vec<f64>>);

/// The forms of `Q` at one speed.
pub(crate) struct Refiner {
    pub sym: Option<SymPencil>,
    full: FullPencil,
    speed: f64,
}

impl Refiner {
    pub fn new(reduced: &ReducedRotor, model: &FeModel, speed: f64) -> Result<Self, ModalError> {
        let full =
            DynamicStiffness::new(model, speed).map_err(|e| ModalError::Invalid(e.to_string()))?;
        let sym = match (reduced.is_conservative(), reduced.is_isotropic()) {
            (false, _) => None,
            (true, true) => Some(SymPencil::plane(model, speed)),
            (true, false) => Some(SymPencil::both_planes(&full)),
        };
        Ok(Self {
            sym,
            full: FullPencil(full),
            speed,
        })
    }

    /// The `count` lowest roots at or above `min_frequency_hz` from the reduced rotor's
    /// estimates, ascending: refined unless the basis is complete and no vector is wanted.
    pub fn seed(
        &self,
        reduced: &ReducedRotor,
        count: usize,
        min_frequency_hz: f64,
        vectors: bool,
    ) -> Result<Vec<Seeded>, ModalError> {
        let guesses = reduced.root_guesses(self.speed)?;
        // Two spare estimates: refined roots may reorder across the cut-offs.
        let lo = guesses.partition_point(|g| g.lambda.im < 2.0 * PI * min_frequency_hz * 0.999);
        let hi = (lo + count + 2).min(guesses.len());
        let mut out: Vec<Seeded> = (lo..hi)
            .map(|i| {
                if reduced.is_complete() && (!vectors || self.sym.is_none()) {
                    (root(guesses[i].lambda, guesses[i].whirl, true), None)
                } else {
                    self.refine(&guesses, i)
                }
            })
            .collect();
        out.retain(|r| r.0.frequency_hz >= min_frequency_hz);
        out.sort_by(|a, b| a.0.frequency_hz.total_cmp(&b.0.frequency_hz));
        out.truncate(count);
        Ok(out)
    }

    /// Refines estimate `i` of `guesses` (ascending in frequency).
    fn refine(&self, guesses: &[Guess], i: usize) -> Seeded {
        let g = guesses[i];
        // Half the distance to the nearest other estimate of the same form.
        let signed = |g: &Guess| match g.whirl {
            Some(Whirl::Backward) => c64::new(g.lambda.re, -g.lambda.im),
            _ => g.lambda,
        };
        let reach = 0.5
            * guesses
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, h)| (signed(h) - signed(&g)).norm())
                .fold(f64::INFINITY, f64::min);
        if let Some(p) = &self.sym {
            let w0 = signed(&g).im;
            let b = start_seeded(p.k.n(), 1, 7).col(0).iter().copied().collect();
            if let Some(r) = self.refine_sym(w0, b, reach) {
                return r;
            }
        }
        let n = self.full.0.n_dof();
        let b: Vec<c64> = start_seeded(n, 1, 7)
            .col(0)
            .iter()
            .map(|&v| c64::new(v, 0.0))
            .collect();
        match newton(&self.full, g.lambda, b) {
            Some((l, x)) if (l - g.lambda).norm() <= reach => (
                root(c64::new(l.re, l.im.abs()), Some(whirl_of(&x)), true),
                None,
            ),
            _ => (root(g.lambda, g.whirl, false), None),
        }
    }

    /// Newton in the symmetric form from `w0` and start vector `b`; None when it fails or moves
    /// further than `reach`.
    pub fn refine_sym(&self, w0: f64, b: Vec<f64>, reach: f64) -> Option<Seeded> {
        let p = self.sym.as_ref()?;
        let (w, x) = newton(p, w0, b)?;
        ((w - w0).abs() <= reach).then(|| {
            let whirl = p.whirl(&x, w);
            (root(c64::new(0.0, w.abs()), Some(whirl), true), Some(x))
        })
    }
}
