//! What an EROM report shows, serialisable: Table 1 (elements and reference body), the
//! constraint residuals of eq. 1 and gyroscopic agreement, FE against EROM frequencies at rest
//! like for like (both undamped; the damped EROM beside them), modal masses and the eq. 4
//! spring matrix. The CLI, the HTML report and the Python layer format this; none recomputes it.

use super::identify::{Erom, EromError, RigidElement};
use super::linear::LinearErom;

/// The relative residual of one constraint.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ConstraintResidual {
    pub constraint: String,
    pub relative_residual: f64,
}

/// Free-free elastic frequencies at rest, Hz, mode by mode.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrequencyComparison {
    /// The retained FE modes (undamped).
    pub fe: Vec<f64>,
    /// The linear EROM without its modal damping: compared with `fe`.
    pub erom: Vec<f64>,
    /// The linear EROM with `damping_ratio`.
    pub erom_damped: Vec<f64>,
    pub damping_ratio: f64,
}

/// The EROM as reported.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EromSummary {
    pub rotor: String,
    /// Elastic modes per plane.
    pub modes: usize,
    pub elements: Vec<RigidElement>,
    pub reference_body: RigidElement,
    /// Largest relative residual of all constraints.
    pub residual: f64,
    pub residuals: Vec<ConstraintResidual>,
    pub frequencies_hz: FrequencyComparison,
    pub modal_mass_kg: Vec<f64>,
    pub spring_matrix_n_per_m: Vec<Vec<f64>>,
    pub warnings: Vec<String>,
}

impl Erom {
    /// The report of this EROM (one eigen-solve of the linear EROM with and one without damping).
    pub fn summary(&self) -> Result<EromSummary, EromError> {
        let at_rest = |e: &Erom| -> Result<Vec<f64>, EromError> {
            Ok(LinearErom::new(e)
                .frequencies(0.0)?
                .iter()
                .step_by(2)
                .map(|p| p.0)
                .collect())
        };
        let undamped = Erom {
            damping_ratio: 0.0,
            ..self.clone()
        };
        let springs = &self.springs;
        Ok(EromSummary {
            rotor: self.rotor.clone(),
            modes: self.n_modes(),
            elements: self.elements.clone(),
            reference_body: self.reference.clone(),
            residual: self.residual,
            residuals: self
                .residuals
                .iter()
                .map(|(c, r)| ConstraintResidual {
                    constraint: c.clone(),
                    relative_residual: *r,
                })
                .collect(),
            frequencies_hz: FrequencyComparison {
                fe: self
                    .modes
                    .iter()
                    .map(|m| m.omega_rad_s / (2.0 * std::f64::consts::PI))
                    .collect(),
                erom: at_rest(&undamped)?,
                erom_damped: at_rest(self)?,
                damping_ratio: self.damping_ratio,
            },
            modal_mass_kg: self.modes.iter().map(|m| m.modal_mass_kg).collect(),
            spring_matrix_n_per_m: (0..springs.nrows())
                .map(|i| (0..springs.ncols()).map(|j| springs[(i, j)]).collect())
                .collect(),
            warnings: self.warnings.clone(),
        })
    }
}
