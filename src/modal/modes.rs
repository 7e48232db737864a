//! Modes of the rotor at one spin speed, with the zero-frequency rigid-body motions of a free or
//! partly supported rotor listed as such.

use super::basis::ModalError;
use super::campbell::ModalOptions;
use super::solver::{Mode, ReducedRotor};
use crate::fe::FeModel;

/// What a zero-frequency rigid-body motion is (serialised and displayed as the words below).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum RigidBodyKind {
    /// The free rotor's translation.
    #[serde(rename = "translation")]
    Translation,
    /// The free rotor's tilt about its centre of gravity.
    #[serde(rename = "tilt about the centre of gravity")]
    Tilt,
    /// A rigid-body motion of a partly supported rotor (pivoting about its support).
    #[serde(rename = "rigid-body motion")]
    Other,
}

impl std::fmt::Display for RigidBodyKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Translation => "translation",
            Self::Tilt => "tilt about the centre of gravity",
            Self::Other => "rigid-body motion",
        })
    }
}

/// A zero-frequency rigid-body motion (in each of the two planes).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RigidBodyMode {
    pub kind: RigidBodyKind,
    /// kg for a translation, kg m² for a tilt.
    pub modal_mass: f64,
}

/// The modes at one speed.
#[derive(Clone, Debug)]
pub struct Modes {
    pub speed_hz: f64,
    /// Zero-frequency rigid-body motions (free-free: translation and tilt).
    pub rigid_body: Vec<RigidBodyMode>,
    /// The oscillating modes, lowest first (forward and backward whirl listed separately).
    pub modes: Vec<Mode>,
    pub basis_size: usize,
    /// True when the isotropic formulation (exact forward/backward split) was used.
    pub isotropic: bool,
}

impl Modes {
    /// Modes of `model` spinning at `speed_hz`; `opts.count` oscillating modes are kept.
    pub fn compute(
        model: &FeModel,
        speed_hz: f64,
        opts: &ModalOptions,
    ) -> Result<Self, ModalError> {
        let reduced = ReducedRotor::new(model, Some(opts.basis_size()))?;
        let solved = reduced.solve_rad_s(2.0 * std::f64::consts::PI * speed_hz)?;
        let mp = model.mass_properties();
        let rigid_body = match reduced.basis.rigid {
            0 => vec![],
            2 => vec![
                RigidBodyMode {
                    kind: RigidBodyKind::Translation,
                    modal_mass: mp.mass_kg,
                },
                RigidBodyMode {
                    kind: RigidBodyKind::Tilt,
                    modal_mass: mp.diametral_inertia_kg_m2,
                },
            ],
            n => (0..n)
                .map(|_| RigidBodyMode {
                    kind: RigidBodyKind::Other,
                    modal_mass: f64::NAN,
                })
                .collect(),
        };
        let mut modes = solved.modes;
        modes.truncate(opts.count);
        Ok(Self {
            speed_hz,
            rigid_body,
            modes,
            basis_size: reduced.basis_size(),
            isotropic: reduced.is_isotropic(),
        })
    }
}
