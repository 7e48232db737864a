//! The forms of the rotor's dynamic stiffness `Q(λ) = K + λ (C + Ω G) + λ² M` that Newton's
//! method (`refine.rs`) factors, and the method itself.
//!
//! - *isotropic and conservative*: with `w = x + i y` and `λ = i ω`,
//!   `Q_p(ω) = K_p + K_s + ω Ω G_p − ω² M_p` is real symmetric on the plane band (2 DOF per node,
//!   half-bandwidth 3); `ω > 0` forward, `ω < 0` backward whirl ([`SymPencil`], banded `L D Lᵀ`);
//! - *anisotropic and conservative*: `Q(ω) = K − ω² M + i ω Ω G` is Hermitian on the
//!   4-DOF-per-node band ([`HermPencil`], banded `L D Lᴴ` of `linalg/herm_band.rs`); its
//!   frequencies are positive, the whirl follows from the vector;
//! - *otherwise*: the complex band of the full model (`fe::DynamicStiffness`, band LU with
//!   partial pivoting, [`FullPencil`]).
//!
//! In the two conservative forms the inertia of `Q(ω)` counts the roots below `ω`
//! (`continuation.rs`). Every form keeps its factorisation in a workspace reused from one
//! factorisation to the next, so Newton's inner loop allocates nothing.
//!
//! Newton's step (Ruhe's nonlinear inverse iteration), with `w = x_k / |x_k|²`:
//! `Q(λ_k) u = Q'(λ_k) x_k`, `λ_{k+1} = λ_k − 1 / (wᴴ u)`, `x_{k+1} = u / (wᴴ u)`,
//! `Q'(λ) = 2 λ M + C + Ω G`: quadratic convergence.

use super::solver::Whirl;
use crate::fe::{BandLu, DynamicStiffness, FeModel};
use crate::linalg::band::{BandLdlt, SymBand};
use crate::linalg::herm_band::{hermitian_band_mul, HermLdlt};
use crate::linalg::inertia::Inertia;
use faer::c64;
use std::cell::RefCell;

/// Relative Newton step at which a root counts as converged: the method converges
/// quadratically, so the error after a step of `δ` is of order `δ²`, far below round-off.
const TOL: f64 = 1e-11;
/// Accepted at the step limit when the last step is below this.
const LOOSE_TOL: f64 = 1e-10;
const MAX_STEPS: usize = 12;
/// Why a factorisation of `Q` was not used: singular to working precision (`λ` is a root), or
/// grown or fed non-finite input (`linalg::inertia`).
pub(crate) use crate::linalg::inertia::Breakdown;

/// The arithmetic Newton's method needs of the scalars of a form: `f64` (the plane form) or
/// `c64`.
pub(crate) trait Scalar:
    Copy + std::ops::Sub<Output = Self> + std::ops::Mul<f64, Output = Self>
{
    /// `aᴴ b`.
    fn dot(a: &[Self], b: &[Self]) -> Self;
    fn abs(v: Self) -> f64;
    /// `a ← s a`.
    fn scale(a: &mut [Self], s: f64);
    /// `√|aᴴ a|`.
    fn norm(a: &[Self]) -> f64 {
        Self::abs(Self::dot(a, a)).sqrt()
    }
}

impl Scalar for f64 {
    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }
    fn abs(v: f64) -> f64 {
        v.abs()
    }
    fn scale(a: &mut [f64], s: f64) {
        a.iter_mut().for_each(|v| *v *= s);
    }
}

impl Scalar for c64 {
    fn dot(a: &[c64], b: &[c64]) -> c64 {
        a.iter()
            .zip(b)
            .fold(c64::new(0.0, 0.0), |s, (x, y)| s + x.conj() * y)
    }
    fn abs(v: c64) -> f64 {
        v.norm()
    }
    fn scale(a: &mut [c64], s: f64) {
        a.iter_mut().for_each(|v| *v *= s);
    }
}

