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
    /// A block-diagonal stack of no blocks.
    #[error("a block-diagonal controller needs at least one block")]
    NoBlocks,
    /// A loop needs one input (AMB current) and one output (sensor) per axis chain.
    #[error(
        "a plant with {inputs} inputs and {outputs} outputs for {chains} axis chains: one input \
         (AMB current) and one output (sensor) per axis"
    )]
    AxisCount {
        inputs: usize,
        outputs: usize,
        chains: usize,
    },
    /// A disturbance loop's plant has no disturbance input or no response output beyond its
    /// axes, or not one chain per axis.
    #[error(
        "a disturbance loop needs {axes} axis chains (got {chains}), the currents then at least \
         one disturbance among its {inputs} inputs, the sensors then at least one response \
         among its {outputs} outputs"
    )]
    DisturbanceLoop {
        axes: usize,
        chains: usize,
        inputs: usize,
        outputs: usize,
    },
    /// The controller's inputs and outputs are not the plant's outputs and inputs.
    #[error(
        "a controller with {controller_inputs} inputs and {controller_outputs} outputs around a \
         plant with {plant_outputs} outputs and {plant_inputs} inputs"
    )]
    Mismatch {
        controller_inputs: usize,
        controller_outputs: usize,
        plant_outputs: usize,
        plant_inputs: usize,
    },
    /// A digital controller in a loop sampled at another rate.
    #[error(
        "a digital controller at sample time {controller_s:e} s in a loop sampled at {loop_s:e} s"
    )]
    SampleTime { controller_s: f64, loop_s: f64 },
    /// A digital controller in an analog loop.
    #[error("a digital controller in a loop without controller.chain.sample_rate_hz")]
    DigitalInAnalogLoop,
    /// The sample rate of the digital controller is not a positive finite number.
    #[error("the sample rate must be positive, got {value} Hz")]
    SampleRate { value: f64 },
    /// A signal-chain value of one AMB axis (`controller.chain.<key>`) out of its range.
    #[error("axis {axis}: controller.chain.{key} must be {must}, got {value}")]
    BadChainValue {
        axis: usize,
        key: &'static str,
        must: &'static str,
        value: f64,
    },
    /// Two AMBs sampled at different rates: one DSP runs every axis at one rate.
    #[error(
        "controller.chain: AMB {amb} is sampled at {rate_hz} Hz, another at {other_hz} Hz; the \
         simulation runs one digital controller at one rate"
    )]
    MixedSampleRates {
        amb: String,
        rate_hz: f64,
        other_hz: f64,
    },
    /// The axes of one loop are sampled at different rates or discretised by different rules.
    #[error("every AMB axis of one loop must have the same sample rate and discretisation")]
    MixedSampling,
    /// An axis index beyond the loop's axes.
    #[error("axis {axis} of a loop of {axes} axes")]
    Axis { axis: usize, axes: usize },
    /// Input delays that are not one finite non-negative value per input.
    #[error("{delays} input delays for {inputs} inputs, each finite and ≥ 0 s")]
    Delays { delays: usize, inputs: usize },
    /// A loop delay of more samples than [`crate::input::limits::MAX_DELAY_SAMPLES`].
    #[error("controller.chain.delay_s: {why}")]
    DelayTooLong { why: String },
    /// A state-space law whose matrices do not have the sizes of its `a`.
    #[error("a state-space controller of order {order}: a must be {order}×{order}, b and c of {order} values")]
    StateSpaceShape { order: usize },
    /// The notch filter acts on a square loop transfer only.
    #[error("the notch filter needs a square loop transfer, got {rows}×{cols}")]
    NotSquare { rows: usize, cols: usize },
    /// The loop's transfer has no inverse at this frequency: no notch filter acts there.
    #[error("the loop's transfer at {frequency_hz:.3} Hz is singular: no notch filter acts there")]
    SingularTransfer { frequency_hz: f64 },
    /// The eigenvalues of a matrix of the loop could not be computed.
    #[error("the eigenvalues of {of}: {source}")]
    Eigen {
        of: &'static str,
        source: crate::linalg::error::LinalgError,
    },
    /// A lead-lag law without a gain (neither given nor tuned).
    #[error(
        "AMB {amb}: a lead-lag controller needs a gain ([controller.pid] gains, or the tuning)"
    )]
    NoGain { amb: String },
    /// A state-space operation failed.
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
}
