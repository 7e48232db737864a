//! The rotor file (TOML, SI units; every key in `docs/rotor-file.md`): parsing and validation.
//!
//! ```no_run
//! let spec = ambrotor::input::load("examples/seed_rotor.toml").unwrap();
//! println!("{} m long", spec.length());
//! ```

mod error;
mod raw;
mod sim;
mod spec;
mod validate;

pub use error::RotorFileError;
pub use sim::{BackupBearing, RunupSpec, SimSpec, Unbalance, UnbalanceAmount};
pub use spec::*;
pub use validate::parse_rotor;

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
