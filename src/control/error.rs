//! Typed errors of the controllers and the signal chain.

use crate::statespace::StateSpaceError;

/// A controller or signal-chain block that cannot be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// A transfer function's denominator is empty or its leading coefficient is zero.
    #[error("the denominator must have a non-zero leading coefficient")]
    Denominator,
    /// More zeros than poles: `C(s)` would grow without bound (no realisation).
    #[error("improper transfer function: numerator degree {numerator} above denominator degree {denominator}")]
    Improper {
        numerator: usize,
        denominator: usize,
    },
    /// A coefficient, gain or time is not a finite number (or not positive where it must be).
    #[error("{what} must be {must}, got {value}")]
    BadValue {
        what: &'static str,
        must: &'static str,
        value: f64,
    },
    /// A controller must have one input (displacement) and one output (current).
    #[error("a controller must be SISO, got {inputs} inputs and {outputs} outputs")]
    NotSiso { inputs: usize, outputs: usize },
    /// The plant and the controller do not fit into one loop.
    #[error("loop: {0}")]
    Loop(String),
    /// A state-space operation failed.
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
}
