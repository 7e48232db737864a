//! The `ambrotor` command-line program. Every subcommand is in `cli/`.

mod cli;

fn main() -> std::process::ExitCode {
    ignore_file_size_signal();
    cli::run()
}

/// A write beyond the file-size limit (`ulimit -f`) raises `SIGXFSZ`, whose default action
/// kills the process mid-write. Ignored, the write fails with `EFBIG` instead, and the atomic
/// writer removes its temporary file and the command reports the error, as for a full disk.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: `signal` with `SIG_IGN` installs no handler code; it runs before any thread.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
