//! The generalized notch filter for unbalance rejection (Herzog, Bühler, Gähler, Larsonneur,
//! "Unbalance compensation using generalized notch filters in the multivariable feedback of
//! magnetic bearings", IEEE Trans. Control Systems Technology 4(5), 1996; Schweitzer & Maslen,
//! *Magnetic Bearings*, the chapter on unbalance control).
//!
//! One complex state `q_k` per AMB axis `k` (its real and imaginary parts are the filter's two
//! states of that axis), scheduled with the measured speed `Ω`:
//!
//! ```text
//! q̇ = (−σ + jΩ) q + ε w r           r: the filter input (per axis), w ∈ [0, 1] its activity
//! î = 2 Re(T q)                     î: the synchronous estimate, subtracted from the coil current
//! σ = ε (1 − w)                     (the leak that fades the estimate out where w = 0)
//! N(s) = ε [T / (s − jΩ) + T̄ / (s + jΩ)] = 2ε (s Re T − Ω Im T) / (s² + Ω²)      (w = 1)
//! ```
//!
//! `T` (axes × axes, complex) is the phase parameter. The loop around the filter, with the
//! controller closed, takes `î` to `r` by `H` (force-free: `r` the coil current, `H = −(I +
//! K G)⁻¹`; displacement-free: `r` the measured displacement, `H = −(I + G K)⁻¹ G`). Close to
//! `s = jΩ` the loop's characteristic equation `det(I − N H) = 0` gives the slow poles
//!
//! ```text
//! s ≈ jΩ + ε ρ λ(T H(jΩ))          (ρ = 1)
//! ```
//!
//! so the filter converges for small ε if and only if every eigenvalue of `ρ T H(jΩ)` has a
//! negative real part (the paper's condition: the phase of `T` within ±90° of that of
//! `−H(jΩ)⁻¹`). The choice `T = −H(jΩ)⁻¹` places every slow pole at `jΩ − ε`: the
//! convergence rate is ε. As the DSP runs it (sample time `t_s`, `z₀ = e^{jΩ t_s}`), the filter
//! is discretised exactly (the oscillator's poles stay at `e^{±jΩ t_s}` whatever the
//! controller's rule: Tustin without prewarping would move the notch off Ω):
//!
//! ```text
//! q[k+1] = φ q[k] + γ ε w r[k],   φ = e^{(−σ + jΩ) t_s},   γ = (φ − 1)/(−σ + jΩ)
//! z ≈ z₀ + ε γ λ(T H(z₀)),        T = −(t_s z₀ / γ) H(z₀)⁻¹  (z ≈ z₀ e^{−ε t_s})
//! ```
//!
//! Written here: no crate offers a scheduled synchronous filter.

use super::ControllerError;
use crate::input::UnbalanceRejection;
use crate::linalg::balance::balanced_eigenvalues;
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// The phase parameter `T = re + j im` (axes × axes).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PhaseParameter {
    pub re: Vec<Vec<f64>>,
    pub im: Vec<Vec<f64>>,
}

impl PhaseParameter {
    /// From a complex matrix.
    pub fn from_complex(t: &Mat<c64>) -> Self {
        let rows = |f: fn(c64) -> f64| {
            (0..t.nrows())
                .map(|i| (0..t.ncols()).map(|j| f(t[(i, j)])).collect())
                .collect()
        };
        Self {
            re: rows(|z| z.re),
            im: rows(|z| z.im),
        }
    }

    /// The complex matrix.
    pub fn complex(&self) -> Mat<c64> {
        let n = self.re.len();
        Mat::from_fn(n, n, |i, j| c64::new(self.re[i][j], self.im[i][j]))
    }

    /// Number of axes.
    pub fn axes(&self) -> usize {
        self.re.len()
    }
}

/// The discrete filter's pole and input factor `(φ, γ)` at speed `omega_rad_s`, leak `sigma`
/// (1/s), sample time `ts` (module doc).
pub fn zoh_factors(omega_rad_s: f64, sigma: f64, ts: f64) -> (c64, c64) {
    let p = c64::new(-sigma, omega_rad_s);
    let phi = (p * ts).exp();
    let gamma = if p.norm() * ts < 1e-8 {
        c64::new(ts, 0.0)
    } else {
        (phi - c64::new(1.0, 0.0)) / p
    };
    (phi, gamma)
}

