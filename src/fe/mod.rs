//! Finite elements of the rotor: Timoshenko beams, rigid disks, linear supports, and the harmonic
//! response (receptance) of the assembled model.

mod accuracy;
mod beam;
mod harmonic;
mod mesh;
mod model;

pub use beam::{BeamElement, Mat4};
pub use harmonic::{dof, BandLu, Dof, DynamicStiffness, HarmonicError, Receptance};
pub use mesh::Mesh;
pub use model::{x_plane_index, FeModel, MassProperties, NodalBearing};
