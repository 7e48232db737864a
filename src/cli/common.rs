//! Pieces shared by the subcommands: loading a rotor, output directory, JSON printing, progress
//! on the terminal, `--quiet`.

use ambrotor::input;
use ambrotor::report::html::write_atomic;
use ambrotor::study::Study;
use anyhow::{Context, Result};
use faer::MatRef;
use std::cell::RefCell;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet`: no progress bars and no "wrote FILE" lines (warnings and errors stay).
pub fn set_quiet(on: bool) {
    QUIET.store(on, Ordering::Relaxed);
}

fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A progress bar on stderr for a step that may take over a second: drawn only when stderr is
/// a terminal and not `--quiet` (hidden otherwise, so that logs and pipes stay clean).
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    if quiet() || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    let template = format!("{what:<12} {{bar:40}} {{pos}}/{{len}} {{elapsed}}");
    bar.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// A spinner on stderr for a step of unknown length (as [`progress`]: terminal only).
pub fn spinner(what: &str) -> indicatif::ProgressBar {
    if quiet() || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(what.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// The JSON documents of several subcommands collected into one (`report --json`).
pub type Sink = Rc<RefCell<serde_json::Map<String, serde_json::Value>>>;

/// Output options shared by the analysis subcommands.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Output {
    /// Print a JSON document instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write CSV data and SVG + PNG plots into this directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// When set, documents go here (under their name) instead of stdout.
    #[arg(skip)]
    pub sink: Option<Sink>,
}

impl Output {
    /// The output directory, created, if one was asked for.
    pub fn dir(&self) -> Result<Option<&Path>> {
        match &self.out {
            None => Ok(None),
            Some(d) => {
                std::fs::create_dir_all(d).with_context(|| {
                    format!("cannot create the output directory {}", d.display())
                })?;
                Ok(Some(d.as_path()))
            }
        }
    }

    /// Prints `doc` as JSON when `--json`, else `table` (into the sink instead, if any); with
    /// `--out`, also writes the JSON document as `DIR/<name>.json`.
    pub fn print(&self, name: &str, doc: &serde_json::Value, table: &str) -> Result<()> {
        match &self.sink {
            Some(sink) => {
                sink.borrow_mut().insert(name.to_string(), doc.clone());
                if !self.json {
                    say(table.trim_end());
                    say("");
                }
            }
            None if self.json => say(&serde_json::to_string_pretty(doc)?),
            None => say(table.trim_end()),
        }
        if let Some(dir) = self.dir()? {
            let p = dir.join(format!("{name}.json"));
            write_atomic(&p, serde_json::to_string_pretty(doc)?.as_bytes())
                .with_context(|| format!("cannot write {}", p.display()))?;
            wrote(&[p]);
        }
        Ok(())
    }
}

/// The first failed write to stdout other than a closed pipe (a full disk, an I/O error):
/// the run goes on and [`stdout_status`] makes it exit non-zero at the end.
static STDOUT_FAILED: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// Prints a line on stdout; a closed pipe (`ambrotor … | head`) is not an error: the run goes
/// on and writes its files. Any other failure is remembered for [`stdout_status`].
pub fn say(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{text}").and_then(|()| out.flush()) {
        stdout_failed(&e);
    }
}

fn stdout_failed(e: &std::io::Error) {
    if e.kind() != std::io::ErrorKind::BrokenPipe {
        if let Ok(mut first) = STDOUT_FAILED.lock() {
            first.get_or_insert_with(|| e.to_string());
        }
    }
}

/// At the end of a run: an error if a write to stdout failed (not for a closed pipe).
pub fn stdout_status() -> Result<()> {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().flush() {
        stdout_failed(&e);
    }
    match STDOUT_FAILED.lock().ok().and_then(|f| f.clone()) {
        Some(e) => Err(anyhow::anyhow!("cannot write to stdout: {e}")),
        None => Ok(()),
    }
}

/// Prints a line on stderr: the one path of every message, warning and error. A failed write
/// (a closed pipe, a full disk) is ignored: messages never stop the run.
pub fn note(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// The `--sample-rate` flags: a positive, finite rate in Hz within the limit of the rotor
/// file's `controller.chain.sample_rate_hz` (clap names the flag in the error).
pub fn sample_rate_flag(s: &str) -> Result<f64, String> {
    let fs: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(format!("must be a positive number of hertz, got {s}"));
    }
    match input::limits::sample_rate_beyond_limit(fs) {
        Some(why) => Err(why),
        None => Ok(fs),
    }
}

/// Prints a rotor file's warnings on stderr.
fn warn(path: &Path, warnings: &[String]) {
    for w in warnings {
        note(&format!("warning: {}: {w}", path.display()));
    }
}

/// Reads and validates a rotor file into a [`Study`], its warnings printed.
pub fn study(path: &Path) -> Result<Study> {
    let s = Study::load(path)?;
    warn(path, &s.warnings());
    Ok(s)
}

/// Reports the files written, on stderr (stdout stays the table or JSON); not with `--quiet`.
pub fn wrote(paths: &[PathBuf]) {
    if quiet() {
        return;
    }
    for p in paths {
        note(&format!("wrote {}", p.display()));
    }
}

/// A matrix as row-major nested arrays, the JSON layout of every matrix the CLI writes.
pub fn rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The loop an output is made on, in words (its first line): the study's loop as built, and
/// the rate asked for with `--sample-rate` when it differs.
pub fn loop_line(s: &Study, sample_rate_hz: f64) -> String {
    let lab = s.loop_as_built();
    let mut line = lab.line();
    if lab.sample_rate_hz != Some(sample_rate_hz) {
        line += &format!("; run at {sample_rate_hz} Hz (--sample-rate)");
    }
    line
}

/// The mark of a crossing's whirl in a table: " F" forward, " B" backward, nothing unknown.
pub fn whirl_mark(w: Option<ambrotor::modal::Whirl>) -> &'static str {
    match w {
        Some(ambrotor::modal::Whirl::Forward) => " F",
        Some(ambrotor::modal::Whirl::Backward) => " B",
        None => "",
    }
}
