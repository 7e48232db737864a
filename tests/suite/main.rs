//! All integration tests in one binary (one link against faer instead of one per file).

mod common;
mod control;
mod control_laws;
mod design;
mod erom;
mod example_rotor;
mod fe_free_free;
mod fe_harmonic;
mod fe_mass;
mod fe_rotating;
mod input_controller;
mod input_errors;
mod linalg_care;
mod multibody;
mod standards;
mod statespace_algebra;
mod statespace_freqresp;
mod ufu_amb_rig;
