//! `ambrotor statespace ROTOR.toml --speed HZ [--amb]`: the linear radial model as A, B, C, D
//! with state, input and output names (docs/method.md §4), linearised from the multibody equations
//! (or, with `--analytic`, from the linear EROM).

use super::args::RotorAt;
use super::common::{rows, study, Output};
use ambrotor::plant::PlantKind;
use ambrotor::report::{format_table, Cell};
use anyhow::Result;
use serde_json::json;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub at: RotorAt,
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
    let speed_hz = args.at.hz()?;
    let study = study(&args.at.rotor)?;
    let spec = &study.spec;
    let kind = if args.amb {
        PlantKind::Amb
    } else {
        PlantKind::Mechanical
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
    let prow: Vec<Vec<Cell>> = m
        .poles_by_frequency()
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