/// What Newton's method needs of a form of `Q`; the factorisation lives in the form.
pub(crate) trait Pencil {
    type T: Scalar;
    fn n(&self) -> usize;
    /// Factors `Q(l)` into the form's workspace.
    fn factor(&self, l: Self::T) -> Result<(), Breakdown>;
    /// `x ← Q(l)⁻¹ x` with the last factorisation.
    fn solve(&self, x: &mut [Self::T]);
    /// `y ← Q'(l) x`.
    fn derivative_mul(&self, l: Self::T, x: &[Self::T], y: &mut [Self::T]);
    /// The Newton correction `1 / v` of `v = wᴴ u`.
    fn inv(v: Self::T) -> Self::T;
}

/// Newton's method from `l0` and the start vector in `x` (module doc); on success the root,
/// with its vector in `x`. `u` is scratch of the same length. None when it does not converge
/// or a factorisation breaks down.
pub(crate) fn newton<P: Pencil>(p: &P, l0: P::T, x: &mut [P::T], u: &mut [P::T]) -> Option<P::T> {
    newton_accepting(p, l0, x, u, 0.0, 0)
}

/// Relative error of a root accepted without its confirming factorisation.
pub(crate) const ACCEPT_ERROR: f64 = 1e-12;

/// The relative step `δ` accepted for a root `λ` at distance `gap` from the nearest other root:
/// the error after it, about `(|λ| / gap) δ²` (quadratic convergence), is at most
/// [`ACCEPT_ERROR`]: `δ = √(ACCEPT_ERROR gap / |λ|)`, at most 1e-6; 0 (never) for `gap ≤ 0`.
pub(crate) fn accepted_step_for_gap(gap: f64, lambda_abs: f64) -> f64 {
    if gap > 0.0 && lambda_abs > 0.0 {
        (ACCEPT_ERROR * gap / lambda_abs).sqrt().min(1e-6)
    } else {
        0.0
    }
}

/// As [`newton`], also accepting the value after a relative step of at most `accept`, without
/// the factorisation that would confirm it: convergence is quadratic, so after a step of `δ`
/// (relative) the error is about `(|λ| / gap) δ²`, `gap` the distance to the nearest other
/// root; a caller that knows the gap sets `accept = √(ε_target gap / |λ|)`.
/// The rule applies from step `first` on (0: the first step; 1 when the start vector comes from
/// a plain inverse-iteration step, not yet in the quadratic regime).
pub(crate) fn newton_accepting<T: Scalar, P: Pencil<T = T>>(
    p: &P,
    l0: T,
    x: &mut [T],
    u: &mut [T],
    accept: f64,
    first: usize,
) -> Option<T> {
    // An estimate that is a root to working precision (a complete basis) is moved off it by
    // 1e-8 relative, so that the start vector can be computed.
    let l0 = match p.factor(l0) {
        Ok(()) => l0,
        Err(Breakdown::Singular) => {
            let l = l0 - l0 * -1e-8;
            p.factor(l).ok()?;
            l
        }
        Err(Breakdown::Unreliable) => return None,
    };
    p.solve(x);
    let mut l = l0;
    let mut last = f64::INFINITY;
    for step in 0..MAX_STEPS {
        let nx = T::norm(x);
        if !(nx.is_finite() && nx > 0.0) {
            return None;
        }
        T::scale(x, 1.0 / nx);
        p.derivative_mul(l, x, u);
        p.solve(u);
        let wu = T::dot(x, u);
        if !(T::abs(wu).is_finite() && T::abs(wu) > 0.0) {
            return None;
        }
        let dl = P::inv(wu);
        l = l - dl;
        x.copy_from_slice(u);
        last = T::abs(dl) / T::abs(l).max(f64::MIN_POSITIVE);
        if last <= TOL || (step >= first && last <= accept) {
            return Some(l);
        }
        match p.factor(l) {
            Ok(()) => {}
            // Q(λ) singular to working precision: λ is a root.
            Err(Breakdown::Singular) => return Some(l),
            Err(Breakdown::Unreliable) => return None,
        }
    }
    (last <= LOOSE_TOL).then_some(l)
}

