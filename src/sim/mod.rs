//! Time simulation of the rotor on its AMBs under the digital controller (levitation,
//! unbalance response, run-up through the critical speeds).
//!
//! The continuous plant is the nonlinear multibody EROM of eq. 5-20 (not its linearisation) with
//! the speed prescribed, the nonlinear differential AMB force law with bias, current limit,
//! coil currents ≥ 0 and flux saturation ([`magnet`]), unbalance forces, gravity of a horizontal
//! rotor, and penalty contact with Coulomb friction on the backup bearings ([`contact`],
//! [`rotor`]). The controller is the set of difference equations the DSP would run at
//! the sample rate, with a zero-order hold on the currents ([`controller`]); between samples the
//! plant is integrated by RK4 with the inner step of [`engine`]. [`design`] is the one adapter to
//! `closedloop`; [`scenario`] sets up the three runs and reads their results.

pub mod chain;
pub mod contact;
pub mod controller;
pub mod currents;
pub mod design;
pub mod engine;
pub mod lags;
pub mod magnet;
pub mod notch;
pub mod one_x;
pub mod passage;
pub mod rotor;
pub mod scenario;
pub mod stability;
pub mod static_point;
pub mod stations;
pub mod verdict;

pub use chain::{AxisChain, SignalChain, DEFAULT_SAMPLE_RATE_HZ};
pub use controller::{ControllerKind, DigitalController, Discretisation};
pub use design::{ControlDesign, ControllerFailure, ScheduledPoint};
pub use engine::{
    run, substeps, GapExit, History, RunOptions, RunResult, SpeedProfile, Touchdown, Whirl,
    MAX_OMEGA_H,
};
pub use magnet::MagnetAxis;
pub use rotor::NonlinearRotor;
pub use scenario::{Controllers, Levitation, Peak, Scenario, Simulation, Summary, DROP_FAULT_S};
pub use static_point::{AmbStatic, StaticPoint};
pub use verdict::{BeyondBias, Drop, SteadyState};

/// Why a simulation could not be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Design(#[from] crate::closedloop::DesignError),
    #[error(transparent)]
    Multibody(#[from] crate::multibody::MultibodyError),
    #[error(transparent)]
    StateSpace(#[from] crate::statespace::StateSpaceError),
    #[error("station z = {0} m is not on the rotor")]
    Station(f64),
    /// A simulation parameter out of its range (`what` names it as the file or the flag does).
    #[error("{what} must be {must}, got {value} {unit}")]
    BadValue {
        what: &'static str,
        must: &'static str,
        value: f64,
        unit: &'static str,
    },
    /// The signal chain as built is not valid (its values, or AMBs at different rates).
    #[error(transparent)]
    Chain(#[from] crate::control::ControllerError),
    /// The static (bias-side) currents given do not match the AMB axes.
    #[error("{currents} static currents for {axes} AMB axes")]
    StaticCurrents { currents: usize, axes: usize },
    /// The axis-to-sensor map does not fit the rotor's AMB axes and sensors.
    #[error(
        "{signals} axis sensor signals for {axes} AMB axes and {sensor_signals} sensor signals"
    )]
    AxisSensors {
        signals: usize,
        axes: usize,
        sensor_signals: usize,
    },
    /// More steps than a simulation may have, or no positive duration.
    #[error(transparent)]
    Size(#[from] crate::input::limits::SimulationSizeError),
    /// The plant could not be sampled (zero-order hold with the chain's delays).
    #[error("the sampled plant: {0}")]
    SampledPlant(#[source] crate::control::ControllerError),
    /// The eigenvalues of a loop or model could not be computed.
    #[error("the eigenvalues of {of}: {source}")]
    Eigen {
        of: &'static str,
        source: crate::linalg::error::LinalgError,
    },
    /// The linear EROM's frequencies (for the inner step) could not be computed.
    #[error("the frequencies of the EROM: {0}")]
    EromFrequencies(#[source] crate::modal::ModalError),
    /// A controller asked for was not designed (the stage and the reason).
    #[error("{0}")]
    NotDesigned(crate::sim::ControllerFailure),
    /// The DSP's Kalman filter was designed at another rate than the chain samples at.
    #[error(
        "the Kalman filter was designed for a {designed_hz} Hz sample rate, the chain samples \
         at {chain_hz} Hz"
    )]
    KalmanRate { designed_hz: f64, chain_hz: f64 },
    /// The gain schedule's grid speeds are missing or do not increase.
    #[error("the gain schedule needs increasing grid speeds")]
    GainSchedule,
    /// The unbalance rejection is switched on above the run's end speed.
    #[error("unbalance rejection above {on_above_hz} Hz: the run ends at {end_hz} Hz")]
    RejectionBeyondRun { on_above_hz: f64, end_hz: f64 },
    /// The notch filter's design failed at one speed of its phase table.
    #[error("notch filter at {speed_hz} Hz: {source}")]
    NotchFilter {
        speed_hz: f64,
        source: Box<crate::closedloop::DesignError>,
    },
    /// The notch filter's phase table is not one increasing table of the same axes.
    #[error(
        "the notch filter's phase table needs increasing speeds, one phase parameter of the \
         same axes each"
    )]
    NotchTable,
    /// The loop has no unique static equilibrium (a closed-loop pole at `z = 1`), or Newton's
    /// method on the force law did not converge to one.
    #[error(
        "the static operating point of {0} could not be solved: no unique equilibrium of its \
         loop, or none that Newton's method on the AMB force law converges to"
    )]
    StaticPoint(crate::control::ControllerKind),
    /// An unbalance-rejection run of a file without one.
    #[error("the rotor file has no [controller.unbalance_rejection]")]
    NoRejection,
}
