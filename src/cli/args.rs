//! Option groups several subcommands share: the rotor file at a spin speed (`modes`,
//! `statespace`, `frf`) and the rotor whose modes are found (`modes`, `campbell`); and the
//! table cells of several numbers.

use super::design::LoopArg;
use ambrotor::closedloop::LoopController;
use ambrotor::report::Cell;
use anyhow::Result;
use std::path::PathBuf;

/// `ROTOR.toml --speed HZ [--rpm]`: a rotor file at one spin speed.
#[derive(clap::Args, Clone, Debug)]
pub struct RotorAt {
    /// Rotor file (TOML).
    pub rotor: PathBuf,
    /// Spin speed, Hz (with --rpm: rpm; negative: the other spin direction).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub speed: f64,
    /// Take --speed in rpm.
    #[arg(long)]
    pub rpm: bool,
}

impl RotorAt {
    /// The rotor file at rest (0 Hz).
    pub fn at_rest(rotor: PathBuf) -> Self {
        RotorAt {
            rotor,
            speed: 0.0,
            rpm: false,
        }
    }

    /// The speed in Hz (`speed / 60` with `--rpm`); an error when it is not finite.
    pub fn hz(&self) -> Result<f64> {
        anyhow::ensure!(self.speed.is_finite(), "--speed must be a finite number");
        Ok(if self.rpm {
            self.speed / 60.0
        } else {
            self.speed
        })
    }
}

/// `--basis N --amb [--controller C] [--analog]`: the reduction basis of the free rotor's modes,
/// or the rotor on its AMBs with a loop closed.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct ModesArgs {
    /// Plane modes in the reduction basis (default: 3·count + 10, at least 24; all if fewer).
    #[arg(long)]
    pub basis: Option<usize>,
    /// The rotor on its AMBs with their loops closed ([controller] kind, chain, gains):
    /// closed-loop modes and damping (in `campbell`, with their 1× crossings).
    #[arg(long)]
    pub amb: bool,
    /// With --amb: PID alone, PID + LQG, or PID + LQ (ideal: full state measured); default the
    /// one the design recommends (PID + LQG when its Kalman filter met the targets), stated.
    #[arg(long, value_enum, requires = "amb")]
    pub controller: Option<LoopController>,
    #[command(flatten)]
    pub as_built: LoopArg,
}

impl ModesArgs {
    /// The free rotor's modes in the default basis (`as_built` kept for a later `--amb`).
    pub fn free_rotor(as_built: LoopArg) -> Self {
        ModesArgs {
            basis: None,
            amb: false,
            controller: None,
            as_built,
        }
    }

    /// `--controller` and `--analog`, as the `--amb` views take them.
    pub fn choice(&self) -> super::campbell::amb::Choice {
        (self.controller, self.as_built.analog)
    }
}

/// A row's cells of several numbers, in order.
pub fn float_cells(values: &[f64]) -> impl Iterator<Item = Cell> + '_ {
    values.iter().map(|v| Cell::Float(*v))
}
