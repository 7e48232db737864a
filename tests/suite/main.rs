//! All integration tests in one binary (one link against faer instead of one per file).

mod browser;
mod cli;
mod closed_loop_blocks;
mod common;
mod control;
mod control_laws;
mod design;
mod design_failures;
mod erom;
mod erom_failures;
mod example_rotor;
mod fe_free_free;
mod fe_harmonic;
mod fe_mass;
mod fe_rotating;
mod fe_tapered;
mod input_controller;
mod input_errors;
mod linalg_care;
mod mesh_convergence;
mod multibody;
mod ross_import;
mod standards;
mod statespace_algebra;
mod statespace_freqresp;
mod ufu_amb_rig;
