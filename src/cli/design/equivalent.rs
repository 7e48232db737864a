//! The rotor on its AMBs' equivalent bearings in `ambrotor design`: the study's two fits
//! ([`EquivalentSets`]: the paper's Fig. 4-5 model with light damping, and with the loop's own
//! rigid damping) as table rows; their responses are drawn beside the closed loop's.

use ambrotor::report::{format_table, Cell};
use ambrotor::study::{EquivalentFit, EquivalentSets};

/// Each fit with its JSON key and legend label.
pub fn labelled(sets: &EquivalentSets) -> [(&'static str, String, &EquivalentFit); 2] {
    [
        (
            "light_damping",
            format!(
                "rotor on springs, ζ {} (Fig. 4-5 model)",
                sets.light_damping_ratio
            ),
            &sets.light_damping,
        ),
        (
            "loop_damping",
            "rotor on spring-dampers, the loop's ζ".into(),
            &sets.loop_damping,
        ),
    ]
}

/// The table of the coefficients and the response peaks.
pub fn text(sets: &EquivalentSets) -> String {
    let mut t = String::new();
    for (_, label, fit) in labelled(sets) {
        let (b, responses) = match fit {
            EquivalentFit::Fitted {
                bearings,
                responses,
            } => (bearings, responses),
            EquivalentFit::Failed { error } => {
                t += &format!("\n{label}: none ({error})\n");
                continue;
            }
        };
        t += &format!(
            "\n{label} (supports at the AMBs against their sensors, fitted to the rigid poles {}; pole error {:.1e}):\n",
            b.rigid_modes
                .iter()
                .map(|m| format!("{:.2} Hz ζ {:.3}", m.frequency_hz, m.damping_ratio))
                .collect::<Vec<_>>()
                .join(", "),
            b.pole_error
        );
        let rows: Vec<Vec<Cell>> = (0..b.names.len())
            .map(|j| {
                vec![
                    Cell::Text(b.names[j].clone()),
                    Cell::Float(b.stiffness_n_m[j]),
                    Cell::Float(b.damping_n_s_m[j]),
                ]
            })
            .collect();
        t += &format_table(&["AMB", "stiffness [N/m]", "damping [N s/m]"], &rows);
        for r in responses {
            let p: Vec<String> = r.peaks_hz.iter().map(|f| format!("{f:.1}")).collect();
            t += &format!(
                "response peaks at {} Hz spin: {} Hz\n",
                r.speed_hz,
                p.join(", ")
            );
        }
    }
    t
}
