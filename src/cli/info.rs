//! `ambrotor info ROTOR.toml`: mass, centre of gravity, inertias and mesh.

use super::common::{study, Output};
use ambrotor::input::RotorSpec;
use ambrotor::report::{format_table, Cell};
use ambrotor::study::Study;
use anyhow::Result;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML).
    pub rotor: PathBuf,
    #[command(flatten)]
    pub output: Output,
}

pub fn run(args: &Args) -> Result<()> {
    show(&study(&args.rotor)?, &args.output)
}

/// The table (or JSON) of a study's rotor.
pub fn show(study: &Study, output: &Output) -> Result<()> {
    let (spec, model) = (&study.spec, study.model());
    let mp = model.mass_properties();
    let doc = json!({
        "name": spec.name,
        "length_m": spec.length(),
        "mass_kg": mp.mass_kg,
        "cg_z_m": mp.cg_z_m,
        "diametral_inertia_cg_kg_m2": mp.diametral_inertia_kg_m2,
        "polar_inertia_kg_m2": mp.polar_inertia_kg_m2,
        "nodes": model.n_nodes(),
        "elements": model.elements.len(),
        "dof": model.n_dof(),
        "disks": spec.disks,
        "bearings": spec.bearings,
        "ambs": spec.ambs,
        "sensors": spec.sensors,
        "options": spec.options,
    });
    let mut table = format!("rotor {}\n", spec.name);
    table += &format_table(&["quantity", "value", "unit"], &quantities(study));
    let stations = stations(spec);
    if !stations.is_empty() {
        table += "\n";
        table += &format_table(&["station", "name", "z [m]", "mass [kg]"], &stations);
    }
    output.print("info", &doc, &table)?;
    Ok(())
}

/// The rows of the rotor's mass properties and mesh.
fn quantities(study: &Study) -> Vec<Vec<Cell>> {
    let (spec, model) = (&study.spec, study.model());
    let mp = model.mass_properties();
    let (f, n) = (Cell::Float, |v: usize| Cell::Int(v as i64));
    [
        ("length", f(spec.length()), "m"),
        ("mass", f(mp.mass_kg), "kg"),
        ("centre of gravity z", f(mp.cg_z_m), "m"),
        (
            "diametral inertia about CG",
            f(mp.diametral_inertia_kg_m2),
            "kg m²",
        ),
        ("polar inertia", f(mp.polar_inertia_kg_m2), "kg m²"),
        ("nodes", n(model.n_nodes()), ""),
        ("elements", n(model.elements.len()), ""),
        ("degrees of freedom", n(model.n_dof()), ""),
    ]
    .into_iter()
    .map(|(what, value, unit)| vec![Cell::Text(what.into()), value, Cell::Text(unit.into())])
    .collect()
}

/// The rows of the disks, bearings, AMBs and sensors: kind, name, z and the disks' mass.
fn stations(spec: &RotorSpec) -> Vec<Vec<Cell>> {
    let row = |kind: &str, name: &str, z: f64, mass: Cell| {
        vec![
            Cell::Text(kind.into()),
            Cell::Text(name.into()),
            Cell::Float(z),
            mass,
        ]
    };
    let none = || Cell::Text(String::new());
    let disks = (spec.disks.iter()).map(|d| row("disk", &d.name, d.z, Cell::Float(d.mass)));
    disks
        .chain(
            spec.bearings
                .iter()
                .map(|b| row("bearing", &b.name, b.z, none())),
        )
        .chain(spec.ambs.iter().map(|a| row("amb", &a.name, a.z, none())))
        .chain(
            spec.sensors
                .iter()
                .map(|s| row("sensor", &s.name, s.z, none())),
        )
        .collect()
}