/// The isotropic conservative rotor's plane form `Q_p(ω) = K + ω Ω G_p − ω² M` (module doc).
pub(crate) struct SymPencil {
    k: SymBand,
    /// `G_p` per unit spin.
    g: SymBand,
    m: SymBand,
    spin: f64,
    ws: RefCell<(BandLdlt, Vec<f64>)>,
}

impl SymPencil {
    pub fn new(model: &FeModel) -> Self {
        Self {
            k: model.plane_stiffness(),
            g: model.gp.clone(),
            m: model.mp.clone(),
            spin: 0.0,
            ws: RefCell::new((BandLdlt::workspace(), vec![0.0; model.mp.n()])),
        }
    }

    /// Roots in `(0, |ω|)` of the whirl direction of the sign of `ω`, by the inertia of
    /// `Q_p(ω)`; None when the factorisation grew too much to be trusted.
    pub fn count_below(&self, w: f64) -> Option<usize> {
        self.factor_raw(w);
        let ws = self.ws.borrow();
        ws.0.trusted_count()
    }

    fn factor_raw(&self, w: f64) {
        let mut ws = self.ws.borrow_mut();
        ws.0.factor_combination(&[(1.0, &self.k), (w * self.spin, &self.g), (-w * w, &self.m)]);
    }
}

impl Pencil for SymPencil {
    type T = f64;
    fn n(&self) -> usize {
        self.k.n()
    }
    fn factor(&self, w: f64) -> Result<(), Breakdown> {
        self.factor_raw(w);
        self.ws.borrow().0.usable()
    }
    fn solve(&self, x: &mut [f64]) {
        self.ws.borrow().0.solve_slice(x);
    }
    fn derivative_mul(&self, w: f64, x: &[f64], y: &mut [f64]) {
        // Q' = Ω G_p − 2 ω M.
        let mut ws = self.ws.borrow_mut();
        let mx = &mut ws.1;
        self.g.mul_into(x, y);
        self.m.mul_into(x, mx);
        for (y, m) in y.iter_mut().zip(mx.iter()) {
            *y = self.spin * *y - 2.0 * w * m;
        }
    }
    fn inv(v: f64) -> f64 {
        1.0 / v
    }
}

/// The anisotropic conservative rotor's Hermitian `Q(ω) = K − ω² M + i ω Ω G` on the
/// 4-DOF-per-node band (module doc), stored as the lower band by rows (`linalg/herm_band.rs`).
pub(crate) struct HermPencil {
    n: usize,
    kd: usize,
    k: Vec<f64>,
    m: Vec<f64>,
    /// `G_ij` per unit spin (`i > j`; zero on the diagonal).
    g: Vec<f64>,
    spin: f64,
    ws: RefCell<HermLdlt>,
    /// Scratch for the band of `Q'(ω)`.
    dq: RefCell<Vec<c64>>,
}

impl HermPencil {
    /// From the full model's bands (undamped supports: `C = 0`).
    pub fn new(model: &FeModel) -> Result<Self, crate::fe::HarmonicError> {
        let full = DynamicStiffness::new(model, 1.0)?;
        let (n, kd) = (full.n_dof(), full.bandwidth().0);
        let w = kd + 1;
        let (mut k, mut m, mut g) = (vec![0.0; n * w], vec![0.0; n * w], vec![0.0; n * w]);
        for i in 0..n {
            for j in i.saturating_sub(kd)..=i {
                let (kv, mv, gv) = full.parts(i, j);
                let p = i * w + (i - j);
                (k[p], m[p]) = (kv, mv);
                if i > j {
                    g[p] = gv;
                }
            }
        }
        Ok(Self {
            n,
            kd,
            k,
            m,
            g,
            spin: 0.0,
            ws: RefCell::new(HermLdlt::default()),
            dq: RefCell::new(Vec::new()),
        })
    }

    /// Roots in `(0, ω)`, by the inertia of `Q(ω)`; None when the factorisation grew too much.
    pub fn count_below(&self, w: f64) -> Option<usize> {
        self.factor_raw(w);
        let ws = self.ws.borrow();
        ws.trusted_count()
    }

