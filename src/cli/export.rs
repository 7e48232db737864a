//! `ambrotor export-controller ROTOR.toml --sample-rate HZ --out DIR`: the digital controllers
//! that `ambrotor simulate` runs (PID, PID + LQ, PID + LQG), each as `DIR/<kind>/controller.json`
//! (matrices) and portable C99 `controller.h` / `controller.c` (`ambrotor::export`).

use super::common::{load, say, wrote};
use ambrotor::export::{to_c, to_json};
use ambrotor::sim::{ControllerKind, SignalChain, Simulation};
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]], [[sensor]] and optionally [controller].
    pub rotor: PathBuf,
    /// Controller sample rate, Hz (default: `[controller.chain] sample_rate_hz`, else 10 kHz).
    #[arg(long)]
    pub sample_rate: Option<f64>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

pub fn run(args: &Args) -> Result<()> {
    let (spec, model) = load(&args.rotor)?;
    let mut chain = SignalChain::from_spec(&spec)?;
    if let Some(f) = args.sample_rate {
        chain = chain.with_sample_rate(f);
    }
    let sim = Simulation::new(&spec, &model, chain.clone())?;
    let mut files = Vec::new();
    for kind in [ControllerKind::Pid, ControllerKind::Lq, ControllerKind::Lqg] {
        let c = sim.controller(kind)?;
        let dir = args.out.join(kind.name());
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        let (h, src) = to_c(&c);
        for (name, text) in [
            ("controller.json", to_json(&c)?),
            ("controller.h", h),
            ("controller.c", src),
        ] {
            let p = dir.join(name);
            std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
            files.push(p);
        }
    }
    say(&format!(
        "exported the PID, PID + LQ and PID + LQG controllers of {} at {} Hz",
        spec.name, chain.sample_rate_hz
    ));
    wrote(&files);
    Ok(())
}
