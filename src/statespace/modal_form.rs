//! The modal (eigenvector) form of a state-space model, for frequency responses on long grids.
//!
//! With `H = V Λ V⁻¹` (the Hessenberg form's matrix, diagonalisable, `v_i` the columns of `V`,
//! `w_iᵀ` the rows of `V⁻¹`),
//!
//! ```text
//! C̃ (sI − H)⁻¹ B̃ + D = Σ_i (C̃ v_i) (w_iᵀ B̃) / (s − λ_i) + D,
//! ```
//!
//! which costs O(n p m) a frequency instead of the Hessenberg solve's O(n² m). The eigen-solve
//! (O(n³), several times the Hessenberg reduction) pays on grids of many frequencies only.
//!
//! Accuracy: the sum loses about `κ(V) = ‖V‖_F ‖V⁻¹‖_F` (columns of unit norm) times the
//! round-off of the Hessenberg solve (near a pole both amplify the round-off of `H` by about
//! `1/|s − λ_i|`). So the form is made only when every eigenpair is accurate (backward error
//! ≤ [`MAX_RESIDUAL`]) and `κ(V) ≤` [`MAX_CONDITION`] (a defective or
//! nearly defective `H`, e.g. a chain of delay registers at `z = 0`, has none), and a frequency
//! within [`NEAR_POLE`] `(max|H_ij| + |s|)` of an eigenvalue is left to the Hessenberg solve
//! (`evaluate` returns `Err(())` there), which flags the poles to working precision as before.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};

/// The largest eigenvector condition number `‖V‖_F ‖V⁻¹‖_F` (an upper bound of the 2-norm
/// one) for which the modal form is used.
pub(crate) const MAX_CONDITION: f64 = 1e6;

/// The largest backward error `‖H v − λ v‖ / ‖H‖_F` of an eigenpair (unit `v`) accepted: a few
/// hundred times the unit round-off.
pub(crate) const MAX_RESIDUAL: f64 = 1e-13;

/// A frequency with `|s − λ_i| ≤ NEAR_POLE (max|H_ij| + |s|)` is evaluated by the Hessenberg solve.
pub(crate) const NEAR_POLE: f64 = 1e-10;

/// `Λ`, `C̃ V` (row-major p×n) and `V⁻¹ B̃` (row-major n×m) of a system.
#[derive(Debug, Clone)]
pub(crate) struct ModalForm {
    m: usize,
    p: usize,
    lambda: Vec<c64>,
    cv: Vec<c64>,
    wb: Vec<c64>,
    d: Vec<f64>,
    h_max: f64,
}

/// Scratch space for [`ModalForm::evaluate`] (one per thread).
pub(crate) struct ModalWorkspace {
    t: Vec<c64>,
    /// The result, row-major p×m.
    g: Vec<c64>,
}

impl ModalForm {
    /// The modal form of `(H, B̃, C̃, D)` (row-major n×n, n×m, p×n, p×m), or `None` if the
    /// eigen-solve fails, `V` is worse conditioned than [`MAX_CONDITION`] or an eigenpair's backward
    /// error exceeds [`MAX_RESIDUAL`].
    pub(crate) fn new(
        (n, m, p): (usize, usize, usize),
        h: &[f64],
        b: &[f64],
        c: &[f64],
        d: &[f64],
        h_max: f64,
    ) -> Option<Self> {
        if n == 0 {
            return None;
        }
        let a = Mat::from_fn(n, n, |i, j| c64::new(h[i * n + j], 0.0));
        let evd = Mat::from_fn(n, n, |i, j| h[i * n + j]).eigen().ok()?;
        let lambda: Vec<c64> = (0..n).map(|k| evd.S()[k]).collect();
        let mut v = Mat::from_fn(n, n, |i, k| evd.U()[(i, k)]);
        crate::linalg::balance::unit_columns(&mut v);
        let h_f = a.norm_l2();
        let inaccurate = |v: &Mat<c64>, k: usize| {
            let r = residual(&a, lambda[k], v, k);
            r.is_nan() || r > MAX_RESIDUAL * h_f
        };
        let bad: Vec<usize> = (0..n).filter(|&k| inaccurate(&v, k)).collect();
        refine(&a, &lambda, &mut v, &bad, h_max);
        if bad.iter().any(|&k| inaccurate(&v, k)) {
            return None;
        }
        let inv = v.partial_piv_lu().inverse();
        let kappa = v.norm_l2() * inv.norm_l2();
        if !(kappa.is_finite() && kappa <= MAX_CONDITION) {
            return None;
        }
        let mut cv = vec![c64::new(0.0, 0.0); p * n];
        for r in 0..p {
            for k in 0..n {
                cv[r * n + k] = (0..n).map(|i| v[(i, k)] * c[r * n + i]).sum();
            }
        }
        let mut wb = vec![c64::new(0.0, 0.0); n * m];
        for k in 0..n {
            for j in 0..m {
                wb[k * m + j] = (0..n).map(|i| inv[(k, i)] * b[i * m + j]).sum();
            }
        }
        let finite = lambda.iter().chain(&cv).chain(&wb).all(|z| z.is_finite());
        finite.then(|| Self {
            m,
            p,
            lambda,
            cv,
            wb,
            d: d.to_vec(),
            h_max,
        })
    }

