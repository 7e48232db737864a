//! `ambrotor export-controller ROTOR.toml --sample-rate HZ --out DIR`: the digital controllers
//! that `ambrotor simulate` runs (PID, PID + LQ, PID + LQG), each as `DIR/<kind>/controller.json`
//! (matrices) and portable C99 `controller.h` / `controller.c` (`ambrotor::export`), and
//! `DIR/controllers.json`: which were exported, and why any other could not be. `--controller`
//! exports one of them, and designs only what that one needs (no LQ or Kalman filter for PID).
//! Each is discretised by the rule the rotor file gives (`[controller.chain] discretisation`,
//! named in the JSON and in the C header). With `[controller.unbalance_rejection]` each carries
//! its generalized notch filter (`AMB_NOTCH` 1, the phase table up to the highest speed the
//! file names). The controllers are the study's (`Study::export_controller`); this command
//! writes their files.

use super::common::{note, say, study, wrote};
use ambrotor::report::atomic::write_atomic;
use ambrotor::study::controller_export::error_chain;
use ambrotor::study::ExportedController;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]], [[sensor]] and optionally [controller].
    pub rotor: PathBuf,
    /// Controller sample rate, Hz (default: `[controller.chain] sample_rate_hz`, else the
    /// default DSP rate, 10 kHz).
    #[arg(long, value_parser = super::common::sample_rate_flag)]
    pub sample_rate: Option<f64>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The controller to export (default: all three).
    #[arg(long, value_enum)]
    pub controller: Option<ambrotor::control::ControllerKind>,
}

pub fn run(args: &Args) -> Result<()> {
    let s = study(&args.rotor)?;
    let kinds = super::simulate::kinds(args.controller);
    let export = s.export_controller(&kinds, args.sample_rate)?;
    let mut files = Vec::new();
    for (kind, r) in &export.controllers {
        match r {
            Ok(c) => files.extend(write(c, &args.out.join(kind.name()))?),
            Err(e) => note(&format!("warning: {}", error_chain(e))),
        }
    }
    let exported = export.exported();
    anyhow::ensure!(
        !exported.is_empty(),
        "no controller of {} could be exported",
        s.spec.name
    );
    let p = args.out.join("controllers.json");
    write_atomic(
        &p,
        serde_json::to_string_pretty(&export.index())?.as_bytes(),
    )
    .with_context(|| format!("cannot write {}", p.display()))?;
    files.push(p);
    say(&super::common::loop_line(&s, export.sample_rate_hz));
    say(&format!(
        "exported the {} controllers of {} at {} Hz",
        exported.join(", "),
        s.spec.name,
        export.sample_rate_hz
    ));
    wrote(&files);
    Ok(())
}

/// One controller's `controller.json`, `controller.h` and `controller.c` in `dir`.
fn write(c: &ExportedController, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut files = Vec::new();
    for (name, text) in &c.files {
        let p = dir.join(name);
        write_atomic(&p, text.as_bytes())
            .with_context(|| format!("cannot write {}", p.display()))?;
        files.push(p);
    }
    Ok(files)
}
