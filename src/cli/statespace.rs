//! `ambrotor statespace ROTOR.toml --speed HZ [--amb]`: the linear radial model as A, B, C, D
//! with state, input and output names (docs/method.md §4), linearised from the multibody equations
//! (or, with `--analytic`, from the linear EROM).

use super::common::{rows, study, Output};
use ambrotor::plant::PlantKind;
use ambrotor::report::{format_table, Cell};
use anyhow::Result;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[amb]] and [[sensor]].
    pub rotor: PathBuf,
    /// Spin speed, Hz (with --rpm: rpm; negative: the other spin direction).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub speed: f64,
    /// Take --speed in rpm.
    #[arg(long)]
    pub rpm: bool,
    /// The AMB plant: inputs are the control currents, the AMB negative stiffness included
    /// (default: the free mechanical rotor, inputs are forces at the AMB stations).
    #[arg(long)]
    pub amb: bool,
    /// Build it from the analytic linear EROM instead of linearising the multibody equations
    /// (the two agree to round-off).
    #[arg(long)]
    pub analytic: bool,
    #[command(flatten)]
    pub output: Output,
}

pub fn run(args: &Args) -> Result<()> {
    anyhow::ensure!(args.speed.is_finite(), "--speed must be a finite number");
    let study = study(&args.rotor)?;
    let spec = &study.spec;
    let kind = if args.amb {
        PlantKind::Amb
    } else {
        PlantKind::Mechanical
    };
    let speed_hz = if args.rpm {
        args.speed / 60.0
    } else {
        args.speed
    };
    let m = study.plant(speed_hz, kind, args.analytic)?;
    let (ss, poles) = (&m.plant, &m.poles);
    let doc = json!({
        "rotor": spec.name,
        "speed_hz": speed_hz,
        "plant": if args.amb { "amb" } else { "mechanical" },
        "source": if args.analytic { "analytic linear EROM" } else { "linearised multibody equations (eq. 24-26)" },
        "a": rows(ss.a()), "b": rows(ss.b()), "c": rows(ss.c()), "d": rows(ss.d()),
        "states": ss.states(), "inputs": ss.inputs(), "outputs": ss.outputs(),
        "poles": poles.iter().map(|p| json!({"re": p.re, "im": p.im})).collect::<Vec<_>>(),
    });
    let mut t = format!(
        "{} plant of {} at {} Hz: {} states, {} inputs, {} outputs\nstates:  {}\ninputs:  {}\noutputs: {}\n\n",
        if args.amb { "AMB" } else { "mechanical" },
        spec.name,
        speed_hz,
        ss.nstates(),
        ss.ninputs(),
        ss.noutputs(),
        ss.states().join(" "),
        ss.inputs().join(" "),
        ss.outputs().join(" ")
    );
    let mut p = poles.clone();
    p.sort_by(|a, b| {
        a.im.abs()
            .total_cmp(&b.im.abs())
            .then(a.re.total_cmp(&b.re))
    });
    let prow: Vec<Vec<Cell>> = p
        .iter()
        .map(|l| {
            vec![
                Cell::Float(l.re),
                Cell::Float(l.im),
                Cell::Float(l.im.abs() / (2.0 * std::f64::consts::PI)),
            ]
        })
        .collect();
    t += &format_table(&["Re λ [1/s]", "Im λ [rad/s]", "|Im λ| [Hz]"], &prow);
    t += "(--json gives A, B, C, D)\n";
    args.output.print("statespace", &doc, &t)
}
