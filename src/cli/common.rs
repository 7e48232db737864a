//! Pieces shared by the subcommands: loading a rotor, output directory, JSON printing.

use ambrotor::fe::FeModel;
use ambrotor::input::{self, RotorSpec};
use anyhow::{Context, Result};
use faer::MatRef;
use std::path::{Path, PathBuf};

/// Output options shared by the analysis subcommands.
#[derive(clap::Args, Debug, Clone)]
pub struct Output {
    /// Print a JSON document instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write CSV data and SVG + PNG plots into this directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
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

    /// Prints `doc` as JSON when `--json`, else `table`; with `--out`, also writes the JSON
    /// document as `DIR/<name>.json`.
    pub fn print(&self, name: &str, doc: &serde_json::Value, table: &str) -> Result<()> {
        if self.json {
            say(&serde_json::to_string_pretty(doc)?);
        } else {
            say(table.trim_end());
        }
        if let Some(dir) = self.dir()? {
            let p = dir.join(format!("{name}.json"));
            std::fs::write(&p, serde_json::to_string_pretty(doc)?)
                .with_context(|| format!("cannot write {}", p.display()))?;
            wrote(&[p]);
        }
        Ok(())
    }
}

/// Prints a line on stdout; a closed pipe (`ambrotor … | head`) is not an error: the run goes
/// on and writes its files.
pub fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{text}");
}

/// Reads, validates and meshes a rotor file.
pub fn load(path: &Path) -> Result<(RotorSpec, FeModel)> {
    let spec = input::load(path)?;
    for w in input::plausibility_warnings(&spec) {
        eprintln!("warning: {}: {w}", path.display());
    }
    let model = FeModel::new(&spec);
    for w in model.accuracy_warnings() {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok((spec, model))
}

/// Reports the files written, on stderr (stdout stays the table or JSON).
pub fn wrote(paths: &[PathBuf]) {
    for p in paths {
        eprintln!("wrote {}", p.display());
    }
}

/// A matrix as row-major nested arrays, the JSON layout of every matrix the CLI writes.
pub fn rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}
