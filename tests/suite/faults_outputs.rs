//! Output streams and files under faults the user's shell can cause: a reader of stderr that
//! goes away (`report … 2>&1 | head -c 100`) and a file-size limit (`ulimit -f`), which the
//! kernel enforces by `SIGXFSZ` and `EFBIG` as a full disk does by `ENOSPC`. Each run must
//! finish or fail with a message and an exit code, never be killed, and leave no truncated file
//! under a final name and no temporary file.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_ambrotor")
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

fn temporaries(dir: &Path) -> Vec<PathBuf> {
    files_under(dir)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().contains("tmp"))
        })
        .collect()
}

/// The report with its stderr's reader gone after the first bytes (the read end of the pipe
/// closed at once: every later message meets `EPIPE`): the run goes on to the end, exit 0,
/// with the page, the run-up section and every figure written, as with a terminal.
#[test]
fn report_survives_a_closed_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(bin())
        .args(["report", "examples/seed_rotor.toml", "--out"])
        .arg(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{status:?}");
    for f in ["info.json", "design.json", "runup.json", "report.html"] {
        let len = dir.path().join(f).metadata().map_or(0, |m| m.len());
        assert!(len > 0, "{f} missing after a closed stderr");
    }
    let page = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(page.trim_end().ends_with("</html>"), "page cut short");
    assert!(temporaries(dir.path()).is_empty());
}

/// `args` run under `ulimit -f blocks` (1 KiB blocks) by `sh`.
fn limited(blocks: u32, args: &[&str]) -> std::process::Output {
    let mut script = format!("ulimit -f {blocks} && exec \"$0\"");
    for i in 1..=args.len() {
        script += &format!(" \"${i}\"");
    }
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(bin())
        .args(args)
        .output()
        .unwrap()
}

/// Beyond the file-size limit: `import-ross` (a 1.4 kB rotor file under a 1 KiB limit) and
/// `export-controller` (controller.c of 13 kB under 8 KiB) fail with exit 1 and "File too
/// large" instead of being killed by `SIGXFSZ` (exit 153 from the shell, a half-written
/// temporary left); no rotor file is left, no file of the export is cut at the limit (every
/// JSON parses), and no temporary remains.
#[test]
fn a_file_size_limit_is_an_error_not_a_kill() {
    let dir = tempfile::tempdir().unwrap();
    let rotor = dir.path().join("rotor.toml");
    let o = limited(
        1,
        &[
            "import-ross",
            "tests/fixtures/ross/rotor_example.toml",
            "--out",
            rotor.to_str().unwrap(),
        ],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("File too large"), "{e}");
    assert!(!rotor.exists());
    assert!(temporaries(dir.path()).is_empty(), "{e}");

    let out = dir.path().join("ctrl");
    let o = limited(
        8,
        &[
            "export-controller",
            "examples/seed_rotor.toml",
            "--controller",
            "pid",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("File too large"), "{e}");
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    for f in files_under(&out) {
        let len = f.metadata().unwrap().len();
        assert!(len < 8 * 1024, "{} cut at the limit", f.display());
        if f.extension().is_some_and(|x| x == "json") {
            let text = std::fs::read_to_string(&f).unwrap();
            serde_json::from_str::<serde_json::Value>(&text).unwrap();
        }
    }
}
