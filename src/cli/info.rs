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
    let f = Cell::Float;
    vec![
        vec![
            Cell::Text("length".into()),
            f(spec.length()),
            Cell::Text("m".into()),
        ],
        vec![
            Cell::Text("mass".into()),
            f(mp.mass_kg),
            Cell::Text("kg".into()),
        ],
        vec![
            Cell::Text("centre of gravity z".into()),
            f(mp.cg_z_m),
            Cell::Text("m".into()),
        ],
        vec![
            Cell::Text("diametral inertia about CG".into()),
            f(mp.diametral_inertia_kg_m2),
            Cell::Text("kg m²".into()),
        ],
        vec![
            Cell::Text("polar inertia".into()),
            f(mp.polar_inertia_kg_m2),
            Cell::Text("kg m²".into()),
        ],
        vec![
            Cell::Text("nodes".into()),
            Cell::Int(model.n_nodes() as i64),
            Cell::Text(String::new()),
        ],
        vec![
            Cell::Text("elements".into()),
            Cell::Int(model.elements.len() as i64),
            Cell::Text(String::new()),
        ],
        vec![
            Cell::Text("degrees of freedom".into()),
            Cell::Int(model.n_dof() as i64),
            Cell::Text(String::new()),
        ],
    ]
}

/// The rows of the disks, bearings, AMBs and sensors.
fn stations(spec: &RotorSpec) -> Vec<Vec<Cell>> {
    let f = Cell::Float;
    spec.disks
        .iter()
        .map(|d| {
            vec![
                Cell::Text("disk".into()),
                Cell::Text(d.name.clone()),
                f(d.z),
                f(d.mass),
            ]
        })
        .chain(spec.bearings.iter().map(|b| {
            vec![
                Cell::Text("bearing".into()),
                Cell::Text(b.name.clone()),
                f(b.z),
                Cell::Text(String::new()),
            ]
        }))
        .chain(spec.ambs.iter().map(|a| {
            vec![
                Cell::Text("amb".into()),
                Cell::Text(a.name.clone()),
                f(a.z),
                Cell::Text(String::new()),
            ]
        }))
        .chain(spec.sensors.iter().map(|s| {
            vec![
                Cell::Text("sensor".into()),
                Cell::Text(s.name.clone()),
                f(s.z),
                Cell::Text(String::new()),
            ]
        }))
        .collect()
}