    pub(crate) fn workspace(&self) -> ModalWorkspace {
        ModalWorkspace {
            t: vec![c64::new(0.0, 0.0); self.lambda.len() * self.m],
            g: Vec::with_capacity(self.p * self.m),
        }
    }

    /// `Σ_i (C̃ v_i)(w_iᵀ B̃)/(s − λ_i) + D` (p×m); `Err(())` if `s` is within [`NEAR_POLE`] of
    /// an eigenvalue (the caller solves that frequency by the Hessenberg form instead), `Ok(None)`
    /// if the result overflows.
    #[allow(clippy::result_unit_err)]
    pub(crate) fn evaluate(&self, s: c64, ws: &mut ModalWorkspace) -> Result<Option<Mat<c64>>, ()> {
        let (n, m, p) = (self.lambda.len(), self.m, self.p);
        let tol = NEAR_POLE * (self.h_max + s.norm());
        for (k, &l) in self.lambda.iter().enumerate() {
            let gap = s - l;
            // |gap| ≥ max(|re|, |im|): the modulus is needed only when both are within `tol`.
            if gap.re.abs() <= tol && gap.im.abs() <= tol && gap.norm() <= tol {
                return Err(());
            }
            let r = gap.inv();
            for (t, &w) in ws.t[k * m..(k + 1) * m]
                .iter_mut()
                .zip(&self.wb[k * m..(k + 1) * m])
            {
                *t = w * r;
            }
        }
        // Row i of the result, `D_i + Σ_k (C̃V)_ik t_k`, summed over k in order for every column
        // at once (each entry's sum is the same sequence of operations).
        let g = &mut ws.g;
        g.clear();
        g.extend(self.d.iter().map(|&d| c64::new(d, 0.0)));
        for i in 0..p {
            let acc = &mut g[i * m..(i + 1) * m];
            for (k, &c) in self.cv[i * n..(i + 1) * n].iter().enumerate() {
                for (a, &t) in acc.iter_mut().zip(&ws.t[k * m..(k + 1) * m]) {
                    *a += c * t;
                }
            }
        }
        if !g.iter().all(|z| z.is_finite()) {
            return Ok(None);
        }
        Ok(Some(Mat::from_fn(p, m, |i, j| g[i * m + j])))
    }
}

/// `‖H v_k − λ v_k‖` (complex `H`).
fn residual(a: &Mat<c64>, lambda: c64, v: &Mat<c64>, k: usize) -> f64 {
    let x = v.col(k);
    let r = a * x - x * faer::Scale(lambda);
    r.norm_l2()
}

/// Improves the eigenvectors `bad` by two steps of inverse iteration, `(H − σ I) x = v_k` with
/// `σ` a relative `1e-10` off `λ_k` (one LU per distinct eigenvalue): for a repeated eigenvalue
/// each vector is projected onto the eigenspace, which keeps the vectors independent where
/// the eigen-solver's were (the condition number is checked after).
fn refine(a: &Mat<c64>, lambda: &[c64], v: &mut Mat<c64>, bad: &[usize], h_max: f64) {
    let n = a.nrows();
    let mut lu: Option<(c64, faer::linalg::solvers::PartialPivLu<c64>)> = None;
    for &k in bad {
        let l = lambda[k];
        let scale = l.norm() + h_max;
        if lu
            .as_ref()
            .is_none_or(|(c, _)| (*c - l).norm() > 1e-8 * scale)
        {
            let sigma = l + c64::new(1e-10 * scale, 1e-10 * scale);
            let shifted = Mat::from_fn(n, n, |i, j| {
                a[(i, j)] - if i == j { sigma } else { c64::new(0.0, 0.0) }
            });
            lu = Some((l, shifted.partial_piv_lu()));
        }
        let Some((_, f)) = lu.as_ref() else { return };
        let mut x = v.col(k).to_owned();
        for _ in 0..2 {
            x = f.solve(&x);
            let norm = x.norm_l2();
            if !(norm.is_finite() && norm > 0.0) {
                return;
            }
            x /= faer::Scale(c64::new(norm, 0.0));
        }
        v.col_mut(k).copy_from(&x);
    }
}

#[cfg(test)]
mod tests {
    use super::super::hessenberg::HessenbergForm;
    use super::super::model::StateSpace;
    use super::*;

    /// A reproducible pseudo-random number in (−1, 1).
    fn noise(k: usize) -> f64 {
        let x = (k as f64 * 12.9898 + 78.233).sin() * 43758.5453;
        2.0 * (x - x.floor()) - 1.0
    }

