//! The static point of a vertical rotor's thrust axis: the bearing carries the weight `W = m g`.
//! The PD law has no integral action, so the rotor sags until the control current balances it:
//!
//! ```text
//! k_s z_s + k_i i_s = −W,  i_s = −k_p z_s   ⇒   sag  s = −z_s = W / (k_i k_p − k_s),  i_s = k_p s
//! ```
//!
//! With the thrust AMB's bias current `i_0` the axis is linearised at the loaded point: for a
//! differential pair `F ∝ (i_0 + i)² − (i_0 − i)²` at its gap, the stiffness at control current
//! `i_s` is `∂F/∂z ∝ (i_0 + i_s)² + (i_0 − i_s)²`, so
//!
//! ```text
//! k_s,eff = k_s (1 + (i_s/i_0)²)       (k_i unchanged)
//! ```
//!
//! (the gap change by the sag is left out: it is flagged, [`SAG_LIMIT_FRACTION`]). The axis is
//! beyond its linear range when `|i_s| ≥ i_0` (one coil would need a negative current) and
//! statically unstable at the loaded point when `k_s,eff ≥ k_i k_p`.

use super::ThrustAxis;
use crate::closedloop::gravity::GRAVITY_M_S2;
use serde::Serialize;

/// The sag, as a fraction of the thrust bearing's axial gap, beyond which the static point is
/// flagged: a tenth of the gap, where a differential pair's stiffness at bias,
/// `∝ (g₀ − z)⁻³ + (g₀ + z)⁻³`, is already 6 % above the centred value the loop is analysed
/// with (`1 + 6 (z/g₀)²`) and a tenth of the gap is gone before any dynamic motion.
pub const SAG_LIMIT_FRACTION: f64 = 0.1;

/// `k_s,eff = k_s (1 + (i_s/i_0)²)`: the negative stiffness of a differential thrust AMB with
/// bias current `i_0` carrying the static control current `i_s` (module doc).
pub fn loaded_negative_stiffness(ks: f64, static_current: f64, bias_current: f64) -> f64 {
    ks * (1.0 + (static_current / bias_current).powi(2))
}

/// The static point of the thrust axis under the rotor's weight (module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThrustStaticPoint {
    /// `W = m g`, N.
    pub weight_n: f64,
    /// Downward static displacement `W / (k_i k_p − k_s)`, m.
    pub sag_m: f64,
    /// The PD's static current `k_p · sag`, A (upward force).
    pub current_a: f64,
    /// The thrust bearing's axial gap (`[thrust] air_gap`), m.
    pub air_gap_m: Option<f64>,
    /// `sag / air_gap`.
    pub sag_gap_fraction: Option<f64>,
    /// `[thrust] bias_current`, A.
    pub bias_current_a: Option<f64>,
    /// `|i_s| / i_0`.
    pub current_bias_ratio: Option<f64>,
    /// `k_s,eff` at the loaded point, N/m (with a bias current).
    pub loaded_negative_stiffness_n_per_m: Option<f64>,
    /// What about this point the linear loop does not hold, in words (empty: nothing).
    pub warnings: Vec<String>,
}

impl ThrustStaticPoint {
    /// The static point of `axis` (centred linearisation) carrying its weight, with the axial
    /// gap and bias current of the thrust AMB when the file gives them.
    pub fn new(axis: &ThrustAxis, air_gap_m: Option<f64>, bias_current_a: Option<f64>) -> Self {
        let weight_n = axis.mass * GRAVITY_M_S2;
        let sag_m = weight_n / axis.stiffness();
        let current_a = axis.kp * sag_m;
        let sag_gap_fraction = air_gap_m.map(|g| sag_m / g);
        let current_bias_ratio = bias_current_a.map(|i0| current_a.abs() / i0);
        let loaded = bias_current_a
            .map(|i0| loaded_negative_stiffness(axis.negative_stiffness, current_a, i0));
        let mut warnings = Vec::new();
        if let (Some(f), Some(g)) = (sag_gap_fraction, air_gap_m) {
            if f > SAG_LIMIT_FRACTION {
                warnings.push(format!(
                    "the weight sags the rotor by {:.3} mm, {:.0} % of the {:.3} mm axial gap \
                     (beyond {:.0} %): the PD has no integral action, and the loop, linearised at \
                     the centred gap, does not hold there",
                    1e3 * sag_m,
                    100.0 * f,
                    1e3 * g,
                    100.0 * SAG_LIMIT_FRACTION
                ));
            }
        }
        if let (Some(r), Some(i0)) = (current_bias_ratio, bias_current_a) {
            if r >= 1.0 {
                warnings.push(format!(
                    "the static current {current_a:.3} A is {r:.2} times the {i0} A bias: one \
                     coil would need a negative current, the thrust AMB is beyond its linear range"
                ));
            }
        }
        if let Some(ks) = loaded.filter(|ks| *ks >= axis.current_gain * axis.kp) {
            warnings.push(format!(
                "at the loaded point k_s = {ks:.4e} N/m reaches k_i k_p = {:.4e} N/m: the axis \
                 cannot hold the weight (statically unstable)",
                axis.current_gain * axis.kp
            ));
        }
        Self {
            weight_n,
            sag_m,
            current_a,
            air_gap_m,
            sag_gap_fraction,
            bias_current_a,
            current_bias_ratio,
            loaded_negative_stiffness_n_per_m: loaded,
            warnings,
        }
    }

    /// The axis linearised at this point: `k_s,eff` with a bias current, else `axis` as is.
    pub fn loaded_axis(&self, axis: &ThrustAxis) -> ThrustAxis {
        match self.loaded_negative_stiffness_n_per_m {
            Some(ks) => axis.with_negative_stiffness(ks),
            None => axis.clone(),
        }
    }

    /// The static point in words.
    pub fn line(&self) -> String {
        let gap = match (self.air_gap_m, self.sag_gap_fraction) {
            (Some(g), Some(f)) => {
                format!(", {:.1} % of the {:.3} mm axial gap", 100.0 * f, 1e3 * g)
            }
            _ => " (no [thrust] air_gap: not compared with the gap)".to_string(),
        };
        let bias = match (self.bias_current_a, self.loaded_negative_stiffness_n_per_m) {
            (Some(i0), Some(ks)) => format!(
                "; {:.2} of the {i0} A bias, linearised there: k_s = {ks:.4e} N/m",
                self.current_bias_ratio.unwrap_or(f64::NAN)
            ),
            _ => "; no [thrust] bias_current: linearised at the centre".to_string(),
        };
        format!(
            "vertical rotor: the thrust AMB carries {:.1} N; static sag {:.4} mm{gap}; static \
             current {:.3} A{bias}",
            self.weight_n,
            1e3 * self.sag_m,
            self.current_a
        )
    }
}
