//! The poles of a closed loop of the whole-rotor verdicts (`whole_rotor.rs`), each with the
//! eigen-solver's round-off bound (`round_off.rs`) and, on a rotor of plane modes, the mode and
//! whirl its eigenvector names; and the same poles from the eigenvalues alone where no
//! eigenvector can change what the caller asks:
//!
//! - [`poles`]: every eigenvalue with its eigenvector (mode, whirl) and its own bound;
//! - [`judged_poles`]: for a caller that asks only which poles grow ([`grows`]): the eigenvalues
//!   alone when none is beyond the stability boundary by more than half the smallest bound any
//!   eigenvalue has (a growing pole is beyond it by more than its own bound, `κ_k ≥ 1` times
//!   that smallest one; the half covers the round-off of `κ_k` itself), else [`poles`];
//! - [`eigenvalue_poles`]: the eigenvalues alone (frequency, damping, growth), for a caller that
//!   asks nothing else (the convergence in modes).
//!
//! The eigenvalues are the same bits in all three ([`eigenvalues_with_floor`]); [`poles`] alone
//! takes a pole whose imaginary part is within its own round-off bound as real.
//!
//! *Whose pole.* A pole is the rotor's when its modal states take part in it: their share of
//! its participation factors ([`rotor_share`], Pérez-Arriaga, Verghese & Schweppe 1982) is at
//! least [`ROTOR_SHARE`]; it is then named by the plane mode with the largest energy in its
//! eigenvector. The share, unlike the eigenvector's norm, does not depend on the units of the
//! controller's and the chain's states.

use super::round_off::{eigen_with_bounds, eigenvalues_with_floor};
#[cfg(doc)]
use super::whole_rotor::{grows, marginal};
use super::whole_rotor::{whirl_of, LoopPole, CONVERGENCE_TOLERANCE};
use super::DesignError;
use crate::linalg::dense::solve_nonsingular;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::{c64, Mat};
use std::f64::consts::PI;

/// Per plane mode the indices of its states (x, y, ẋ, ẏ) in the loop, and `ω_r`.
pub(super) type Modes<'a> = Option<(&'a [[usize; 4]], &'a [f64])>;

/// A way to solve a loop for its poles: [`poles`], [`judged_poles`] or [`eigenvalue_poles`].
pub(super) type Solve =
    fn(&Mat<f64>, Option<f64>, f64, Modes) -> Result<Vec<LoopPole>, DesignError>;

