//! The page's figures, each drawn in memory from the study's typed results with the builder the
//! command that saves it uses: nothing is read back from the output directory. The data files
//! a caption links to are the ones those commands write beside the figure.

use crate::cli::design::stability;
use crate::cli::{design, erom, thrust};
use ambrotor::modal::ModalOptions;
use ambrotor::report::{figures, Figure};
use ambrotor::study::{CampbellCurves, Study};

/// What the page's figures are drawn from: the study, the design's speed grid and the modes
/// table's count (`report --count`).
pub(crate) struct FigureInputs<'a> {
    pub study: &'a Study,
    pub speeds_hz: &'a [f64],
    pub count: usize,
}

/// The force step of the report's thrust section, N.
pub(crate) const THRUST_STEP_N: f64 = 10.0;

/// The stems of the figures whose command writes a CSV of the same stem.
const WITH_CSV: [&str; 5] = [
    "mode_shapes",
    "campbell",
    "thrust_frf",
    "thrust_step",
    stability::STEM,
];

impl FigureInputs<'_> {
    /// The figure of file stem `stem`, drawn from the study's results; None when the report
    /// did not compute what it shows (no design, no thrust axis, no EROM).
    pub(crate) fn figure(&self, stem: &str) -> Option<Figure> {
        let (study, name) = (self.study, self.study.spec.name.as_str());
        let design = || study.computed_design(self.speeds_hz);
        match stem {
            "mode_shapes" => {
                let opts = ModalOptions {
                    count: self.count,
                    basis: None,
                };
                Some(figures::mode_shapes(&study.mode_shapes(0.0, &opts).ok()?))
            }
            "erom_modes" => {
                let spec = &study.spec;
                if !spec.bearings.is_empty() && spec.ambs.is_empty() {
                    return None;
                }
                let e = study.erom().ok()?;
                let fe = e.summary().ok()?.frequencies_hz.fe;
                Some(erom::modes_figure(e, &fe, name))
            }
            "campbell" => {
                let c = study.critical_speed_campbell(self.speeds_hz).ok()?;
                Some(figures::campbell(&CampbellCurves::from(&*c), name))
            }
            "thrust_frf" | "thrust_step" => {
                let r = study.thrust_response(THRUST_STEP_N)?.ok()?;
                let [a, b] = thrust::figures(&r, THRUST_STEP_N);
                [a, b].into_iter().find(|(s, _)| *s == stem).map(|p| p.1)
            }
            s if s == stability::STEM => Some(stability::figure(
                design()?.analyses.whole_rotor.as_ref()?,
                name,
            )),
            s if s.starts_with("frf_") => {
                let d = design()?;
                let eq = study.equivalent_bearings(self.speeds_hz).ok()?;
                let r = d
                    .analyses
                    .responses
                    .iter()
                    .find(|r| design::response_stem(r) == s)?;
                Some(design::response_figure(r, d.synthesis.law, name, eq))
            }
            _ => design::loop_figures(design()?, name)
                .ok()?
                .into_iter()
                .find(|(s, _)| *s == stem)
                .map(|p| p.1),
        }
    }
}

/// The data files written beside the figure `stem`: its PNG, and its CSV where its command
/// writes one.
pub(crate) fn data_links(stem: &str) -> Vec<String> {
    let mut links = vec![format!("{stem}.png")];
    if WITH_CSV.contains(&stem) || stem.starts_with("frf_") {
        links.insert(0, format!("{stem}.csv"));
    }
    links
}
