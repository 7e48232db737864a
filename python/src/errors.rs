//! The library's typed errors as Python exceptions: one base, `ambrotor.AmbrotorError`, and a
//! subclass per kind of failure an engineer acts on differently:
//!
//! - `InputError`: a request the library refuses (speeds that do not increase, a station not on
//!   the rotor, an unknown scenario or controller, a model too large for what was asked);
//!   `RotorFileError`, its subclass, a bad rotor file, with `file`, `line`, `column`, `key` and
//!   `reason` (None for a file that could not be read);
//! - `DesignError`: a controller that cannot be designed or a rotor that cannot stand
//!   (statically unstable supports, no tuning, an EROM that does not reproduce the FE model);
//! - `SimulationError`: a time simulation that cannot be set up or run;
//! - `NumericsError`: a numerical kernel that failed (eigenvalues, Riccati equations, lost
//!   accuracy of the modal solve).
//!
//! Every exception carries the library's message (the CLI's text) and `variant`, the name of the
//! library's error variant (`"SpeedsNotIncreasing"`, `"TooLarge"`, ...), so that a script can
//! tell the cases apart without parsing the text.

use ambrotor::closedloop::DesignError as LibDesignError;
use ambrotor::erom::EromError;
use ambrotor::input::RotorFileError as LibFileError;
use ambrotor::modal::ModalError;
use ambrotor::sim::SimError;
use ambrotor::study::{LinearModelError, StudyError};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    _native,
    AmbrotorError,
    PyException,
    "An error of ambrotor (the CLI's text); `variant` names the library's error."
);
create_exception!(
    _native,
    InputError,
    AmbrotorError,
    "A request or an input the library refuses."
);
create_exception!(
    _native,
    RotorFileError,
    InputError,
    "An error in a rotor file: `file:line:column: `key`: reason`, with those attributes."
);
create_exception!(
    _native,
    DesignError,
    AmbrotorError,
    "A controller that cannot be designed, or a rotor that cannot stand on its supports."
);
create_exception!(
    _native,
    SimulationError,
    AmbrotorError,
    "A time simulation that cannot be set up or run."
);
create_exception!(
    _native,
    NumericsError,
    AmbrotorError,
    "A numerical kernel that failed (eigenvalues, Riccati equations, accuracy)."
);

/// The kind of a library error: which exception class it is raised as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Input,
    Design,
    Simulation,
    Numerics,
}

/// The variant's name: the leading identifier of its `Debug` form.
pub fn variant(debug: &str) -> String {
    debug
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

fn modal(e: &ModalError) -> (Kind, String) {
    use ModalError as M;
    let kind = match e {
        M::SpeedsNotFinite
        | M::SpeedsNotIncreasing
        | M::SpeedNotFinite(_)
        | M::TooManyForPartial { .. }
        | M::TooLarge { .. } => Kind::Input,
        M::Unstable(_) | M::UnstableSupports { .. } => Kind::Design,
        _ => Kind::Numerics,
    };
    (kind, variant(&format!("{e:?}")))
}

fn erom(e: &EromError) -> (Kind, String) {
    match e {
        EromError::Modal(m) => modal(m),
        _ => (Kind::Design, variant(&format!("{e:?}"))),
    }
}

fn design(e: &LibDesignError) -> (Kind, String) {
    use LibDesignError as D;
    match e {
        D::Modal(m) => modal(m),
        D::Erom(x) => erom(x),
        D::Eigen { .. } | D::Dare { .. } | D::Care(_) | D::StateSpace(_) => {
            (Kind::Numerics, variant(&format!("{e:?}")))
        }
        D::Controller(c) => (Kind::Design, variant(&format!("{c:?}"))),
        _ => (Kind::Design, variant(&format!("{e:?}"))),
    }
}

fn sim(e: &SimError) -> (Kind, String) {
    match e {
        SimError::Design(d) => design(d),
        SimError::Eigen { .. } | SimError::StateSpace(_) => {
            (Kind::Numerics, variant(&format!("{e:?}")))
        }
        SimError::Station(_) | SimError::Size(_) => (Kind::Input, variant(&format!("{e:?}"))),
        _ => (Kind::Simulation, variant(&format!("{e:?}"))),
    }
}

pub fn raise(kind: Kind, variant: &str, message: String) -> PyErr {
    let err = match kind {
        Kind::Input => InputError::new_err(message),
        Kind::Design => DesignError::new_err(message),
        Kind::Simulation => SimulationError::new_err(message),
        Kind::Numerics => NumericsError::new_err(message),
    };
    Python::with_gil(|py| {
        // Setting an attribute of a fresh exception object cannot fail.
        let _ = err.value(py).setattr("variant", variant);
    });
    err
}

/// A rotor file's error as `RotorFileError`, with its location and key.
pub fn file_error(e: LibFileError) -> PyErr {
    let err = RotorFileError::new_err(e.to_string());
    Python::with_gil(|py| {
        let v = err.value(py);
        let (file, line, column, key, reason) = match &e {
            LibFileError::Invalid {
                file,
                line,
                column,
                key,
                reason,
            } => (
                file.clone(),
                Some(*line),
                Some(*column),
                Some(key.clone()),
                Some(reason.clone()),
            ),
            LibFileError::Io { file, .. } => (file.display().to_string(), None, None, None, None),
        };
        let _ = v.setattr("file", file);
        let _ = v.setattr("line", line);
        let _ = v.setattr("column", column);
        let _ = v.setattr("key", key);
        let _ = v.setattr("reason", reason);
        let _ = v.setattr("variant", variant(&format!("{e:?}")));
    });
    err
}

/// A linear model's error: a station name the rotor does not have is a refused request, a
/// failed plant or receptance a design or numerics error.
fn linear_model(e: &LinearModelError) -> (Kind, String) {
    use LinearModelError as L;
    let kind = match e {
        L::NoDirection { .. }
        | L::BadDirection { .. }
        | L::UnknownStation { .. }
        | L::NotANode { .. } => Kind::Input,
        L::Plant(_) => Kind::Design,
        L::StateSpace(_) | L::Harmonic(_) => Kind::Numerics,
    };
    (kind, variant(&format!("{e:?}")))
}

/// A study's error as the exception of its kind.
pub fn study_error(e: StudyError) -> PyErr {
    let (kind, name) = match &e {
        StudyError::Input(_) => (Kind::Input, String::new()),
        StudyError::Modal(m) => modal(m),
        StudyError::Erom(x) => erom(x),
        StudyError::Design(d) => design(d),
        StudyError::Sim(s) => sim(s),
        StudyError::LinearModel(l) => linear_model(l),
        StudyError::StaticLoad(l) => (Kind::Design, variant(&format!("{l:?}"))),
        StudyError::Export(x) => (Kind::Numerics, variant(&format!("{x:?}"))),
        StudyError::NoUnbalanceRejection { .. } => (Kind::Input, variant(&format!("{e:?}"))),
    };
    match e {
        StudyError::Input(f) => file_error(f),
        e => raise(kind, &name, e.to_string()),
    }
}

/// A request refused by the bindings themselves (an unknown name, a missing argument).
pub fn input_error(message: impl std::fmt::Display, variant: &str) -> PyErr {
    raise(Kind::Input, variant, message.to_string())
}

/// Any error of the library converted to a study's error.
pub fn lib_error(e: impl Into<StudyError>) -> PyErr {
    study_error(e.into())
}

/// An error of a design stage (tuning, plant, state space) as the design's error.
pub fn design_error(e: impl Into<LibDesignError>) -> PyErr {
    study_error(StudyError::Design(e.into()))
}
