//! Which controller of the rotor file runs: its radial law alone (what the paper calls the
//! "PID", eq. 27, whatever law the file gives), or with the LQ state feedback of the vibration
//! controller on top (the full state measured: the ideal LQ), or with the LQG (the LQ on the
//! Kalman filter's estimate, what a DSP runs) (paper §6, docs/method.md §6).
//!
//! One type for the library, the JSON (`"pid"`, `"lq"`, `"lqg"`), the command line
//! (`--controller pid|lq|lqg`, clap's `ValueEnum` with the `cli` feature) and Python (its
//! [`FromStr`]). Tables and captions name the controller by the file's law
//! ([`ControllerKind::label_for`]), not by the paper's word "PID".

use crate::input::{ControllerLaw, RotorSpec};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which controller runs (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// The file's radial law alone.
    Pid,
    /// The radial law + LQ, the full state measured (ideal).
    Lq,
    /// The radial law + LQG, the Kalman filter's estimate (what a DSP runs).
    Lqg,
}

/// A name that is not a controller kind.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown controller `{0}`: expected pid, lq or lqg")]
pub struct UnknownController(pub String);

impl ControllerKind {
    /// Every kind, in the order the tables list them.
    pub const ALL: [Self; 3] = [Self::Pid, Self::Lq, Self::Lqg];

    /// The name of the JSON, the command line and the file names: `pid`, `lq`, `lqg`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pid => "pid",
            Self::Lq => "lq",
            Self::Lqg => "lqg",
        }
    }

    /// The label in the paper's words (the radial law called "PID"); tables of a rotor file
    /// use [`ControllerKind::label_for`].
    pub fn label(self) -> &'static str {
        match self {
            Self::Pid => "PID",
            Self::Lq => "PID+LQ (ideal)",
            Self::Lqg => "PID+LQG",
        }
    }

    /// The label naming the radial law `law`: `PID`, `transfer function + LQG`, ….
    pub fn label_with(self, law: &str) -> String {
        match self {
            Self::Pid => law.to_string(),
            Self::Lq => format!("{law} + LQ (ideal)"),
            Self::Lqg => format!("{law} + LQG"),
        }
    }

    /// The label naming the radial law of the rotor file `spec` (module doc).
    pub fn label_for(self, spec: &RotorSpec) -> String {
        self.label_with(radial_law_name(spec))
    }
}

/// The short name of the radial law of `spec`'s AMBs: `PID` (the paper's lead-lag, eq. 27, or a
/// PID with a filtered derivative), `transfer function`, `state-space`; `per-AMB laws` when the
/// AMBs run laws of different kinds.
pub fn radial_law_name(spec: &RotorSpec) -> &'static str {
    let name = |law: &ControllerLaw| match law {
        ControllerLaw::LeadLag | ControllerLaw::Pid { .. } => "PID",
        ControllerLaw::Transfer { .. } => "transfer function",
        ControllerLaw::StateSpace { .. } => "state-space",
    };
    let radial = &spec.controller.radial;
    let mut names = spec.ambs.iter().map(|a| name(&radial.for_amb(&a.name).law));
    let first = names
        .next()
        .unwrap_or_else(|| name(&radial.for_amb("").law));
    if names.all(|n| n == first) {
        first
    } else {
        "per-AMB laws"
    }
}

impl fmt::Display for ControllerKind {
    /// The name ([`ControllerKind::name`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerKind {
    type Err = UnknownController;

    /// `pid`, `lq` or `lqg`, in any case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownController(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_labels_name_the_law() {
        for k in ControllerKind::ALL {
            assert_eq!(k.name().parse::<ControllerKind>(), Ok(k));
            assert_eq!(k.to_string(), k.name());
            let json = serde_json::to_string(&k).expect("json");
            assert_eq!(json, format!("\"{}\"", k.name()));
            assert_eq!(
                serde_json::from_str::<ControllerKind>(&json).expect("back"),
                k
            );
        }
        assert_eq!("LQG".parse::<ControllerKind>(), Ok(ControllerKind::Lqg));
        assert!("all".parse::<ControllerKind>().is_err());
        assert_eq!(
            ControllerKind::Lqg.label_with("transfer function"),
            "transfer function + LQG"
        );
    }
}
