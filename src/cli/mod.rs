//! Command-line interface: argument parsing and dispatch; each subcommand in its own file.

mod args;
mod campbell;
mod common;
mod design;
mod erom;
mod export;
mod frf;
mod import_ross;
mod info;
mod modes;
mod page;
mod rejection;
mod report;
mod simulate;
mod stability;
mod statespace;
mod thrust;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Flexible rotors on active magnetic bearings: FE model, modes, Campbell diagram, EROM, control.
#[derive(Parser, Debug)]
#[command(name = "ambrotor", version, about, long_about = None)]
struct Cli {
    /// No progress bars and no "wrote FILE" lines on stderr (for scripts; warnings and errors
    /// stay).
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Mass, centre of gravity, inertias and mesh of a rotor.
    Info(info::Args),
    /// Natural frequencies, damping, whirl and mode shapes at one speed.
    Modes(modes::Args),
    /// Campbell diagram over a speed range, with critical speeds.
    Campbell(campbell::Args),
    /// The EROM (Extended Reduced Order Physical Model): Table 1, residuals, FE vs EROM.
    Erom(erom::Args),
    /// The linear radial model A, B, C, D of a rotor with [[amb]] and [[sensor]] (free
    /// mechanical rotor, or with --amb the AMB plant).
    Statespace(statespace::Args),
    /// Receptance of the full FE model between two stations: Bode plot and CSV.
    Frf(frf::Args),
    /// The thrust axis with its PD controller (eq. 34): frequency and step responses.
    Thrust(thrust::Args),
    /// PID levitation and LQ vibration control: closed-loop stability, responses, sensitivity.
    Design(design::Args),
    /// Everything in one command: info, modes, Campbell diagram, EROM, control design, thrust,
    /// run-up; files and report.html in --out DIR.
    Report(report::Args),
    /// Convert a rotor saved by ROSS 3.x (`Rotor.save`) into an ambrotor rotor file.
    ImportRoss(import_ross::Args),
    /// Time simulation: levitation, unbalance response or run-up under the digital controller.
    Simulate(simulate::Args),
    /// The digital controllers as JSON matrices and portable C99 (controller.h, controller.c).
    ExportController(export::Args),
    /// API 617 Level I stability: log decrement against the impellers' cross-coupling, Q0, QA.
    Stability(stability::Args),
    /// Unbalance rejection: the run-up with and without the generalized notch filter.
    Rejection(rejection::Args),
}

pub fn run() -> ExitCode {
    let cli = Cli::parse();
    common::set_quiet(cli.quiet);
    let result = match cli.command {
        Command::Info(a) => info::run(&a),
        Command::Modes(a) => modes::run(&a),
        Command::Campbell(a) => campbell::run(&a),
        Command::Erom(a) => erom::run(&a),
        Command::Report(a) => report::run(&a),
        Command::Design(a) => design::run(&a),
        Command::Statespace(a) => statespace::run(&a),
        Command::Frf(a) => frf::run(&a),
        Command::Thrust(a) => thrust::run(&a),
        Command::ImportRoss(a) => import_ross::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::ExportController(a) => export::run(&a),
        Command::Stability(a) => stability::run(&a),
        Command::Rejection(a) => rejection::run(&a),
    };
    // A failed write to stdout fails the run, after its other errors.
    let result = result.and_then(|()| common::stdout_status());
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            common::note(&format!("error: {e}"));
            for cause in e.chain().skip(1) {
                common::note(&format!("  caused by: {cause}"));
            }
            ExitCode::FAILURE
        }
    }
}
