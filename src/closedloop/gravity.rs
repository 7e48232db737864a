//! The static load of a horizontal rotor (`[rotor] orientation = "horizontal"`): its weight
//! `W = m g` along −y, carried by the AMBs in the shares of [`crate::plant::operating_point`]
//! (the moment balance of two AMB stations). At the centred equilibrium (`x = 0`, where the
//! DSP's static current holds the rotor) each AMB needs the control current `i = F/k_i` on top
//! of the bias current `i_0` of the magnetic circuit (when given), and its y axis is linearised
//! there ([`AxisPoint`]: `k_s (1 + (i/i_0)²)` below the bias). A static current at or beyond the
//! bias leaves one coil off: the loop's linear verdicts are no promise there ([`words`]). A
//! vertical rotor has no radial static load (empty result).

use crate::fe::MassProperties;
use crate::input::RotorSpec;
use crate::plant::operating_point::weight_shares;
use crate::plant::AxisPoint;
use serde::Serialize;

pub use crate::plant::operating_point::{StaticLoadError, GRAVITY_M_S2};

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
    /// The y axis's `k_s` at this static current, N/m (the file's `k_s` without a circuit).
    pub loaded_negative_stiffness_n_m: f64,
    /// The y axis's `k_i` there, N/A.
    pub loaded_current_gain_n_a: f64,
    /// `|i| ≥ i_0`: one coil carries the weight alone, the other is off.
    pub beyond_bias: bool,
}

/// The static load of each AMB (module doc).
pub fn static_loads(
    spec: &RotorSpec,
    mass: &MassProperties,
) -> Result<Vec<StaticLoad>, StaticLoadError> {
    let shares = weight_shares(spec, mass)?;
    Ok(spec
        .ambs
        .iter()
        .zip(shares)
        .map(|(a, f)| {
            let i = f / a.current_gain;
            let bias = a.circuit.as_ref().map(|c| c.bias_current);
            let y = AxisPoint::new(a.current_gain, a.negative_stiffness, bias, i);
            StaticLoad {
                amb: a.name.clone(),
                load_n: f,
                bias_current_a: bias,
                control_current_a: i,
                over_limit: a
                    .current_limit
                    .is_some_and(|l| bias.unwrap_or(0.0) + i.abs() > l),
                loaded_negative_stiffness_n_m: y.negative_stiffness,
                loaded_current_gain_n_a: y.current_gain,
                beyond_bias: y.beyond_bias,
            }
        })
        .collect())
}

/// The verdict on the operating point in words: one sentence per AMB whose static current is
/// at or beyond its bias (empty when none is).
pub fn words(loads: &[StaticLoad]) -> Vec<String> {
    loads
        .iter()
        .filter(|l| l.beyond_bias)
        .map(|l| {
            format!(
                "{} carries its {:.0} N static load with {:.3} A of control current, at or beyond \
                 its {:.3} A bias: one coil is off at rest, the axis pulls one way only, and no \
                 linear verdict of this design (stability, margins, ISO 14839-3, API 617, \
                 critical speeds) is a promise about the machine: the design tunes and judges the \
                 loop at the centred bias, and only the simulation (the force law at the static \
                 current) speaks for the machine. A larger bias current (static current well \
                 under the bias) makes the linearisation hold",
                l.amb,
                l.load_n,
                l.control_current_a,
                l.bias_current_a.unwrap_or(0.0)
            )
        })
        .collect()
}
