//! What the user should know about the PID gains of a design.

use crate::input::{DesignOptions, RotorSpec};

/// Notes on the PID gains: a gain that turns the sensor noise (`kalman_sensor_noise_m`) or a
/// tenth of the air gap into more current than the AMB may carry, or into more than 1 A when no
/// limit is given; and that `current_limit` is not used by the linear design.
pub fn gain_notes(spec: &RotorSpec, gains: &[f64], opts: &DesignOptions) -> Vec<String> {
    let mut notes = Vec::new();
    for (a, &k) in spec.ambs.iter().zip(gains) {
        let noise = k * opts.kalman_sensor_noise_m;
        let limit = a.current_limit.unwrap_or(1.0);
        if noise > 0.1 * limit {
            notes.push(format!(
                "AMB {}: the gain {k:.3e} A/m turns {:.0e} m of sensor noise into {noise:.3e} A, more than a tenth of {} (k_i = {} N/A may be too small)",
                a.name,
                opts.kalman_sensor_noise_m,
                a.current_limit
                    .map_or("1 A (no current_limit given)".to_string(), |l| format!("the current limit {l} A")),
                a.current_gain
            ));
        }
        if let (Some(c), Some(l)) = (&a.circuit, a.current_limit) {
            let i = k * 0.1 * c.air_gap;
            if i > l {
                notes.push(format!(
                    "AMB {}: a displacement of a tenth of the air gap demands {i:.3e} A, above the current limit {l} A",
                    a.name
                ));
            }
        }
        if let Some(l) = a.current_limit {
            notes.push(format!(
                "AMB {}: current_limit = {l} A is not used by the linear design (only by the nonlinear force law)",
                a.name
            ));
        }
    }
    notes
}
