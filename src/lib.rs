//! ambrotor: flexible rotors on active magnetic bearings.
//!
//! Data flows one way, and the module tree follows it:
//!
//! ```text
//! input (rotor file) → fe (finite elements) → modal (modes, Campbell)
//!   → erom → multibody → plant → control → closedloop (with its analyses)
//!   → sim (time simulation) → export (digital controller as JSON and C) → study → report
//! ```
//!
//! `statespace` (named linear systems) is used from `plant` on; `study` runs the chain once per
//! rotor file for the front ends (CLI, HTML report, Python).
//! `standards` (stability margins, ISO 14839-3, API 617) judges curves and loop evaluators
//! handed to it; it uses `input` only for the operating range.
//!
//! `linalg` holds numerical kernels (balancing, matrix exponential, Lyapunov and Riccati solvers,
//! banded LDLᵀ, rank-checked least squares, checked dense solves) that faer does not provide;
//! every other module may use it, it uses none of them.
//!
//! Features: `report` (the figures and the HTML page, with plotters) and `cli` (the command-line
//! program, with clap and indicatif; implies `report`), both on by default. The Python module
//! builds the library without them.

pub mod closedloop;
pub mod computations;
pub mod control;
pub mod erom;
pub mod export;
pub mod fe;
pub mod input;
pub mod linalg;
pub mod modal;
pub mod multibody;
pub mod plant;
#[cfg(feature = "report")]
pub mod report;
pub mod sim;
pub mod standards;
pub mod statespace;
pub mod study;
