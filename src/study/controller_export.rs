//! The digital controllers a DSP runs, exported ([`crate::study::Study::export_controller`]):
//! each controller asked for exactly as `ambrotor simulate` runs it (the loop as built's sample
//! rate and discretisation rule, or another rate when asked; with the rotor file's
//! `[controller.unbalance_rejection]`, its generalized notch filter, the phase table up to the
//! highest speed the file names), written as the files of [`crate::export`]. Each controller
//! stands alone: one that cannot be designed or written carries its error, the others are
//! exported.

use super::{Study, StudyError};
use crate::export::{to_c_checked, to_json, ExportError};
use crate::sim::{ControllerKind, DigitalController, Simulation};
use serde::Serialize;

/// One controller's export: the controller and its files `controller.json`, `controller.h`,
/// `controller.c`.
#[derive(Clone, Debug)]
pub struct ExportedController {
    pub controller: DigitalController,
    /// `(file name, text)`.
    pub files: [(&'static str, String); 3],
}

/// One line of `controllers.json`: whether the controller was exported, and why not.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExportEntry {
    pub controller: ControllerKind,
    pub exported: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The export of the controllers asked for, in that order.
#[derive(Debug)]
pub struct ControllerExport {
    pub sample_rate_hz: f64,
    pub controllers: Vec<(ControllerKind, Result<ExportedController, StudyError>)>,
}

impl ControllerExport {
    /// The names of the controllers exported.
    pub fn exported(&self) -> Vec<&'static str> {
        (self.controllers.iter())
            .filter(|(_, r)| r.is_ok())
            .map(|(k, _)| k.name())
            .collect()
    }

    /// The index `controllers.json`: per controller whether it was exported, and the error
    /// (with its causes) of one that was not.
    pub fn index(&self) -> Vec<ExportEntry> {
        (self.controllers.iter())
            .map(|(kind, r)| ExportEntry {
                controller: *kind,
                exported: r.is_ok(),
                reason: r.as_ref().err().map(|e| error_chain(e)),
            })
            .collect()
    }
}

/// An error and its causes, `a: b: c`.
pub fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text += &format!(": {s}");
        source = s.source();
    }
    text
}

impl Study {
    /// The controllers `kinds` exported (module doc), at `sample_rate_hz` when given.
    pub fn export_controller(
        &self,
        kinds: &[ControllerKind],
        sample_rate_hz: Option<f64>,
    ) -> Result<ControllerExport, StudyError> {
        let chain = self.signal_chain(sample_rate_hz)?;
        let sample_rate_hz = chain.dsp_rate_hz().map_err(crate::sim::SimError::from)?;
        let campbell = self.rotor_campbell()?;
        let on = crate::sim::Controllers::Designed(&campbell);
        let sim = Simulation::with(&self.spec, self.model(), chain, kinds, on)?;
        let controllers = (kinds.iter())
            .map(|&kind| (kind, self.exported(&sim, kind)))
            .collect();
        Ok(ControllerExport {
            sample_rate_hz,
            controllers,
        })
    }

    fn exported(
        &self,
        sim: &Simulation,
        kind: ControllerKind,
    ) -> Result<ExportedController, StudyError> {
        let c = crate::sim::notch::with_file_rejection(sim, &self.spec, sim.controller(kind)?)?;
        let (h, src) = to_c_checked(&c)?;
        let json = to_json(&c).map_err(ExportError::from)?;
        Ok(ExportedController {
            files: [
                ("controller.json", json),
                ("controller.h", h),
                ("controller.c", src),
            ],
            controller: c,
        })
    }
}
