//! ambrotor: flexible rotors on active magnetic bearings.
//!
//! Data flows one way, and the module tree follows it:
//!
//! ```text
//! input (rotor file) → fe (finite elements) → modal (modes, Campbell)
//!   → erom → multibody → statespace → control → closedloop → analysis → report
//! ```
//!
//! `linalg` holds numerical kernels (balancing, matrix exponential, Lyapunov and Riccati solvers)
//! that faer does not provide; every other module may use it, it uses none of them.

pub mod closedloop;
pub mod control;
pub mod erom;
pub mod export;
pub mod fe;
pub mod input;
pub mod linalg;
pub mod modal;
pub mod multibody;
pub mod plant;
pub mod report;
pub mod sim;
pub mod statespace;
