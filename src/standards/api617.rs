//! API 617 (axial and centrifugal compressors) lateral analysis: the test unbalance, the
//! amplification factor of each response peak by the half-power method, and the separation
//! margin each peak needs from the operating speed range.
//!
//! ```text
//! U = 6350 W / N  g·mm           (W rotor mass, kg; N maximum continuous speed, rpm)
//! AF = N_c / (N_2 − N_1)         (N_1, N_2: speeds where the amplitude is peak/√2)
//! AF < 2.5: no separation margin required (critically damped)
//! below the minimum operating speed N_min:    SM = min(16, 17 (1 − 1/(AF − 1.5))) %
//! above the maximum continuous speed N_mcs:   SM = min(26, 10 + 17 (1 − 1/(AF − 1.5))) %
//! actual margin: 100 (N_min − N_c)/N_min below,  100 (N_c − N_mcs)/N_mcs above
//! ```
//!
//! A peak inside the operating range has a negative margin (its distance to the nearer end, in
//! percent of that end) and the requirement of that side. A peak whose half-power points are not
//! both inside the computed speed range has no AF; it is then held to the largest requirement
//! (16 % below, 26 % above: the limit AF → ∞), the conservative reading.

use crate::input::OperatingRange;
use serde::Serialize;

/// `U = 6350 W/N` in g·mm for a rotor of `mass_kg` at the maximum continuous speed
/// `max_speed_hz` (N = 60 f rpm).
pub fn unbalance_g_mm(mass_kg: f64, max_speed_hz: f64) -> f64 {
    6350.0 * mass_kg / (60.0 * max_speed_hz)
}

/// A peak of an unbalance response over speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ResponsePeak {
    /// N_c, Hz (refined between the grid neighbours of the local maximum).
    pub speed_hz: f64,
    pub amplitude: f64,
    /// `N_c/(N_2 − N_1)`; None when a half-power point lies outside the grid or another
    /// higher peak comes first.
    pub amplification_factor: Option<f64>,
    /// `(N_1, N_2)`, Hz, by linear interpolation of the amplitude.
    pub half_power_hz: Option<(f64, f64)>,
}

/// Speed where the amplitude falls to `level` walking from the peak at `i` in direction `step`
/// (±1), interpolated linearly; None if the grid ends or the amplitude rises above the peak.
fn half_power_point(speeds: &[f64], amp: &[f64], i: usize, step: isize, level: f64) -> Option<f64> {
    let mut k = i;
    loop {
        let next = k.checked_add_signed(step).filter(|&n| n < speeds.len())?;
        let (a0, a1) = (amp[k], amp[next]);
        if !a1.is_finite() || a1 > amp[i] {
            return None;
        }
        if a1 <= level {
            let t = (a0 - level) / (a0 - a1);
            return Some(speeds[k] + t * (speeds[next] - speeds[k]));
        }
        k = next;
    }
}

/// The vertex of the parabola through the three points around a grid maximum at `i`:
/// `(speed, amplitude)`, kept within the neighbours.
fn parabolic_vertex(f: &[f64], a: &[f64], i: usize) -> (f64, f64) {
    let (x0, x1, x2) = (f[i - 1], f[i], f[i + 1]);
    let (y0, y1, y2) = (a[i - 1], a[i], a[i + 1]);
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let curvature = (d12 - d01) / (x2 - x0);
    if curvature >= 0.0 || curvature.is_nan() {
        return (x1, y1);
    }
    // The parabola about x1: y = y1 + slope (x − x1) + curvature (x − x1)².
    let slope = d01 + curvature * (x1 - x0);
    let xv = (x1 - slope / (2.0 * curvature)).clamp(x0, x2);
    let yv = y1 + slope * (xv - x1) + curvature * (xv - x1).powi(2);
    (xv, yv.max(y1))
}

/// Every strict local maximum of `amplitude` over the increasing `speeds_hz`, with its AF. The
/// peak's speed and amplitude are refined by the parabola through the grid maximum and its
/// neighbours; the half-power level is that amplitude over √2.
pub fn amplification_factors(speeds_hz: &[f64], amplitude: &[f64]) -> Vec<ResponsePeak> {
    let n = speeds_hz.len().min(amplitude.len());
    (1..n.saturating_sub(1))
        .filter(|&i| {
            let a = amplitude[i];
            a.is_finite() && a > amplitude[i - 1] && a >= amplitude[i + 1]
        })
        .map(|i| {
            let (nc, peak) = parabolic_vertex(speeds_hz, amplitude, i);
            let level = peak / 2f64.sqrt();
            let n1 = half_power_point(speeds_hz, amplitude, i, -1, level);
            let n2 = half_power_point(speeds_hz, amplitude, i, 1, level);
            let half = n1.zip(n2);
            ResponsePeak {
                speed_hz: nc,
                amplitude: peak,
                amplification_factor: half.map(|(a, b)| nc / (b - a)),
                half_power_hz: half,
            }
        })
        .collect()
}

/// Which end of the operating range a requirement refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Below the minimum operating speed.
    Below,
    /// Above the maximum continuous speed.
    Above,
}

/// The amplification factor below which API 617 requires no separation margin (the mode is
/// critically damped).
pub const AF_NO_MARGIN: f64 = 2.5;

/// The damping ratio from which a pole is heavily damped: `AF = 1/(2ζ) ≤` [`AF_NO_MARGIN`], not a
/// resonance an unbalance builds up.
pub const HEAVY_DAMPING_RATIO: f64 = 1.0 / (2.0 * AF_NO_MARGIN);

/// API 617's required separation margin (%) for `af` on `side`; None when `af <`
/// [`AF_NO_MARGIN`].
pub fn required_margin_percent(af: f64, side: Side) -> Option<f64> {
    if af < AF_NO_MARGIN {
        return None;
    }
    let r = 17.0 * (1.0 - 1.0 / (af - 1.5));
    Some(match side {
        Side::Below => r.min(16.0),
        Side::Above => (10.0 + r).min(26.0),
    })
}

/// The verdict of one peak (the `api617` entries of the report).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SeparationCheck {
    pub speed_hz: f64,
    pub amplification_factor: Option<f64>,
    /// None: no operating range, or AF < 2.5 (nothing required).
    pub required_margin_percent: Option<f64>,
    /// None without an operating range.
    pub margin_percent: Option<f64>,
    /// None without an operating range.
    pub pass: Option<bool>,
}

/// The separation check of `peak` against `range` (None: no verdict).
pub fn separation(peak: &ResponsePeak, range: Option<&OperatingRange>) -> SeparationCheck {
    let mut out = SeparationCheck {
        speed_hz: peak.speed_hz,
        amplification_factor: peak.amplification_factor,
        required_margin_percent: None,
        margin_percent: None,
        pass: None,
    };
    let Some(r) = range else {
        return out;
    };
    let nc = peak.speed_hz;
    let below = 100.0 * (r.min_speed_hz - nc) / r.min_speed_hz;
    let above = 100.0 * (nc - r.max_speed_hz) / r.max_speed_hz;
    // Outside: the side it lies on; inside (both negative): the nearer end.
    let (side, margin) = if below >= above {
        (Side::Below, below)
    } else {
        (Side::Above, above)
    };
    let required = match peak.amplification_factor {
        Some(af) => required_margin_percent(af, side),
        None => Some(match side {
            Side::Below => 16.0,
            Side::Above => 26.0,
        }),
    };
    out.required_margin_percent = required;
    out.margin_percent = Some(margin);
    out.pass = Some(required.is_none_or(|req| margin >= req));
    out
}