/// The closed loop of `whole_rotor.rs`'s module doc. A plant feed-through `D_g` (the residual flexibility of
/// a truncated rotor behind an ideal amplifier and sensor, `modal_plant.rs`) closes without an
/// algebraic loop. Sampled, the reading at `t_k` sees the output held over the sample before
/// (the DSP samples, then updates its output): `y[k] = C_g x[k] + D_g w[k]`, `w[k+1] = u[k]`
/// for the inputs `D_g` reads, states `[x; ξ; w]`. Continuous, `u = −(C_k ξ + D_k y)`,
/// `y = C_g x + D_g u` give `u = −W (D_k C_g x + C_k ξ)`, `W = (I + D_k D_g)⁻¹`:
///
/// ```text
/// [x; ξ]' = [A_g − B_g W D_k C_g, −B_g W C_k; B_k (I − D_g W D_k) C_g, A_k − B_k D_g W C_k] [x; ξ]
/// ```
///
/// ([`StateSpaceError::AlgebraicLoop`] when `I + D_k D_g` is singular).
pub(super) fn close(g: &StateSpace, k: &StateSpace) -> Result<Mat<f64>, DesignError> {
    let (ag, bg, cg) = (g.a().to_owned(), g.b().to_owned(), g.c().to_owned());
    let (ak, bk, ck, dk) = (k.a(), k.b().to_owned(), k.c().to_owned(), k.d().to_owned());
    if g.d().norm_max() == 0.0 {
        let tl = &ag - &bg * &dk * &cg;
        return Ok(blocks(&[&[tl, -(&bg * &ck)], &[&bk * &cg, ak.to_owned()]]));
    }
    let dg = g.d().to_owned();
    if g.dt().is_some() {
        // The registers `w` of the inputs the feed-through reads.
        let read: Vec<usize> = (0..dg.ncols())
            .filter(|&j| dg.col(j).iter().any(|&v| v != 0.0))
            .collect();
        let dr = Mat::from_fn(dg.nrows(), read.len(), |i, j| dg[(i, read[j])]);
        let pick = |m: &Mat<f64>| Mat::from_fn(read.len(), m.ncols(), |i, j| m[(read[i], j)]);
        let (kc, kd) = (&dk * &cg, &dk * &dr);
        return Ok(blocks(&[
            &[&ag - &bg * &kc, -(&bg * &ck), -(&bg * &kd)],
            &[&bk * &cg, ak.to_owned(), &bk * &dr],
            &[-pick(&kc), -pick(&ck), -pick(&kd)],
        ]));
    }
    let nu = dk.nrows();
    let lhs = Mat::<f64>::identity(nu, nu) + &dk * &dg;
    let w = solve_nonsingular(lhs.as_ref(), Mat::identity(nu, nu).as_ref())
        .ok_or(StateSpaceError::AlgebraicLoop)?;
    let (wdc, wc) = (&w * &dk * &cg, &w * &ck);
    Ok(blocks(&[
        &[&ag - &bg * &wdc, -(&bg * &wc)],
        &[&bk * (&cg - &dg * &wdc), ak.to_owned() - &bk * &dg * &wc],
    ]))
}

/// The matrix of the blocks `rows` (each row of blocks of one height, each column of one width).
fn blocks(rows: &[&[Mat<f64>]]) -> Mat<f64> {
    let heights: Vec<usize> = rows.iter().map(|r| r[0].nrows()).collect();
    let widths: Vec<usize> = rows[0].iter().map(Mat::ncols).collect();
    let mut out = Mat::<f64>::zeros(heights.iter().sum(), widths.iter().sum());
    let mut i0 = 0;
    for (r, h) in rows.iter().zip(&heights) {
        let mut j0 = 0;
        for (b, w) in r.iter().zip(&widths) {
            out.submatrix_mut(i0, j0, *h, *w).copy_from(b);
            j0 += w;
        }
        i0 += h;
    }
    out
}

/// The poles of a loop `a` (sample time `t` for a sampled one), each named by its dominant
/// plane mode when `modes` (state indices and `ω_r`) are given and the rotor's modal states
/// take part in it ([`rotor_share`]); a pole whose imaginary part is within its round-off is
/// real ([`real_within_round_off`]).
pub(super) fn poles(
    a: &Mat<f64>,
    t: Option<f64>,
    speed_hz: f64,
    modes: Modes,
) -> Result<Vec<LoopPole>, DesignError> {
    let (ev, v, bound, share) = eigen_with_bounds(a.as_ref()).map_err(eigen_error)?;
    let mut out = Vec::with_capacity(ev.len());
    for (k, z) in ev.iter().enumerate() {
        let z = &real_within_round_off(*z, t, bound[k]);
        let mut p = pole_of(*z, t, speed_hz, bound[k]);
        p.mode = modes
            .filter(|(idx, _)| rotor_share(&share, k, idx) >= ROTOR_SHARE)
            .and_then(|(idx, w)| dominant(&v, k, idx, w));
        let s_im = if t.is_some() { z.im.atan2(z.re) } else { z.im };
        p.whirl = modes
            .filter(|_| p.mode.is_some() && s_im != 0.0)
            .and_then(|(idx, _)| whirl_of(&v, k, idx, s_im > 0.0));
        out.push(p);
    }
    Ok(out)
}