    fn factor_raw(&self, w: f64) {
        let (w2, wg) = (w * w, w * self.spin);
        self.ws.borrow_mut().factor_with(self.n, self.kd, |f| {
            for (((f, k), m), g) in f.iter_mut().zip(&self.k).zip(&self.m).zip(&self.g) {
                *f = c64::new(k - w2 * m, wg * g);
            }
        });
    }
}

impl Pencil for HermPencil {
    type T = c64;
    fn n(&self) -> usize {
        self.n
    }
    fn factor(&self, w: c64) -> Result<(), Breakdown> {
        self.factor_raw(w.re);
        self.ws.borrow().usable()
    }
    fn solve(&self, x: &mut [c64]) {
        self.ws.borrow().solve_in_place(x);
    }
    fn derivative_mul(&self, w: c64, x: &[c64], y: &mut [c64]) {
        // Q'(ω) = −2 ω M + i Ω G (`G` zero on the diagonal), its lower band written into
        // scratch, then the Hermitian band product.
        let w = w.re;
        let mut dq = self.dq.borrow_mut();
        dq.resize(self.m.len(), c64::new(0.0, 0.0));
        for ((d, m), g) in dq.iter_mut().zip(&self.m).zip(&self.g) {
            *d = c64::new(-2.0 * w * m, self.spin * g);
        }
        hermitian_band_mul(self.n, self.kd, &dq, x, y);
    }
    fn inv(v: c64) -> c64 {
        // The frequency stays real: wᴴ u is real for a Hermitian Q (round-off aside).
        c64::new(1.0 / v.re, 0.0)
    }
}

/// The full complex form `Q(λ)` on the 4-DOF-per-node band, or, when `Q` does not couple the
/// planes ([`DynamicStiffness::split_planes`]: at rest, supports without cross terms), on each
/// plane's band: the same matrix, block diagonal, factored block by block.
pub(crate) struct FullPencil {
    n: usize,
    /// The whole band, or the x and y planes (plane `p`'s DOF `l` is global `2 l + p`).
    forms: Vec<(DynamicStiffness, RefCell<BandLu>)>,
    /// Gathered plane vectors.
    scratch: RefCell<(Vec<c64>, Vec<c64>)>,
}

impl FullPencil {
    pub fn new(d: DynamicStiffness) -> Self {
        let n = d.n_dof();
        let forms = match d.split_planes() {
            Some(planes) => planes.into_iter().collect(),
            None => vec![d],
        };
        Self {
            n,
            forms: forms
                .into_iter()
                .map(|f| (f, RefCell::new(BandLu::default())))
                .collect(),
            scratch: RefCell::new((Vec::new(), Vec::new())),
        }
    }

    /// Applies `op(form, lu, x_p, y_p)` to each form with `x` (and `y`) gathered to its DOF and
    /// `y` scattered back (`y = x`'s slot when only `x` is given).
    fn per_form(
        &self,
        x: &[c64],
        y: &mut [c64],
        op: impl Fn(&DynamicStiffness, &RefCell<BandLu>, &mut [c64], &mut [c64]),
    ) {
        if let [(d, lu)] = self.forms.as_slice() {
            let mut xs = x.to_vec();
            op(d, lu, &mut xs, y);
            return;
        }
        let mut guard = self.scratch.borrow_mut();
        let (xs, ys) = &mut *guard;
        let half = self.n / 2;
        xs.resize(half, c64::new(0.0, 0.0));
        ys.resize(half, c64::new(0.0, 0.0));
        for (p, (d, lu)) in self.forms.iter().enumerate() {
            for (l, v) in xs.iter_mut().enumerate() {
                *v = x[2 * l + p];
            }
            op(d, lu, xs, ys);
            for (l, v) in ys.iter().enumerate() {
                y[2 * l + p] = *v;
            }
        }
    }
}

