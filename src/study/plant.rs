//! The study's linear models for `ambrotor statespace` and `ambrotor frf`: the radial plant at a
//! speed (A, B, C, D with names and poles, [`Study::plant`]) and the full FE model's receptance
//! between two named stations ([`Study::receptance`]).

use super::{Study, StudyError};
use crate::erom::{default_stations, LinearErom};
use crate::fe::{dof, Dof, HarmonicError};
use crate::plant::{rotor_plant, rotor_plant_multibody, PlantError, PlantKind};
use crate::statespace::{StateSpace, StateSpaceError};
use faer::c64;
use std::f64::consts::PI;

/// Why a linear model of the study could not be built.
#[derive(Debug, thiserror::Error)]
pub enum LinearModelError {
    #[error(transparent)]
    Plant(#[from] PlantError),
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
    #[error(transparent)]
    Harmonic(#[from] HarmonicError),
    #[error("\"{name}\": expected STATION_x or STATION_y")]
    NoDirection { name: String },
    #[error("\"{name}\": the direction must be _x or _y")]
    BadDirection { name: String },
    #[error("no station named \"{station}\" (known: {known:?})")]
    UnknownStation { station: String, known: Vec<String> },
    #[error("station {station} at z = {z_m} m is not a node")]
    NotANode { station: String, z_m: f64 },
}

/// The radial plant at one speed and its poles.
#[derive(Clone, Debug)]
pub struct PlantModel {
    pub speed_hz: f64,
    pub kind: PlantKind,
    /// True when built from the analytic linear EROM, false when linearised from the multibody
    /// equations (eq. 24-26); the two agree to round-off.
    pub analytic: bool,
    pub plant: StateSpace,
    /// The eigenvalues of A, 1/s.
    pub poles: Vec<c64>,
}

impl PlantModel {
    /// The poles ordered by `|Im λ|` (the damped natural frequency), then by `Re λ`: the real
    /// poles first, each conjugate pair together.
    pub fn poles_by_frequency(&self) -> Vec<c64> {
        let mut p = self.poles.clone();
        p.sort_by(|a, b| {
            a.im.abs()
                .total_cmp(&b.im.abs())
                .then(a.re.total_cmp(&b.re))
        });
        p
    }
}

/// The receptance `X_out / F_in` of the full FE model with its supports, with its peak.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReceptanceResponse {
    pub speed_hz: f64,
    pub frequency_hz: Vec<f64>,
    pub magnitude_m_per_n: Vec<f64>,
    pub phase_deg: Vec<f64>,
    /// The largest |H| on the grid, m/N, and its frequency, Hz.
    pub peak_m_per_n: f64,
    pub peak_hz: f64,
}

impl Study {
    /// The radial plant at `speed_hz` of the identified EROM ([`Study::identified_erom`]):
    /// linearised from the multibody equations, or from the analytic linear EROM when
    /// `analytic`.
    pub fn plant(
        &self,
        speed_hz: f64,
        kind: PlantKind,
        analytic: bool,
    ) -> Result<PlantModel, StudyError> {
        let erom = self.identified_erom()?;
        let w = 2.0 * PI * speed_hz;
        let plant = if analytic {
            rotor_plant(&LinearErom::new(erom), &self.spec, w, kind)
        } else {
            rotor_plant_multibody(erom, &self.spec, w, kind)
        }
        .map_err(LinearModelError::from)?;
        let poles = plant.poles().map_err(LinearModelError::from)?;
        Ok(PlantModel {
            speed_hz,
            kind,
            analytic,
            plant,
            poles,
        })
    }

    /// The receptance of the full FE model from a force at `input` to a displacement at
    /// `output` (each `STATION_x` or `STATION_y`: an AMB, sensor, disk, bearing or named EROM
    /// element) at spin speed `speed_hz`, on `hz` (Hz).
    pub fn receptance(
        &self,
        speed_hz: f64,
        input: &str,
        output: &str,
        hz: &[f64],
    ) -> Result<ReceptanceResponse, StudyError> {
        let (i, o) = (self.station_dof(input)?, self.station_dof(output)?);
        let w: Vec<f64> = hz.iter().map(|f| 2.0 * PI * f).collect();
        let r = self
            .model()
            .receptance(2.0 * PI * speed_hz, i, o, &w)
            .map_err(LinearModelError::from)?;
        let mag: Vec<f64> = r.values.iter().map(|v| v.norm()).collect();
        let phase = crate::statespace::unwrapped_phase_deg(&r.values);
        let (k, peak) = mag.iter().enumerate().fold(
            (0, 0.0),
            |acc, (k, &m)| if m > acc.1 { (k, m) } else { acc },
        );
        Ok(ReceptanceResponse {
            speed_hz,
            frequency_hz: hz.to_vec(),
            magnitude_m_per_n: mag,
            phase_deg: phase,
            peak_m_per_n: peak,
            peak_hz: hz[k],
        })
    }

    /// The global DOF of `NAME_x` / `NAME_y`.
    fn station_dof(&self, name: &str) -> Result<usize, LinearModelError> {
        let no_direction = || LinearModelError::NoDirection { name: name.into() };
        let (station, d) = name.rsplit_once('_').ok_or_else(no_direction)?;
        let dir = match d {
            "x" => Dof::X,
            "y" => Dof::Y,
            _ => return Err(LinearModelError::BadDirection { name: name.into() }),
        };
        let spec = &self.spec;
        let mut known: Vec<(String, f64)> = Vec::new();
        known.extend(spec.ambs.iter().map(|a| (a.name.clone(), a.z)));
        known.extend(spec.sensors.iter().map(|s| (s.name.clone(), s.z)));
        known.extend(spec.disks.iter().map(|s| (s.name.clone(), s.z)));
        known.extend(spec.bearings.iter().map(|s| (s.name.clone(), s.z)));
        let st = spec
            .erom
            .stations
            .clone()
            .unwrap_or_else(|| default_stations(spec));
        if let Some(names) = &spec.erom.names {
            known.extend(names.iter().cloned().zip(st));
        }
        let Some(&(_, z)) = known.iter().find(|(n, _)| n == station) else {
            return Err(LinearModelError::UnknownStation {
                station: station.into(),
                known: known.into_iter().map(|k| k.0).collect(),
            });
        };
        let node = self.model().mesh.node_at(z);
        let node = node.ok_or_else(|| LinearModelError::NotANode {
            station: station.into(),
            z_m: z,
        })?;
        Ok(dof(node, dir))
    }
}
