//! The name of the radial law a run-up's controllers run (what "PID" stands for in it).

use crate::input::{ControllerLaw, RotorSpec};

/// The name of the radial law the rotor file gives (what "PID" stands for in the run-up).
pub fn law_name(law: &ControllerLaw) -> &'static str {
    match law {
        ControllerLaw::LeadLag => "double lead-lag (eq. 27)",
        ControllerLaw::Pid { .. } => "PID with a filtered derivative",
        ControllerLaw::Transfer { .. } => "transfer-function controller",
        ControllerLaw::StateSpace { .. } => "state-space controller",
    }
}

/// The name of the radial law the rotor file's AMBs run ([`law_name`] of each AMB's law, its
/// override or the common one; `per-AMB laws of different kinds` when they differ).
pub fn law_of(spec: &RotorSpec) -> &'static str {
    let radial = &spec.controller.radial;
    let mut names = spec
        .ambs
        .iter()
        .map(|a| law_name(&radial.for_amb(&a.name).law));
    let first = names.next().unwrap_or_else(|| law_name(&radial.law));
    if names.all(|n| n == first) {
        first
    } else {
        "per-AMB laws of different kinds"
    }
}
