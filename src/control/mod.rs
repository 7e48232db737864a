//! Controllers of the radial AMB axes (paper §5, method.md §5): the actuator force law, the
//! double lead-lag "PID" (eq. 27), the sensor filter, amplifier/sensor lags and delay blocks.
//! The LQ / LQG designs on the augmented system are in `closedloop`.

mod actuator;
mod leadlag;

pub use actuator::{first_order_lag, pade_delay, Actuator};
pub use leadlag::{LeadLag, SensorFilter};
