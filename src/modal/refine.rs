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
//! solve's estimate (truncation error ~1e-6), so 2-4 factorisations of the banded `Q` a root
//! (2 on the full complex form, whose second step is accepted without confirming it).
//! The start vector is one inverse-iteration step `Q(λ₀)⁻¹ b` from a fixed vector `b`.
//!
//! The forms of `Q` and the method itself are in `pencil.rs`: the conservative forms (real
//! symmetric plane form, Hermitian form of both planes) by banded `L D Lᵀ` / `L D Lᴴ`; a grown
//! factorisation falls back to the full complex form (band LU with partial pivoting).
//!
//! A refinement is accepted only when it stays closer to its estimate than half the distance to
//! the nearest other estimate (it did not jump to a neighbouring root); otherwise the estimate is
//! kept and the root is marked `refined: false`. With a complete basis the reduction is exact and
//! no refinement is made.

use super::basis::ModalError;
use super::partial::start_seeded;
use super::pencil::{
    accepted_step_for_gap, newton_accepting, whirl_of, FullPencil, HermPencil, Hermitian, SymPencil,
};
use super::solver::{Guess, ReducedRotor, Whirl};
use crate::fe::{DynamicStiffness, FeModel};
use faer::c64;
use std::cell::OnceCell;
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
        let mut refiner = Refiner::new(self, model)?;
        refiner.set_speed(speed_rad_s);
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

/// A refined root with its vector in the conservative form (for continuation), if it has one.
pub(crate) type Seeded = (Root, Option<Vec<c64>>);

/// The forms of `Q` of one rotor, set to one speed at a time.
pub(crate) struct Refiner<'a> {
    model: &'a FeModel,
    pub sym: Option<Hermitian>,
    /// The full complex form at this speed, built when first needed (None: not buildable).
    full: OnceCell<Option<FullPencil>>,
    speed: f64,
}

impl<'a> Refiner<'a> {
    /// The forms of `model` (the model `reduced` was reduced from), at rest.
    pub fn new(reduced: &ReducedRotor, model: &'a FeModel) -> Result<Self, ModalError> {
        let sym = match (reduced.is_conservative(), reduced.is_isotropic()) {
            (false, _) => None,
            (true, true) => Some(Hermitian::Plane(SymPencil::new(model))),
            (true, false) => Some(Hermitian::Both(
                HermPencil::new(model).map_err(ModalError::Harmonic)?,
            )),
        };
        Ok(Self {
            model,
            sym,
            full: OnceCell::new(),
            speed: 0.0,
        })
    }

    /// Moves every form to spin `speed_rad_s`.
    pub fn set_speed(&mut self, speed_rad_s: f64) {
        self.speed = speed_rad_s;
        if let Some(p) = &mut self.sym {
            p.set_speed(speed_rad_s);
        }
        self.full = OnceCell::new();
    }

    fn full(&self) -> Option<&FullPencil> {
        self.full
            .get_or_init(|| {
                DynamicStiffness::new(self.model, self.speed)
                    .ok()
                    .map(FullPencil::new)
            })
            .as_ref()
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
            if let Some(r) = self.refine_sym(w0, start(p.n()), reach) {
                return r;
            }
        }
        let Some(full) = self.full() else {
            return (root(g.lambda, g.whirl, false), None);
        };
        let mut x = start(self.model.n_dof());
        let mut u = x.clone();
        // The nearest other estimate is 2 reach away: a step past the first below
        // `accepted_step_for_gap` is taken as converged without the confirming factorisation
        // (2 factorisations a root instead of 3-4). On this non-Hermitian form the error after
        // it is not the Hermitian `(|λ|/gap) δ²` bound; its size against the fully converged
        // roots is in BENCHMARKS.md (modal and Campbell passes).
        let accept = accepted_step_for_gap(2.0 * reach, g.lambda.norm());
        match newton_accepting(full, g.lambda, &mut x, &mut u, accept, 1) {
            Some(l) if (l - g.lambda).norm() <= reach => (
                root(c64::new(l.re, l.im.abs()), Some(whirl_of(&x)), true),
                None,
            ),
            _ => (root(g.lambda, g.whirl, false), None),
        }
    }

    /// Newton in the conservative form from the signed frequency `w0` and start vector `x`;
    /// None when it fails or moves further than `reach`.
    pub fn refine_sym(&self, w0: f64, x: Vec<c64>, reach: f64) -> Option<Seeded> {
        self.refine_sym_accepting(w0, x, reach, 0.0)
    }

    /// As [`Refiner::refine_sym`], accepting a relative step of at most `accept` as converged
    /// (`pencil::newton_accepting`).
    pub fn refine_sym_accepting(
        &self,
        w0: f64,
        mut x: Vec<c64>,
        reach: f64,
        accept: f64,
    ) -> Option<Seeded> {
        let p = self.sym.as_ref()?;
        let w = p.newton(w0, &mut x, accept)?;
        ((w - w0).abs() <= reach).then(|| {
            let whirl = p.whirl(&x, w);
            (root(c64::new(0.0, w.abs()), Some(whirl), true), Some(x))
        })
    }
}

/// The fixed start vector of a seeded refinement.
fn start(n: usize) -> Vec<c64> {
    start_seeded(n, 1, 7)
        .col(0)
        .iter()
        .map(|&v| c64::new(v, 0.0))
        .collect()
}
