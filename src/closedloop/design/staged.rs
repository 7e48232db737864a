//! The design's two cached stages: the controller synthesis ([`synthesis_on`]: the PID tuning,
//! the critical speeds it is made at, the LQ weight and the Kalman filter's recovery) and its
//! closed-loop analyses ([`design_of_synthesis`]), so that a front end that needs only the
//! controllers (API 617 Level I) computes only the first, and one that needs both computes the
//! first once.

use super::critical::{check_operating_range, rotor_only};
use super::{CriticalSpeeds, Design, DesignError, DesignOptions, Designer, Synthesis};
use crate::erom::Erom;
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::modal::Campbell;

/// The controller synthesis and the critical speeds it was made at (what its analyses need).
pub struct SynthesisStage {
    pub synthesis: Synthesis,
    pub critical: CriticalSpeeds,
    /// The rotor-only crossings to list (empty for a rotor without `[[bearing]]` supports).
    pub rotor_only_hz: Vec<f64>,
}

/// The synthesis of the design over `speeds_hz` on an identified EROM: the PID tuned
/// ([`Designer::new`]), the LQ targets the elastic 1× crossings of `campbell` (an open-loop
/// Campbell diagram on [`Designer::critical_speed_grid`]) with PID alone's crossings on the
/// whole rotor `model`, the LQ weight and the Kalman filter's recovery searched there.
pub fn synthesis_on(
    spec: &RotorSpec,
    model: &FeModel,
    erom: &Erom,
    campbell: &Campbell,
    speeds_hz: &[f64],
    options: &DesignOptions,
) -> Result<SynthesisStage, DesignError> {
    let targets = || Ok(Designer::elastic_critical_speeds(campbell));
    synthesis_with(spec, model, erom, speeds_hz, options, targets)
}

/// [`synthesis_on`] with the LQ targets from `targets`, asked for after the tuning (so that a
/// rotor that cannot be tuned is refused for that before its Campbell diagram is computed).
pub(super) fn synthesis_with(
    spec: &RotorSpec,
    model: &FeModel,
    erom: &Erom,
    speeds_hz: &[f64],
    options: &DesignOptions,
    targets: impl FnOnce() -> Result<Vec<f64>, DesignError>,
) -> Result<SynthesisStage, DesignError> {
    check_operating_range(spec, speeds_hz)?;
    crate::computations::count_synthesis();
    let d = Designer::new(spec, erom, options)?;
    let targets = targets()?;
    let rotor_only_hz = rotor_only(spec, &targets);
    let top = speeds_hz.iter().copied().fold(0.0, f64::max);
    let critical = d.synthesis_critical_speeds(model, targets, top)?;
    let weight = d.choose_weight(&critical)?;
    let synthesis = d.synthesize(&critical, weight)?;
    Ok(SynthesisStage {
        synthesis,
        critical,
        rotor_only_hz,
    })
}

/// The design over `speeds_hz`: the closed-loop analyses of `stage`'s synthesis on the loop it
/// was made on ([`Designer::of_synthesis`]: no tuning, no search of its own), the whole-rotor
/// verdicts on `model`.
pub fn design_of_synthesis(
    spec: &RotorSpec,
    model: &FeModel,
    erom: &Erom,
    stage: &SynthesisStage,
    speeds_hz: &[f64],
) -> Result<Design, DesignError> {
    let d = Designer::of_synthesis(spec, erom, &stage.synthesis)?;
    let synthesis = stage.synthesis.clone();
    let mut design = d.analyse_synthesis(Some(model), &stage.critical, synthesis, speeds_hz)?;
    design.analyses.critical.rotor_only_hz = stage.rotor_only_hz.clone();
    Ok(design)
}
