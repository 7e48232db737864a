//! The static load of a horizontal rotor (`[rotor] orientation = "horizontal"`): its weight
//! `W = m g` along −y, carried by the AMBs. With two AMB stations `z_1 < z_2` and the centre of
//! gravity at `z_g`, the moment balance gives
//!
//! ```text
//! F_1 = W (z_2 − z_g)/(z_2 − z_1),   F_2 = W (z_g − z_1)/(z_2 − z_1)
//! ```
//!
//! and at the centred equilibrium (`x = 0`, where the integral action or a given offset current
//! holds the rotor) the linearised force law `f = k_i i + k_s x` needs the control current
//! `i = F/k_i` on top of the bias current `i_0` of the magnetic circuit (when given). A vertical
//! rotor has no radial static load (empty result).

use crate::fe::MassProperties;
use crate::input::{Orientation, RotorSpec};
use serde::Serialize;

/// Standard gravity, m/s².
pub const GRAVITY_M_S2: f64 = 9.80665;

/// What one AMB carries at equilibrium.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticLoad {
    pub amb: String,
    /// Upward force the AMB exerts (+y), N.
    pub load_n: f64,
    /// `i_0` of the magnetic circuit, A (None without `[amb.circuit]`).
    pub bias_current_a: Option<f64>,
    /// `F/k_i`, A.
    pub control_current_a: f64,
    /// True when `i_0 + |i|` exceeds the AMB's `current_limit`.
    pub over_limit: bool,
}

/// Why the static load cannot be given.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StaticLoadError {
    #[error("a horizontal rotor's weight on {0} AMB station(s) is not statically determinate: the static load needs exactly 2 AMB stations")]
    Indeterminate(usize),
}

/// The static load of each AMB (module doc).
pub fn static_loads(
    spec: &RotorSpec,
    mass: &MassProperties,
) -> Result<Vec<StaticLoad>, StaticLoadError> {
    if spec.orientation == Orientation::Vertical {
        return Ok(Vec::new());
    }
    let [a1, a2] = spec.ambs.as_slice() else {
        return Err(StaticLoadError::Indeterminate(spec.ambs.len()));
    };
    if a1.z == a2.z {
        return Err(StaticLoadError::Indeterminate(1));
    }
    let w = mass.mass_kg * GRAVITY_M_S2;
    let span = a2.z - a1.z;
    let loads = [
        w * (a2.z - mass.cg_z_m) / span,
        w * (mass.cg_z_m - a1.z) / span,
    ];
    Ok([a1, a2]
        .iter()
        .zip(loads)
        .map(|(a, f)| {
            let i = f / a.current_gain;
            let bias = a.circuit.as_ref().map(|c| c.bias_current);
            StaticLoad {
                amb: a.name.clone(),
                load_n: f,
                bias_current_a: bias,
                control_current_a: i,
                over_limit: a
                    .current_limit
                    .is_some_and(|l| bias.unwrap_or(0.0) + i.abs() > l),
            }
        })
        .collect())
}
