//! Controllers of the radial AMB axes (paper §5, method.md §5): the double lead-lag "PID"
//! (eq. 27), the sensor filter, and the LQ / LQG designs on the augmented system (eq. 30-33).

mod leadlag;

pub use leadlag::{LeadLag, SensorFilter};
