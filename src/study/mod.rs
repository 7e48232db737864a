//! A study of one rotor file: rotor file → FE model → EROM → control design, each computed once,
//! on demand, and kept. Front ends (the CLI's `report`, an HTML report, a Python layer) ask the
//! study for results and only format them; every result derives `Serialize`.

mod summary;

pub use summary::{DesignSummary, Verdicts};

use crate::closedloop::{design_with, Design, DesignError};
use crate::erom::{Erom, EromError};
use crate::fe::FeModel;
use crate::input::{RotorFileError, RotorSpec};
use std::cell::OnceCell;
use std::path::Path;

/// Why a study step failed.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Input(#[from] RotorFileError),
    #[error(transparent)]
    Erom(#[from] EromError),
    #[error(transparent)]
    Design(#[from] DesignError),
}

/// One rotor and the results computed on it so far.
pub struct Study {
    pub spec: RotorSpec,
    model: OnceCell<FeModel>,
    erom: OnceCell<Erom>,
    /// The last design and the speed grid it was made on (Hz).
    design: OnceCell<(Vec<f64>, Design)>,
}

impl Study {
    /// Reads and validates a rotor file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        Ok(Study::new(crate::input::load(path)?))
    }

    pub fn new(spec: RotorSpec) -> Study {
        Study {
            spec,
            model: OnceCell::new(),
            erom: OnceCell::new(),
            design: OnceCell::new(),
        }
    }

    /// The FE model (meshed once).
    pub fn model(&self) -> &FeModel {
        self.model.get_or_init(|| FeModel::new(&self.spec))
    }

    /// The EROM identified from the FE model (once), refused if it does not reproduce the FE
    /// ([`Erom::identify_checked`]).
    pub fn erom(&self) -> Result<&Erom, StudyError> {
        if let Some(e) = self.erom.get() {
            return Ok(e);
        }
        let e = Erom::identify_checked(&self.spec, self.model())?;
        Ok(self.erom.get_or_init(|| e))
    }

    /// The control design over `speeds_hz` with the rotor file's options (once per study: a
    /// second call with other speeds is [`StudyError::Design`]-free but recomputes nothing and
    /// returns the first design, whose speeds it reports).
    pub fn design(&self, speeds_hz: &[f64]) -> Result<&Design, StudyError> {
        if let Some((_, d)) = self.design.get() {
            return Ok(d);
        }
        let d = design_with(
            &self.spec,
            self.model(),
            self.erom()?,
            speeds_hz,
            &self.spec.controller.design,
        )?;
        Ok(&self.design.get_or_init(|| (speeds_hz.to_vec(), d)).1)
    }

    /// The speed grid of the design computed, if any (Hz).
    pub fn design_speeds_hz(&self) -> Option<&[f64]> {
        self.design.get().map(|(s, _)| s.as_slice())
    }

    /// The design's summary (the document `ambrotor design --json` prints).
    pub fn design_summary(&self, speeds_hz: &[f64]) -> Result<DesignSummary, StudyError> {
        Ok(DesignSummary::new(&self.spec.name, self.design(speeds_hz)?))
    }
}
