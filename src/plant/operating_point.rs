//! The operating point of the AMBs: where every linear plant linearises each radial AMB axis.
//!
//! A horizontal rotor (`[rotor] orientation = "horizontal"`) hangs its weight `W = m g` (−y) on
//! the AMBs. With two AMB stations `z_1 < z_2` and the centre of gravity at `z_g` the moment
//! balance gives the static loads (upward, +y)
//!
//! ```text
//! F_1 = W (z_2 − z_g)/(z_2 − z_1),   F_2 = W (z_g − z_1)/(z_2 − z_1)
//! ```
//!
//! and the DSP adds the static control current `i_s = F/k_i` to the y axis of each AMB (the
//! simulation's DSP does the same: its gravity feed-forward). For a differential pair with bias
//! `i_0` (coil currents `i_0 ± i`) the unsaturated law of `[amb.circuit]`
//!
//! ```text
//! F = k [(i_0 + i)²/(g_0 − x)² − (i_0 − i)²/(g_0 + x)²]
//! ```
//!
//! gives `F = k_i i` exactly at `x = 0` while `|i| ≤ i_0`, so the feed-forward alone holds the
//! rotor at the centre, whatever the control law: with integral action the integrator then holds
//! nothing, and a law without it (PD, lead-lag) has no sag to make up. The centre is the
//! operating point, and there
//!
//! ```text
//! |i_s| < i_0:  ∂F/∂i = 4 k i_0/g_0² = k_i,   ∂F/∂x = 4 k (i_0² + i_s²)/g_0³ = k_s (1 + (i_s/i_0)²)
//! |i_s| ≥ i_0:  ∂F/∂i = k_i (i_0 + |i_s|)/(2 i_0),   ∂F/∂x = k_s (i_0 + |i_s|)²/(2 i_0²)
//! ```
//!
//! the second line the law of the one coil left (the other's current `i_0 − |i_s|` would be
//! negative: the amplifier holds it at zero; both lines meet at `|i_s| = i_0`). Beyond the bias
//! the loaded axis pulls one way only: a motion that asks the off coil to pull is outside the
//! linearisation, so no linear verdict of the loop is a promise there ([`AxisPoint::beyond_bias`]):
//! the linear plants are then built at the centred bias ([`plant_axes`]).
//! Without `[amb.circuit]` the file's constant `k_s`, `k_i` are the law (`f = k_i i + k_s x`
//! at every current: no bias to measure the static current against). The x axes carry no static
//! load (`i_s = 0`: the file's `k_s`, `k_i`), nor does any axis of a vertical rotor.
//!
//! Every linear plant of the design is built at this point ([`super::rotor_plant`], the
//! whole-rotor modal plant, the sampled loops, the simulation's linearised loop), and so is the
//! controller synthesis: the PID tuning and the LQ / LQG designs work on that plant, because a
//! machine is tuned levitated, i.e. loaded, and a controller tuned on the centred bias would be
//! judged against a rotor that is not in the machine.
//!
//! A horizontal rotor on other than two AMB stations is statically indeterminate: its
//! operating point is the centred bias (the design refuses its static load with
//! [`StaticLoadError`]).

use crate::fe::MassProperties;
use crate::input::{Orientation, RotorSpec};
use serde::Serialize;

/// Standard gravity, m/s².
pub const GRAVITY_M_S2: f64 = 9.80665;

/// Why the static load cannot be given.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StaticLoadError {
    #[error("a horizontal rotor's weight on {0} AMB station(s) is not statically determinate: the static load needs exactly 2 AMB stations")]
    Indeterminate(usize),
}

/// The upward force (+y, N) each AMB exerts at equilibrium, in the order of `spec.ambs` (module
/// doc); empty for a vertical rotor.
pub fn weight_shares(spec: &RotorSpec, mass: &MassProperties) -> Result<Vec<f64>, StaticLoadError> {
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
    Ok(vec![
        w * (a2.z - mass.cg_z_m) / span,
        w * (mass.cg_z_m - a1.z) / span,
    ])
}