/// The poles of loop `a` for a caller that asks only [`grows`] of them (module doc): without
/// eigenvectors (no mode, no whirl) when no eigenvalue is beyond the stability boundary by
/// more than half the smallest round-off bound (each then carries that bound, so none grows,
/// and [`marginal`] is not to be asked of them), else [`poles`] without modes.
pub(super) fn judged_poles(
    a: &Mat<f64>,
    t: Option<f64>,
    speed_hz: f64,
    _modes: Modes,
) -> Result<Vec<LoopPole>, DesignError> {
    let cheap = eigenvalue_poles(a, t, speed_hz, None)?;
    let excess = |p: &LoopPole| p.radius.map_or(p.growth_per_s, |r| r - 1.0);
    if cheap.iter().all(|p| excess(p) <= 0.5 * p.round_off) {
        Ok(cheap)
    } else {
        poles(a, t, speed_hz, None)
    }
}

/// The poles of loop `a` from its eigenvalues alone (no mode, no whirl; each carries the
/// smallest round-off bound, module doc): their frequency, damping and growth only.
pub(super) fn eigenvalue_poles(
    a: &Mat<f64>,
    t: Option<f64>,
    speed_hz: f64,
    _modes: Modes,
) -> Result<Vec<LoopPole>, DesignError> {
    let (ev, floor) = eigenvalues_with_floor(a.as_ref()).map_err(eigen_error)?;
    Ok(ev.iter().map(|z| pole_of(*z, t, speed_hz, floor)).collect())
}

fn eigen_error(source: crate::linalg::error::LinalgError) -> DesignError {
    DesignError::Eigen {
        of: "the whole-rotor loop",
        source,
    }
}

/// The pole of eigenvalue `z` (`s = ln z / T` when sampled every `t`) with round-off bound
/// `bound`, not yet named by a mode.
fn pole_of(z: c64, t: Option<f64>, speed_hz: f64, bound: f64) -> LoopPole {
    let s = match t {
        Some(t) => c64::new(z.norm().ln() / t, z.im.atan2(z.re) / t),
        None => z,
    };
    LoopPole {
        speed_hz,
        frequency_hz: s.im.abs() / (2.0 * PI),
        damping_ratio: if s.norm() > 0.0 {
            -s.re / s.norm()
        } else {
            0.0
        },
        growth_per_s: s.re,
        radius: t.map(|_| z.norm()),
        round_off: bound,
        mode: None,
        whirl: None,
    }
}

/// A pole is the rotor's when its modal states carry at least this share of its participation
/// ([`rotor_share`]), else the controller's or the chain's: the share is the pole's
/// sensitivity to the rotor's own dynamics, so a pole under it moves by less than the accuracy
/// the whole-rotor verdicts are stated to ([`CONVERGENCE_TOLERANCE`]) when the rotor changes.
const ROTOR_SHARE: f64 = CONVERGENCE_TOLERANCE;

/// Eigenvalue `z` (of a loop sampled every `t`, or continuous) with its imaginary part dropped
/// when that is within its round-off bound `bound`: a real pole, or a repeated real pole (the
/// x- and y-plane copies at rest) that round-off splits into a conjugate pair, is no
/// oscillation (frequency 0, no whirl). A sampled pole on the negative real axis oscillates at
/// the Nyquist frequency and is kept.
fn real_within_round_off(z: c64, t: Option<f64>, bound: f64) -> c64 {
    let resolved = z.im.abs() > bound || (t.is_some() && z.re < 0.0);
    if resolved {
        z
    } else {
        c64::new(z.re, 0.0)
    }
}

