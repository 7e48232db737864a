//! Modal analysis of the FE rotor: undamped plane modes, modes at a speed (whirl, damping, shapes,
//! modal masses), and the Campbell diagram with critical speeds.

mod basis;
mod branch;
mod campbell;
mod conservative;
mod continuation;
mod coords;
mod energy;
mod low;
mod modes;
mod partial;
mod pencil;
mod refine;
mod solver;
mod static_correction;

pub use basis::{ModalError, PlaneModes};
pub use campbell::{Branch, Campbell, CampbellMethod, CriticalSpeed, ModalOptions};
pub use modes::{Modes, RigidBodyKind, RigidBodyMode};
pub use refine::Root;
pub use solver::{Mode, ReducedRotor, SpeedModes, Whirl};
pub use static_correction::ResidualFlexibility;
