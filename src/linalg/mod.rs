//! Numerical kernels that faer does not provide (see `docs/dependencies.md`).

pub mod balance;
pub mod band;
pub mod band_lu;
pub mod care;
pub mod dare;
pub mod dense;
pub mod dense_ldlt;
pub mod error;
pub mod expm;
pub mod francis;
pub mod gauss;
pub mod herm_band;
pub mod inertia;
pub mod jacobi;
pub mod lstsq;
pub mod lyapunov;
pub mod memo;
pub mod riccati;

pub use error::{CareError, LinalgError};
