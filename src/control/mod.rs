//! Controllers of the radial AMB axes (paper §5, docs/method.md §5) and their signal chain: the
//! actuator force law, the double lead-lag "PID" (eq. 27), the PID with a filtered derivative, a
//! transfer function, a state-space controller ([`Controller`] holds any of them), the sensor
//! filter, amplifier and sensor lags, delays, the sampled-data loop, and the loop's frequency
//! responses ([`LoopTransfer`], and to disturbances [`DisturbanceLoop`]). The LQ / LQG designs on the augmented system are in
//! `closedloop`; which of the three controllers runs is a [`ControllerKind`].

mod actuator;
pub mod band_stop;
mod chain;
mod disturbance;
mod error;
mod kind;
mod law;
mod leadlag;
mod loop_transfer;
pub mod low_pass;
pub mod notch;
mod pid;
mod sampled;
mod transfer;

pub use actuator::{first_order_lag, pade_delay, Actuator};
pub use chain::{
    amplifier, analog_plant, block_diagonal, delay_factor, delay_pade, sensor, AxisChain,
    LoopAsBuilt, RateSource, SignalChain, DEFAULT_SAMPLE_RATE_HZ,
};
pub use disturbance::{zoh_fundamental, DisturbanceLoop};
pub use error::ControllerError;
pub use kind::{radial_law_name, ControllerKind, UnknownController};
pub use law::{check_file_laws, load_rotor, parse_rotor, Controller};
pub use leadlag::{LeadLag, SensorFilter};
pub use loop_transfer::LoopTransfer;
pub use pid::Pid;
pub use sampled::{discrete_controller, loop_plant, sampled_plant, zoh_with_delays};
pub use transfer::{polynomial, TransferFunction};
