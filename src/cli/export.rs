//! `ambrotor export-controller ROTOR.toml --sample-rate HZ --out DIR`: the digital controllers
//! that `ambrotor simulate` runs (PID, PID + LQ, PID + LQG), each as `DIR/<kind>/controller.json`
//! (matrices) and portable C99 `controller.h` / `controller.c` (`ambrotor::export`), and
//! `DIR/controllers.json`: which were exported, and why any other could not be. `--controller`
//! exports one of them, and designs only what that one needs (no LQ or Kalman filter for PID).
//! Each is discretised by the rule the rotor file gives (`[controller.chain] discretisation`,
//! named in the JSON and in the C header). With `[controller.unbalance_rejection]` each carries its generalized notch filter
//! (`AMB_NOTCH` 1, the phase table up to the highest speed the file names).

use super::common::{load, note, say, wrote};
use ambrotor::export::{to_c_checked, to_json};
use ambrotor::report::atomic::write_atomic;
use ambrotor::sim::{ControllerKind, SignalChain, Simulation};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]], [[sensor]] and optionally [controller].
    pub rotor: PathBuf,
    /// Controller sample rate, Hz (default: `[controller.chain] sample_rate_hz`, else 10 kHz).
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
    let (spec, model) = load(&args.rotor)?;
    let mut chain = SignalChain::from_spec(&spec)?;
    if let Some(f) = args.sample_rate {
        chain = chain.with_sample_rate(f);
    }
    let kinds = super::simulate::kinds(args.controller);
    let sim = Simulation::for_controllers(&spec, &model, chain.clone(), &kinds)?;
    let mut files = Vec::new();
    let mut index = Vec::new();
    let mut exported = Vec::new();
    // Each controller stands alone: one that cannot be designed or written is stated in
    // controllers.json and on stderr, the others are exported.
    for kind in kinds {
        match export_one(&sim, &spec, kind, &args.out) {
            Ok(mut written) => {
                files.append(&mut written);
                exported.push(kind.name());
                index.push(serde_json::json!({"controller": kind, "exported": true}));
            }
            Err(e) => {
                note(&format!("warning: {e:#}"));
                index.push(serde_json::json!({
                    "controller": kind, "exported": false, "reason": format!("{e:#}"),
                }));
            }
        }
    }
    anyhow::ensure!(
        !exported.is_empty(),
        "no controller of {} could be exported",
        spec.name
    );
    let p = args.out.join("controllers.json");
    write_atomic(&p, serde_json::to_string_pretty(&index)?.as_bytes())
        .with_context(|| format!("cannot write {}", p.display()))?;
    files.push(p);
    say(&format!(
        "exported the {} controllers of {} at {} Hz",
        exported.join(", "),
        spec.name,
        chain.dsp_rate_hz()?
    ));
    wrote(&files);
    Ok(())
}

/// One controller's `controller.json`, `controller.h` and `controller.c` in `out/<kind>/`.
fn export_one(
    sim: &Simulation,
    spec: &ambrotor::input::RotorSpec,
    kind: ControllerKind,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    let c = ambrotor::sim::notch::with_file_rejection(sim, spec, sim.controller(kind)?)?;
    let (h, src) = to_c_checked(&c)?;
    let dir = out.join(kind.name());
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut files = Vec::new();
    for (name, text) in [
        ("controller.json", to_json(&c)?),
        ("controller.h", h),
        ("controller.c", src),
    ] {
        let p = dir.join(name);
        write_atomic(&p, text.as_bytes())
            .with_context(|| format!("cannot write {}", p.display()))?;
        files.push(p);
    }
    Ok(files)
}