/// The factor `κ` of `T = −κ H⁻¹` that places the slow poles at rate ε: 1 for the continuous
/// filter, `t_s z₀ / γ` for the discrete one.
fn placement(omega_rad_s: f64, ts: Option<f64>) -> c64 {
    match ts {
        None => c64::new(1.0, 0.0),
        Some(ts) => {
            let (phi, gamma) = zoh_factors(omega_rad_s, 0.0, ts);
            phi * ts / gamma
        }
    }
}

/// The phase parameter `T = −κ H⁻¹` (module doc) from `h`, the loop's transfer from the filter's
/// output to its input at `jΩ` (continuous, `ts` None) or `e^{jΩ t_s}`. Error when `H` is
/// singular there (the filter cannot act on that loop at that speed).
pub fn phase_parameter(
    h: &Mat<c64>,
    omega_rad_s: f64,
    ts: Option<f64>,
) -> Result<PhaseParameter, ControllerError> {
    let n = h.nrows();
    if n == 0 || h.ncols() != n {
        return Err(ControllerError::NotSquare {
            rows: h.nrows(),
            cols: h.ncols(),
        });
    }
    let inv = h.partial_piv_lu().inverse();
    if inv
        .col_iter()
        .flat_map(|c| c.iter().copied())
        .any(|z| !z.is_finite())
    {
        return Err(ControllerError::SingularTransfer {
            frequency_hz: omega_rad_s / (2.0 * PI),
        });
    }
    let k = -placement(omega_rad_s, ts);
    Ok(PhaseParameter::from_complex(&Mat::from_fn(n, n, |i, j| {
        k * inv[(i, j)]
    })))
}

/// The first-order shifts of the slow poles in the s-plane, `Δs = ε ρ λ(T H) / κ` (module doc;
/// each eigenvalue of the complex matrix and its conjugate), for gain `eps`: the paper's
/// closed-form condition is that every one has `Re Δs < 0`.
pub fn predicted_shifts(
    t: &PhaseParameter,
    h: &Mat<c64>,
    omega_rad_s: f64,
    ts: Option<f64>,
    eps: f64,
) -> Result<Vec<c64>, ControllerError> {
    let n = t.axes();
    let scale = c64::new(eps, 0.0) / placement(omega_rad_s, ts);
    let m = &t.complex() * h;
    // The real form [[Re, −Im], [Im, Re]] of scale·T·H: its eigenvalues are the complex
    // matrix's and their conjugates (same real parts).
    let real = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let z = scale * m[(i % n, j % n)];
        match (i < n, j < n) {
            (true, true) | (false, false) => z.re,
            (true, false) => -z.im,
            (false, true) => z.im,
        }
    });
    balanced_eigenvalues(real.as_ref()).map_err(|source| ControllerError::Eigen {
        of: "T H (the notch filter's shifts)",
        source,
    })
}

/// The closed-form condition of the paper: the filter converges for small gain when every
/// predicted shift has a negative real part.
pub fn converges_for_small_gain(shifts: &[c64]) -> bool {
    shifts.iter().all(|s| s.re < 0.0)
}

/// The filter's activity `w(Ω)` in [0, 1] for `spec` at `speed_hz`: 0 below `on_above_hz` and
/// inside each off band, 1 elsewhere, with a raised-cosine fade of `fade_hz` above
/// `on_above_hz` and on both sides outside each off band.
pub fn activity(spec: &UnbalanceRejection, speed_hz: f64) -> f64 {
    let ramp = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        0.5 - 0.5 * (PI * x).cos()
    };
    let f = spec.fade_hz;
    let mut w = ramp((speed_hz - spec.on_above_hz) / f);
    for [lo, hi] in &spec.off_bands_hz {
        let below = ramp((lo - speed_hz) / f);
        let above = ramp((speed_hz - hi) / f);
        w *= below.max(above);
    }
    w
}

