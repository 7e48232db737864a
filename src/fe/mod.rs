//! Finite elements of the rotor: Timoshenko beams, rigid disks, linear supports.

mod beam;
mod mesh;
mod model;

pub use beam::{BeamElement, Mat4};
pub use mesh::Mesh;
pub use model::{x_plane_index, FeModel, MassProperties, NodalBearing};
