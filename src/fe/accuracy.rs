//! Where round-off, not the mesh, limits the accuracy of the frequencies: elements so short
//! against the rotor that the stiffness entries of one element (`~EI/ℓ³`) dwarf what a smooth
//! mode stores (`~EI/L³`).
//!
//! A rounding of relative size `ε` in every element matrix breaks the rigid-body null space of
//! each element by `ε EI/ℓ³`; summed over the `L/ℓ` elements of a smooth mode, against its strain
//! energy `~500 EI/L³` (the first free-free mode), it shifts `ω²` by about `ε (L/ℓ)⁴ / 500`.
//! The estimate is checked on the uniform free-free Euler-Bernoulli beam, the worst case (shear
//! softens the element stiffness); the measured errors against it are in BENCHMARKS.md ("Beam
//! accuracy at scale"). A section whose estimate exceeds [`WARN_ABOVE`] is named in a warning.
//! The plane natural frequencies escape it: `modal::energy` takes their Rayleigh quotient from
//! the element strain energies; what uses the assembled matrices
//! (receptances, Newton roots at speed) does not.

use super::model::FeModel;

/// Estimated relative error of the lowest frequencies above which a section is named.
pub const WARN_ABOVE: f64 = 1e-6;

impl FeModel {
    /// One warning per shaft section whose elements are short enough for round-off to cost
    /// more than [`WARN_ABOVE`] in the lowest frequencies.
    pub fn accuracy_warnings(&self) -> Vec<String> {
        let length = self.mesh.nodes.last().copied().unwrap_or(0.0) - self.mesh.nodes[0];
        let mut out = Vec::new();
        let sections = self
            .mesh
            .element_section
            .iter()
            .copied()
            .max()
            .map_or(0, |s| s + 1);
        for s in 0..sections {
            let els: Vec<_> = self
                .elements
                .iter()
                .zip(&self.mesh.element_section)
                .filter(|(_, &es)| es == s)
                .map(|(e, _)| e)
                .collect();
            let Some(shortest) = els.iter().map(|e| e.length).reduce(f64::min) else {
                continue;
            };
            let ratio = length / shortest;
            let estimate = 0.5 * f64::EPSILON * ratio.powi(4) / 500.0;
            if estimate > WARN_ABOVE {
                let d = els[0].outer_diameter;
                out.push(format!(
                    "shaft[{s}]: elements of {:.3} mm ({:.0}× shorter than the diameter, 1/{:.0} \
                     of the rotor): round-off of the assembled matrices may cost ~{estimate:.0e} \
                     relative in what is computed from them (frequency responses, roots at \
                     speed); the plane natural frequencies use the element strain energies and \
                     keep their accuracy; fewer elements give a more accurate answer",
                    shortest * 1e3,
                    d / shortest,
                    ratio
                ));
            }
        }
        out
    }
}