/// The share of the rotor's modal states (`idx`) in the participation of eigenvalue `k`,
/// `Σ_{i ∈ rotor} p_ik / Σ_i p_ik` (`p_ik = |x_ik y_ki|` from [`eigen_with_bounds`]). With
/// `Σ_i x_ik y_ki = 1`, `Σ_{i ∈ rotor} x_ik y_ki = ∂λ_k/∂σ` when every open-loop pole of the
/// rotor alone is shifted by `σ` (its states' diagonal of the loop matrix, the couplings kept):
/// about 1 for a pole of the rotor the loop only moves, 0 for a controller or chain pole the
/// rotor does not take part in, and independent of the units of the states.
fn rotor_share(p: &Mat<f64>, k: usize, idx: &[[usize; 4]]) -> f64 {
    let total: f64 = p.col(k).iter().sum();
    let rotor: f64 = idx.iter().flatten().map(|&i| p[(i, k)]).sum();
    if total > 0.0 {
        rotor / total
    } else {
        0.0
    }
}

/// The plane mode with the largest energy share of eigenvector `k`,
/// `E_r = ω_r² (|η_xr|² + |η_yr|²) + |η̇_xr|² + |η̇_yr|²` (None when every `E_r` is 0).
fn dominant(v: &Mat<c64>, k: usize, idx: &[[usize; 4]], w: &[f64]) -> Option<usize> {
    let mut best = (0.0, None);
    for (r, st) in idx.iter().enumerate() {
        let e = w[r] * w[r] * (v[(st[0], k)].norm_sqr() + v[(st[1], k)].norm_sqr())
            + v[(st[2], k)].norm_sqr()
            + v[(st[3], k)].norm_sqr();
        if e > best.0 {
            best = (e, Some(r + 1));
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::super::whole_rotor::grows;
    use super::{eigenvalue_poles, judged_poles, poles, real_within_round_off};
    use faer::linalg::solvers::DenseSolveCore;
    use faer::Mat;

    /// `S · blockdiag(r_k R(θ_k)) · S⁻¹` of order 8 for a fixed well-conditioned `S`: four
    /// sampled pairs of radii `radii`.
    fn loop_of(radii: [f64; 4]) -> Mat<f64> {
        let d = Mat::from_fn(8, 8, |i, j| {
            let (b, th) = (i / 2, 0.3 + 0.5 * (i / 2) as f64);
            if j / 2 != b {
                return 0.0;
            }
            let r = radii[b];
            match (i % 2, j % 2) {
                (0, 0) | (1, 1) => r * th.cos(),
                (0, 1) => -r * th.sin(),
                _ => r * th.sin(),
            }
        });
        let s = Mat::from_fn(8, 8, |i, j| {
            f64::from(u8::from(i == j)) + 0.25 * (((5 * i + 3 * j) % 7) as f64 / 7.0 - 0.4)
        });
        &s * &d * s.partial_piv_lu().inverse()
    }

    /// On a stable loop (`|z|` 0.5-0.99) the eigenvalues alone answer: no pole grows, and
    /// every pole's frequency, damping and `|z|` are the full solve's bit for bit. On a loop
    /// with one pair at `|z| = 1 + 1e-6` (far beyond its round-off bound, about 1e-14) and one
    /// on `|z| = 1` (marginal), `judged_poles` falls back to the full solve: the same poles
    /// grow, with the same bounds.
    #[test]
    fn judged_poles_answer_grows_as_the_full_solve() {
        let t = Some(1e-4);
        let bits = |p: &super::LoopPole| {
            (
                p.frequency_hz.to_bits(),
                p.damping_ratio.to_bits(),
                p.radius.map(f64::to_bits),
            )
        };
        let stable = loop_of([0.5, 0.9, 0.95, 0.99]);
        let full = poles(&stable, t, 10.0, None).unwrap();
        for cheap in [
            judged_poles(&stable, t, 10.0, None).unwrap(),
            eigenvalue_poles(&stable, t, 10.0, None).unwrap(),
        ] {
            assert_eq!(cheap.len(), full.len());
            assert!(!cheap.iter().any(grows) && !full.iter().any(grows));
            for (a, b) in cheap.iter().zip(&full) {
                assert_eq!(bits(a), bits(b));
                assert!(
                    a.round_off > 0.0 && a.round_off <= b.round_off,
                    "{a:?} {b:?}"
                );
            }
        }
        let growing = loop_of([0.5, 1.0 + 1e-6, 1.0, 0.9]);
        let full = poles(&growing, t, 10.0, None).unwrap();
        let judged = judged_poles(&growing, t, 10.0, None).unwrap();
        assert_eq!(full.iter().filter(|p| grows(p)).count(), 2);
        for (a, b) in judged.iter().zip(&full) {
            assert_eq!(bits(a), bits(b));
            assert_eq!(a.round_off.to_bits(), b.round_off.to_bits());
            assert_eq!(grows(a), grows(b));
        }
    }

    /// One plane mode (100 Hz, ζ 0.01; states x, y, ẋ, ẏ) fed by a lag `ċ = −a c + h x`
    /// (`a` = 5000 1/s) through `ẍ += g c`, the lag's state `c` in units `scale` times larger
    /// (`g/scale`, `h·scale`: the same loop). The lag's pole is the controller's (with
    /// `p(s) = s² + 2ζωs + ω²` the rotor's share of its participation is about
    /// `g h |p′(−a)| / p(−a)² ≈ 2e-8`, far under the threshold) and the mode's
    /// four poles the rotor's (plane mode 1), whatever the units: the shares agree to 1e-9
    /// between `scale` 1 and 1e6, where the eigenvector's norm in the rotor's states does not.
    #[test]
    fn rotor_poles_are_named_by_participation_whatever_the_units() {
        let (w, z, a, g, h) = (2.0 * std::f64::consts::PI * 100.0, 0.01, 5000.0, 1.0, 1e3);
        let lp = |scale: f64| {
            Mat::from_fn(5, 5, |i, j| match (i, j) {
                (0, 2) | (1, 3) => 1.0,
                (2, 0) | (3, 1) => -w * w,
                (2, 2) | (3, 3) => -2.0 * z * w,
                (2, 4) => g / scale,
                (4, 0) => h * scale,
                (4, 4) => -a,
                _ => 0.0,
            })
        };
        let idx = [[0, 1, 2, 3]];
        let shares = |scale: f64| {
            let (ev, _, _, p) = super::eigen_with_bounds(lp(scale).as_ref()).unwrap();
            let named = poles(&lp(scale), None, 0.0, Some((&idx, &[w]))).unwrap();
            let mut out: Vec<_> = (0..5)
                .map(|k| (ev[k].re, super::rotor_share(&p, k, &idx), named[k].mode))
                .collect();
            out.sort_by(|x, y| x.0.total_cmp(&y.0));
            out
        };
        let (one, big) = (shares(1.0), shares(1e6));
        let lag = one[0];
        assert!(
            (lag.0 + a).abs() < 1.0 && lag.1 < 1e-4 && lag.2.is_none(),
            "{one:?}"
        );
        for s in &one[1..] {
            assert!(s.1 > 0.999 && s.2 == Some(1), "{one:?}");
        }
        for (x, y) in one.iter().zip(&big) {
            assert!((x.1 - y.1).abs() <= 1e-9 * x.1.max(y.1), "{one:?} {big:?}");
            assert_eq!(x.2, y.2);
        }
    }

    /// A real pole that round-off gives an imaginary part within its bound is real; one beyond
    /// its bound, and a sampled one on the negative real axis (the Nyquist frequency), are not.
    #[test]
    fn an_imaginary_part_within_round_off_is_dropped() {
        let c = faer::c64::new;
        assert_eq!(
            real_within_round_off(c(-9.2, 1e-11), None, 3e-6),
            c(-9.2, 0.0)
        );
        assert_eq!(
            real_within_round_off(c(-85.0, 219.8), None, 1e-6),
            c(-85.0, 219.8)
        );
        assert_eq!(
            real_within_round_off(c(0.99, 1e-15), Some(1e-4), 1e-13),
            c(0.99, 0.0)
        );
        let nyquist = c(-0.5, 1e-15);
        assert_eq!(real_within_round_off(nyquist, Some(1e-4), 1e-13), nyquist);
    }
}