    /// Lightly damped oscillators (ζ 0.5-5 %, 10 Hz-5 kHz, each in the scaled form
    /// `[−ζω, ω; −ω, −ζω]` balancing gives a modal block) in a random basis, with an
    /// integrator-like slow pole: the kind of loop the design sweeps.
    fn oscillators(pairs: usize, m: usize, p: usize) -> StateSpace {
        let n = 2 * pairs + 1;
        let mut a0 = Mat::<f64>::zeros(n, n);
        for k in 0..pairs {
            let w = 2.0 * std::f64::consts::PI * 10.0 * 500f64.powf(k as f64 / pairs as f64);
            let z = 0.005 + 0.045 * (0.5 + 0.5 * noise(k));
            a0[(2 * k, 2 * k)] = -z * w;
            a0[(2 * k, 2 * k + 1)] = w;
            a0[(2 * k + 1, 2 * k)] = -w;
            a0[(2 * k + 1, 2 * k + 1)] = -z * w;
        }
        a0[(n - 1, n - 1)] = -1e-3;
        let t = Mat::from_fn(n, n, |i, j| {
            noise(7 * i + 13 * j + 1) + if i == j { 3.0 } else { 0.0 }
        });
        let t_inv = t.partial_piv_lu().inverse();
        let a = &t * &a0 * &t_inv;
        let b = Mat::from_fn(n, m, |i, j| noise(101 + i * m + j));
        let c = Mat::from_fn(p, n, |i, j| noise(303 + i * n + j));
        let d = Mat::from_fn(p, m, |i, j| 0.1 * noise(505 + i * m + j));
        StateSpace::new(a, b, c, d, None).unwrap()
    }

    fn max_rel(a: &Mat<c64>, b: &Mat<c64>) -> f64 {
        let scale = b.norm_l2();
        (a - b).norm_l2() / scale
    }

    /// The modal sum equals the Hessenberg solve (backward stable) on a 0.1 Hz-10 kHz grid
    /// through every resonance, to 1e-10 relative: the round-off of both, amplified by the
    /// eigenvector condition and by the resonances' peaks (ζ down to 0.5 %).
    #[test]
    fn modal_sum_equals_the_hessenberg_solve() {
        let sys = oscillators(20, 3, 2);
        let form = HessenbergForm::new(&sys);
        let modal = form
            .modal()
            .expect("a diagonalisable, well-conditioned system");
        let (mut hw, mut mw) = (form.workspace(), modal.workspace());
        let (mut worst, mut near): (f64, usize) = (0.0, 0);
        for k in 0..2000 {
            let w = 2.0 * std::f64::consts::PI * 0.1 * 1e5f64.powf(k as f64 / 1999.0);
            let s = c64::new(0.0, w);
            let exact = form.evaluate(s, &mut hw).unwrap();
            match modal.evaluate(s, &mut mw) {
                Ok(got) => worst = worst.max(max_rel(&got.unwrap(), &exact)),
                Err(()) => near += 1,
            }
        }
        assert!(worst < 1e-10, "largest relative difference {worst:e}");
        // No point of the grid is that close to a pole: all went through the modal sum.
        assert_eq!(near, 0, "{near} of 2000 points near a pole");
    }

    /// A Jordan block (a chain of delay registers at z = 0, a double integrator) has no
    /// eigenvector basis: no modal form, and the Hessenberg solve is used.
    #[test]
    fn a_defective_matrix_has_no_modal_form() {
        let n = 4;
        let a = Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
        let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
        let sys = StateSpace::new(a, b, c, Mat::zeros(1, 1), Some(1e-4)).unwrap();
        assert!(HessenbergForm::new(&sys).modal().is_none());
    }

    /// At (and next to) an eigenvalue the modal form declines, so the Hessenberg solve flags
    /// the pole as before.
    #[test]
    fn a_frequency_on_a_pole_is_left_to_the_hessenberg_solve() {
        let w0 = 2.0 * std::f64::consts::PI * 50.0;
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -w0 * w0,
            _ => 0.0,
        });
        let b = Mat::from_fn(2, 1, |i, _| i as f64);
        let c = Mat::from_fn(1, 2, |_, j| 1.0 - j as f64);
        let sys = StateSpace::new(a, b, c, Mat::zeros(1, 1), None).unwrap();
        let form = HessenbergForm::new(&sys);
        let modal = form.modal().expect("two distinct poles ±j w0");
        let mut mw = modal.workspace();
        assert!(modal.evaluate(c64::new(0.0, w0), &mut mw).is_err());
        let g = modal
            .evaluate(c64::new(0.0, 2.0 * w0), &mut mw)
            .unwrap()
            .unwrap();
        // 1/(w0² − (2 w0)²), the closed form.
        let want = 1.0 / (w0 * w0 - 4.0 * w0 * w0);
        assert!(
            (g[(0, 0)].re - want).abs() < 1e-12 * want.abs()
                && g[(0, 0)].im.abs() < 1e-12 * want.abs()
        );
    }
}