/// One AMB axis at its operating point (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AxisPoint {
    /// `i_s`, A.
    pub static_current_a: f64,
    /// `∂F/∂x` there, N/m (positive: destabilising).
    pub negative_stiffness: f64,
    /// `∂F/∂i` there, N/A.
    pub current_gain: f64,
    /// `|i_s| ≥ i_0`: one coil carries the static load alone, the other is off.
    pub beyond_bias: bool,
}

impl AxisPoint {
    /// The axis of the law `(k_i, k_s)` at the centre, bias `bias_a` (None: the linear law),
    /// static current `i_s` (module doc). `i_s = 0` returns `k_i`, `k_s` themselves.
    pub fn new(current_gain: f64, negative_stiffness: f64, bias_a: Option<f64>, i_s: f64) -> Self {
        let mut p = Self {
            static_current_a: i_s,
            negative_stiffness,
            current_gain,
            beyond_bias: false,
        };
        let Some(i0) = bias_a.filter(|_| i_s != 0.0) else {
            return p;
        };
        let r = i_s.abs() / i0;
        if r < 1.0 {
            p.negative_stiffness = negative_stiffness * (1.0 + r * r);
        } else {
            p.negative_stiffness = negative_stiffness * (1.0 + r).powi(2) / 2.0;
            p.current_gain = current_gain * (1.0 + r) / 2.0;
            p.beyond_bias = true;
        }
        p
    }
}

/// Every radial AMB axis at its operating point: per AMB of the file, x then y.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OperatingPoint {
    pub axes: Vec<AxisPoint>,
}

impl OperatingPoint {
    /// The centred bias: every axis at `i_s = 0` (the file's `k_s`, `k_i`).
    pub fn centred(spec: &RotorSpec) -> Self {
        Self::with_loads(spec, &[])
    }

    /// The point the linear plants of the rotor of `spec` with mass properties `mass` are built
    /// at (module doc): the loaded point, or the centred bias for a vertical rotor, an
    /// indeterminate one, or one with an axis beyond its bias ([`plant_axes`]).
    pub fn of(spec: &RotorSpec, mass: &MassProperties) -> Self {
        let loaded = Self::with_loads(spec, &weight_shares(spec, mass).unwrap_or_default());
        Self {
            axes: plant_axes(loaded.axes, Self::centred(spec).axes),
        }
    }

    /// The operating point with the static loads `loads_n` (+y, N, one per AMB; empty: none).
    fn with_loads(spec: &RotorSpec, loads_n: &[f64]) -> Self {
        let axes = spec
            .ambs
            .iter()
            .enumerate()
            .flat_map(|(k, a)| {
                let bias = a.circuit.as_ref().map(|c| c.bias_current);
                let i_s = loads_n.get(k).map_or(0.0, |f| f / a.current_gain);
                [0.0, i_s].map(|i| AxisPoint::new(a.current_gain, a.negative_stiffness, bias, i))
            })
            .collect();
        Self { axes }
    }
}

/// The axes every linear plant is built at: the `loaded` ones, or the `centred` ones when some
/// loaded axis is beyond its bias. There one coil is off at rest and the axis pulls one way
/// only: no linearisation of the machine at rest is a promise, and the one-coil law's larger
/// `k_s` leaves the controller synthesis (PID tuning, LQ, LQG) without a plant it can close.
/// The design then tunes and judges the loop on the centred bias, says in words that no linear
/// verdict is a promise, and the simulation runs the nonlinear law at the static current.
pub fn plant_axes(loaded: Vec<AxisPoint>, centred: Vec<AxisPoint>) -> Vec<AxisPoint> {
    if loaded.iter().any(|a| a.beyond_bias) {
        centred
    } else {
        loaded
    }
}
