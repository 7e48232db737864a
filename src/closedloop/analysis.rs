//! Closed-loop analyses: modes and stability of a closed-loop matrix, frequency-response peaks,
//! and the ISO 14839-3 sensitivity of each axis.
//!
//! Sensitivity: with the loop broken at axis k's controller input and the other loops closed,
//! `S_k = 1 / (1 + G_o,k)`; with the whole loop `U = −(C + K) X + v` closed this is the transfer
//! from `v_k` to the controller input `e_k = v_k − ((C + K) X)_k`:
//! `S_k(s) = 1 − [(C + K)(sI − A_cl)⁻¹ B_U]_kk`. Zones: [`crate::standards::Zone`].

use crate::linalg::balance::balanced_eigenvalues;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::{c64, Mat};
use std::f64::consts::PI;

/// A closed-loop mode.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ClosedLoopMode {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
}

/// Modes (oscillating, lowest first) and the largest real part of all eigenvalues.
pub fn closed_loop_modes(a: &Mat<f64>) -> Result<(Vec<ClosedLoopMode>, f64), StateSpaceError> {
    let ev: Vec<c64> = balanced_eigenvalues(a.as_ref()).map_err(|_| StateSpaceError::Eigen)?;
    let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let mut modes: Vec<ClosedLoopMode> = ev
        .iter()
        .filter(|l| l.im > 1e-9 * l.norm())
        .map(|l| ClosedLoopMode {
            frequency_hz: l.im / (2.0 * PI),
            damping_ratio: -l.re / l.norm(),
        })
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok((modes, max_re))
}

/// The distinct modes: x/y duplicates of an axisymmetric rotor at rest merged (1e-6 relative).
pub fn distinct(modes: &[ClosedLoopMode]) -> Vec<ClosedLoopMode> {
    let mut out: Vec<ClosedLoopMode> = Vec::new();
    for m in modes {
        if out
            .last()
            .is_none_or(|l| (m.frequency_hz / l.frequency_hz - 1.0).abs() > 1e-6)
        {
            out.push(*m);
        }
    }
    out
}

/// Log-spaced frequencies, Hz.
pub fn log_grid(from_hz: f64, to_hz: f64, n: usize) -> Vec<f64> {
    let (a, b) = (from_hz.ln(), to_hz.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// |H| of output `out`, input `inp` of `sys` over `hz`.
pub fn magnitude(
    sys: &StateSpace,
    out: usize,
    inp: usize,
    hz: &[f64],
) -> Result<Vec<f64>, StateSpaceError> {
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
    let fr = sys.freqresp(&w)?;
    Ok(fr.siso(out, inp).iter().map(|v| v.norm()).collect())
}

/// Largest value of `mag` for frequencies within `[lo, hi]` Hz (NaN when none).
pub fn peak_in(hz: &[f64], mag: &[f64], lo: f64, hi: f64) -> f64 {
    hz.iter()
        .zip(mag)
        .filter(|(f, m)| **f >= lo && **f <= hi && m.is_finite())
        .map(|(_, m)| *m)
        .fold(f64::NAN, f64::max)
}

/// `S_k(jω)` of every axis of the closed loop `A_cl = A − B_U (C + K)`, over `hz`.
pub fn sensitivity(
    a_cl: &Mat<f64>,
    b_u: &Mat<f64>,
    ck: &Mat<f64>,
    hz: &[f64],
) -> Result<Vec<Vec<f64>>, StateSpaceError> {
    (0..b_u.ncols())
        .map(|k| {
            let sys = StateSpace::new(
                a_cl.clone(),
                b_u.subcols(k, 1).to_owned(),
                Mat::from_fn(1, ck.ncols(), |_, j| -ck[(k, j)]),
                Mat::from_fn(1, 1, |_, _| 1.0),
                None,
            )?;
            magnitude(&sys, 0, 0, hz)
        })
        .collect()
}
