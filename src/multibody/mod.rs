//! The nonlinear multibody EROM by the constraint addition method and its numerical
//! linearisation (paper §3.2-3.3, eq. 5-26; `docs/method.md` §3-4).
//!
//! Every body, the reference body A and each element B_j, is a 6-DOF rigid body with mass `m`
//! and inertia `diag(J, J, P)` in its axes (the EROM's `inertia_x`, `inertia_y`, `inertia_z`),
//! obeying Newton–Euler (eq. 5-8): `m V̇ = F`, `J Ω̇ + Ω̃ J Ω = N`. Stacked, `M^H dH/dt = F^H`
//! (eq. 9-12). The EROM kinematics tie them to the generalised velocities
//! `S = (V_O, Ω_A, q̇)` (eq. 13): body j sits at `r_O + R_N (ℓ_j e_z + Σ_r u_r(z_j) q_r)` and is
//! turned by `R_N R_t(Σ_r s_r(z_j) q_r) R_z(θ)` (the private `body` module states the
//! kinematics). This gives
//! `H = H_S(Q) S` (eq. 15), `M^S = H_Sᵀ M^H H_S` (16), `F^S = H_Sᵀ (F^H − M^H dH_S/dt S)` plus
//! the modal springs `−μ_r ω_r² q_r` (17), `M^S Ṡ = F^S` (14), `Q̇ = L S` (19), and the
//! first-order system `dX/dt = f(X, U)`, `X = (S, Q)` (20, 23): [`MultibodyModel::rhs`].
//!
//! Attitude: `R_N` is A's *non-spinning* frame, a unit quaternion (valid for any rotation,
//! no singular attitude) whose angular velocity has no component along the rotor axis, plus the
//! spin angle θ about that axis. Every body is axisymmetric, so its inertia is the same in the
//! non-spinning and the spinning axes; θ appears nowhere in `f`, steady spin is an
//! equilibrium, and the linearisation at speed Ω is time-invariant. The modal coordinates
//! are N-frame (non-rotating) coordinates, like `LinearErom`'s; the modal damping acts on them,
//! so it is non-rotating damping, as in `LinearErom`.
//!
//! Inputs U: lateral forces (inertial x or y) at any z, the axial force on A, the motor torque
//! on A about its axis or, with [`SpinDrive::Speed`], the prescribed spin acceleration; gravity
//! `−g e_z` optional. Outputs: inertial lateral displacements of the axis at any z.
//!
//! [`linearize`] gives `A_c, B_c, C_c` (eq. 24-26) by central differences and the radial model
//! in the coordinates and sign convention of [`crate::erom::LinearErom`]
//! (`q = (x_A, φ_A, q_x.., y_A, ψ_A, q_y..)`, `φ = dx/dz`, `ψ = dy/dz`, spin about +z, state
//! `(q, q̇)`).

mod assembly;
mod body;
mod elastic;
mod lanes;
mod linearize;
mod model;
mod reduced;
mod simulate;

pub use linearize::{linearize, step, Coupling, LinearizedModel};
pub use model::{Energy, MultibodyModel, MultibodyWork, SpinDrive, Station};
pub use simulate::{rk4, rk4_step, rk4_step_into, Rk4Work, Trajectory};

/// Why a multibody model could not be built, linearised or simulated.
#[derive(Debug, thiserror::Error)]
pub enum MultibodyError {
    #[error("station z = {z} m is outside the rotor (0 to {length} m)")]
    Outside { z: f64, length: f64 },
    #[error("{what} must be finite, got {value}")]
    NonFinite { what: String, value: f64 },
    #[error("the EROM bodies are not axisymmetric (inertia_x ≠ inertia_y): the spin angle would not drop out")]
    NotAxisymmetric,
    #[error("{what} has {got} entries, the model needs {expected}")]
    Length {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("the time step must be positive and finite, got {0}")]
    TimeStep(f64),
    #[error("the right-hand side is not finite at t = {t} s (singular generalised mass M^S, or diverging motion)")]
    NotFinite { t: f64 },
    #[error("the eigenvalues of the linearised model did not converge")]
    Eigen,
}
