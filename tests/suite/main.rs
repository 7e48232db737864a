//! All integration tests in one binary (one link against faer instead of one per file).

mod common;
mod control;
mod design;
mod erom;
mod example_rotor;
mod fe_free_free;
mod fe_harmonic;
mod fe_mass;
mod fe_rotating;
mod input_errors;
mod linalg_care;
mod multibody;
mod sim;
mod statespace_algebra;
mod statespace_freqresp;
