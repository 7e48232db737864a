//! Typed errors of the state-space module.

use std::fmt;

use crate::linalg::expm::ExpmError;

/// Which kind of signal a name or count refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignalKind {
    /// A state `x`.
    State,
    /// An input `u`.
    Input,
    /// An output `y`.
    Output,
}

impl fmt::Display for SignalKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SignalKind::State => "state",
            SignalKind::Input => "input",
            SignalKind::Output => "output",
        })
    }
}

/// Everything that can go wrong when building, combining or evaluating a [`super::StateSpace`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateSpaceError {
    /// A matrix has the wrong shape.
    #[error("{matrix} is {got_rows}×{got_cols}, expected {want_rows}×{want_cols}")]
    Dimension {
        /// Which matrix (or operand) is wrong, e.g. `"B"` or `"feedback: other.D"`.
        matrix: String,
        /// Rows found.
        got_rows: usize,
        /// Columns found.
        got_cols: usize,
        /// Rows expected.
        want_rows: usize,
        /// Columns expected.
        want_cols: usize,
    },
    /// A matrix entry is NaN or infinite.
    #[error("{matrix}[{row}, {col}] is not finite")]
    NonFinite {
        /// Which matrix.
        matrix: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
    },
    /// A list of names has the wrong length.
    #[error("{got} {kind} names given for {want} {kind}s")]
    NameCount {
        /// Kind of signal.
        kind: SignalKind,
        /// Names given.
        got: usize,
        /// Signals in the system.
        want: usize,
    },
    /// Two signals of the same kind share a name, or a name is empty.
    #[error("{kind} name {name:?} is empty or used twice")]
    BadName {
        /// Kind of signal.
        kind: SignalKind,
        /// The offending name.
        name: String,
    },
    /// No signal of this kind has this name.
    #[error("no {kind} named {name:?}")]
    UnknownName {
        /// Kind of signal.
        kind: SignalKind,
        /// The name looked up.
        name: String,
    },
    /// In [`super::connect`], a name occurs in several of the systems; qualify it as `s<k>.<name>`.
    #[error("{kind} name {name:?} occurs in systems {systems:?}; write it as \"s<k>.{name}\"")]
    AmbiguousName {
        /// Kind of signal.
        kind: SignalKind,
        /// The name looked up.
        name: String,
        /// Indices of the systems that have it.
        systems: Vec<usize>,
    },
    /// [`super::connect`] was given no systems.
    #[error("connect needs at least one system")]
    NoSystems,
    /// A sample time is not finite and positive.
    #[error("sample time {0} is not finite and positive")]
    InvalidSampleTime(f64),
    /// Combined systems have different sample times (`None` = continuous).
    #[error("sample times differ: {0:?} and {1:?}")]
    SampleTimeMismatch(Option<f64>, Option<f64>),
    /// The operation needs a continuous-time system.
    #[error("system is discrete-time (dt = {0}); a continuous-time system is needed")]
    NotContinuous(f64),
    /// The interconnection has an algebraic loop `I − D K` that is singular (ill-posed).
    #[error("algebraic loop cannot be solved: I − D·K is singular")]
    AlgebraicLoop,
    /// A matrix that must be inverted is singular (the message says which).
    #[error("singular matrix: {0}")]
    Singular(&'static str),
    /// A frequency is NaN or infinite.
    #[error("frequency {0} is not finite")]
    InvalidFrequency(f64),
    /// The eigenvalue solver did not converge.
    #[error("eigenvalue computation did not converge")]
    Eigen,
    /// The matrix exponential failed (discretisation).
    #[error("matrix exponential: {0}")]
    Expm(#[from] ExpmError),
}
