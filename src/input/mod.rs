//! The rotor file (TOML, SI units; every key in `docs/rotor-file.md`): parsing and validation.
//!
//! ```no_run
//! let spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
//! println!("{} m long", spec.length());
//! ```

mod controller;
mod error;
mod impeller;
mod keypath;
pub mod limits;
pub mod low_pass;
pub mod notch_filter;
mod operating;
mod plausibility;
mod raw;
mod rejection;
mod ross;
mod sim;
mod spec;
mod validate;
mod write;

pub use controller::{
    AmbController, ChainSpec, ControllerLaw, Discretisation, LawSource, RadialControllers,
};
pub use error::{KeyLocations, RotorFileError};
pub use impeller::{Impeller, StageKind};
pub use low_pass::LowPass;
pub use notch_filter::NotchFilter;
pub use operating::{OperatingRange, Orientation};
pub use plausibility::plausibility_warnings;
pub use rejection::{RejectionMode, UnbalanceRejection};
pub use ross::{load_ross, parse_ross};
pub use sim::{BackupBearing, RunupSpec, SimSpec, Unbalance, UnbalanceAmount};
pub use spec::*;
pub use validate::parse_rotor;
pub use write::rotor_toml;

use std::path::Path;

/// Reads and validates a rotor file.
pub fn load(path: impl AsRef<Path>) -> Result<RotorSpec, RotorFileError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| RotorFileError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_rotor(&text, &path.display().to_string())
}
