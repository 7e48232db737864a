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
pub mod verdict;

pub use chain::{AxisChain, SignalChain, DEFAULT_SAMPLE_RATE_HZ};
pub use controller::{ControllerKind, DigitalController, Discretisation};
pub use design::{ControlDesign, ControllerFailure, ScheduledPoint};
pub use engine::{
    run, substeps, History, RunOptions, RunResult, SpeedProfile, Touchdown, Whirl, MAX_OMEGA_H,
};
pub use magnet::MagnetAxis;
pub use rotor::NonlinearRotor;
pub use scenario::{Levitation, Peak, Scenario, Simulation, Summary, DROP_FAULT_S};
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
    #[error("{0}")]
    Invalid(String),
}
