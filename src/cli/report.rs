//! `ambrotor report ROTOR.toml --out DIR`: every analysis of the rotor in one command — info,
//! modes at rest, the Campbell diagram, the EROM and (with AMBs and sensors) the control design —
//! as tables on stdout and JSON, CSV, SVG and PNG files in DIR. The control design runs on one
//! [`Study`] of the rotor file.

use super::campbell::parse_range;
use super::common::{say, wrote, Output};
use super::{campbell, design, erom, info, modes, page, thrust};
use ambrotor::study::Study;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML).
    pub rotor: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Campbell speed range START:STOP:COUNT, Hz.
    #[arg(long, default_value = "0:400:81")]
    pub speeds: String,
    /// Oscillating modes in the modes table (forward and backward counted separately).
    #[arg(long, default_value_t = 8)]
    pub count: usize,
}

pub fn run(args: &Args) -> Result<()> {
    let output = Output {
        json: false,
        out: Some(args.out.clone()),
    };
    info::run(&info::Args {
        rotor: args.rotor.clone(),
        output: output.clone(),
    })?;
    say("");
    modes::run(&modes::Args {
        rotor: args.rotor.clone(),
        speed: 0.0,
        rpm: false,
        count: args.count,
        basis: None,
        amb: false,
        output: output.clone(),
    })?;
    say("");
    campbell::run(&campbell::Args {
        rotor: args.rotor.clone(),
        speeds: args.speeds.clone(),
        rpm: false,
        count: 6,
        basis: None,
        amb: false,
        output: output.clone(),
    })?;
    let study = Study::load(&args.rotor)?;
    let spec = &study.spec;
    if spec.bearings.is_empty() || !spec.ambs.is_empty() {
        say("");
        erom::run(&erom::Args {
            rotor: args.rotor.clone(),
            output: output.clone(),
        })?;
    }
    if !spec.ambs.is_empty() && !spec.sensors.is_empty() {
        say("");
        // The design needs a controllable rotor (AMBs, sensors, a tunable PID): when it fails,
        // the report keeps what it has and says why.
        let speeds = parse_range(&args.speeds, "--speeds")?;
        if let Err(e) = design::show(&study, &speeds, &output) {
            eprintln!("control design skipped: {e:#}");
        }
    }
    if spec.thrust.is_some() {
        say("");
        thrust::run(&thrust::Args {
            rotor: args.rotor.clone(),
            step: 10.0,
            output: Output {
                json: false,
                out: Some(args.out.clone()),
            },
        })?;
    }
    wrote(&[page::write(&args.rotor, spec, &args.out)?]);
    Ok(())
}