/// The default gain ε (1/s) when the file gives none: a twentieth of the rejection's lowest
/// speed in rad/s (the estimate settles in about three revolutions there), at least 1 1/s.
pub fn default_gain(spec: &UnbalanceRejection) -> f64 {
    spec.gain
        .unwrap_or_else(|| (0.05 * 2.0 * PI * spec.on_above_hz.max(1.0)).max(1.0))
}

/// The filter's real matrices at one speed: state `(Re q, Im q)` (2 × axes),
/// `x' = A x + B r` (continuous; one-sample transition when `ts` is given), `î = C x`.
#[derive(Clone, Debug)]
pub struct NotchMatrices {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
}

/// The filter of module doc at `omega_rad_s` with gain `eps`, activity `w` and phase `t`,
/// continuous (`ts` None) or as the DSP runs it.
pub fn notch_matrices(
    t: &PhaseParameter,
    omega_rad_s: f64,
    eps: f64,
    w: f64,
    ts: Option<f64>,
) -> NotchMatrices {
    let n = t.axes();
    let sigma = eps * (1.0 - w);
    let (pole, input) = match ts {
        None => (c64::new(-sigma, omega_rad_s), c64::new(eps * w, 0.0)),
        Some(ts) => {
            let (phi, gamma) = zoh_factors(omega_rad_s, sigma, ts);
            (phi, gamma * (eps * w))
        }
    };
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| {
        if i % n != j % n {
            return 0.0;
        }
        match (i < n, j < n) {
            (true, true) | (false, false) => pole.re,
            (true, false) => -pole.im,
            (false, true) => pole.im,
        }
    });
    let b = Mat::from_fn(2 * n, n, |i, j| match (i % n == j, i < n) {
        (false, _) => 0.0,
        (true, true) => input.re,
        (true, false) => input.im,
    });
    let c = Mat::from_fn(n, 2 * n, |i, j| {
        if j < n {
            2.0 * t.re[i][j]
        } else {
            -2.0 * t.im[i][j - n]
        }
    });
    NotchMatrices { a, b, c }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::RejectionMode;

    fn spec() -> UnbalanceRejection {
        UnbalanceRejection {
            on_above_hz: 50.0,
            off_bands_hz: vec![[100.0, 120.0]],
            fade_hz: 10.0,
            mode: RejectionMode::ForceFree,
            gain: None,
        }
    }

    #[test]
    fn activity_fades_smoothly_in_and_out() {
        let s = spec();
        assert_eq!(activity(&s, 40.0), 0.0);
        assert!((activity(&s, 55.0) - 0.5).abs() < 1e-12);
        assert_eq!(activity(&s, 70.0), 1.0);
        assert!((activity(&s, 95.0) - 0.5).abs() < 1e-12);
        assert_eq!(activity(&s, 110.0), 0.0);
        assert!((activity(&s, 125.0) - 0.5).abs() < 1e-12);
        assert_eq!(activity(&s, 200.0), 1.0);
    }

    /// The discrete filter of `notch_matrices` is the exact ZOH of the continuous one: its
    /// transition is `e^{A t_s}` to round-off.
    #[test]
    fn discrete_filter_is_the_exact_hold_of_the_continuous_one() {
        let t = PhaseParameter {
            re: vec![vec![0.3, -0.1], vec![0.2, 0.7]],
            im: vec![vec![-0.4, 0.05], vec![0.0, 0.9]],
        };
        let (om, eps, w, ts) = (2.0 * PI * 137.0, 40.0, 0.3, 1e-4);
        let c = notch_matrices(&t, om, eps, w, None);
        let d = notch_matrices(&t, om, eps, w, Some(ts));
        let e = crate::linalg::expm::try_expm((&c.a * faer::Scale(ts)).as_ref()).unwrap();
        for i in 0..4 {
            for j in 0..4 {
                assert!((e[(i, j)] - d.a[(i, j)]).abs() < 1e-13);
            }
        }
    }
}