impl Pencil for FullPencil {
    type T = c64;
    fn n(&self) -> usize {
        self.n
    }
    fn factor(&self, l: c64) -> Result<(), Breakdown> {
        let mut singular = false;
        for (d, lu) in &self.forms {
            match d.factor_pencil_into(l, &mut lu.borrow_mut()) {
                Ok(()) => {}
                Err(crate::fe::HarmonicError::Singular { .. }) => singular = true,
                Err(_) => return Err(Breakdown::Unreliable),
            }
        }
        if singular {
            Err(Breakdown::Singular)
        } else {
            Ok(())
        }
    }
    fn solve(&self, x: &mut [c64]) {
        if let [(_, lu)] = self.forms.as_slice() {
            lu.borrow().solve_in_place(x);
            return;
        }
        let b = x.to_vec();
        self.per_form(&b, x, |_, lu, xs, ys| {
            lu.borrow().solve_in_place(xs);
            ys.copy_from_slice(xs);
        });
    }
    fn derivative_mul(&self, l: c64, x: &[c64], y: &mut [c64]) {
        self.per_form(x, y, |d, _, xs, ys| {
            ys.copy_from_slice(&d.pencil_derivative_mul(l, xs));
        });
    }
    fn inv(v: c64) -> c64 {
        c64::new(1.0, 0.0) / v
    }
}

/// The conservative rotor's form of `Q(ω)` at `λ = i ω`, whose inertia counts the roots.
pub(crate) enum Hermitian {
    /// Isotropic: the plane form, signed frequencies (`ω < 0` backward).
    Plane(SymPencil),
    /// Anisotropic: the Hermitian form of both planes, positive frequencies.
    Both(HermPencil),
}

impl Hermitian {
    pub fn set_speed(&mut self, speed_rad_s: f64) {
        match self {
            Self::Plane(p) => p.spin = speed_rad_s,
            Self::Both(p) => p.spin = speed_rad_s,
        }
    }

    /// Length of this form's vectors.
    pub fn n(&self) -> usize {
        match self {
            Self::Plane(p) => p.n(),
            Self::Both(p) => p.n(),
        }
    }

    /// True for the form of both planes (frequencies positive, whirl from the vector).
    pub fn is_both_planes(&self) -> bool {
        matches!(self, Self::Both(_))
    }

    /// Roots in `(0, ω)` (plane form: of the whirl direction of the sign of `ω`, by `|ω|`).
    pub fn count_below(&self, w: f64) -> Option<usize> {
        match self {
            Self::Plane(p) => p.count_below(w),
            Self::Both(p) => p.count_below(w),
        }
    }

    /// Newton from the signed frequency `w0` and the start vector in `x` (a real vector in the
    /// plane form); the signed root, its vector in `x`. `accept`: as in [`newton_accepting`].
    pub fn newton(&self, w0: f64, x: &mut [c64], accept: f64) -> Option<f64> {
        match self {
            Self::Plane(p) => {
                let mut xr: Vec<f64> = x.iter().map(|v| v.re).collect();
                let mut u = vec![0.0; xr.len()];
                let w = newton_accepting(p, w0, &mut xr, &mut u, accept, 0)?;
                x.iter_mut()
                    .zip(&xr)
                    .for_each(|(v, &r)| *v = c64::new(r, 0.0));
                Some(w)
            }
            Self::Both(p) => {
                let mut u = vec![c64::new(0.0, 0.0); x.len()];
                newton_accepting(p, c64::new(w0, 0.0), x, &mut u, accept, 0).map(|w| w.re)
            }
        }
    }

    /// The whirl of a root of this form from its signed frequency and vector.
    pub fn whirl(&self, x: &[c64], w: f64) -> Whirl {
        match self {
            Self::Plane(_) if w > 0.0 => Whirl::Forward,
            Self::Plane(_) => Whirl::Backward,
            Self::Both(_) => whirl_of(x),
        }
    }
}

/// Forward when `Σ|x + i y|² ≥ Σ|x − i y|²` over the nodes' translations (global layout).
pub(crate) fn whirl_of(x: &[c64]) -> Whirl {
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
