//! The `ambrotor` command-line program. Every subcommand is in `cli/`.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
