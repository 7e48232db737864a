//! `ambrotor erom ROTOR.toml`: the EROM's Table 1, constraint residuals, FE-vs-EROM frequencies.

use super::common::{rows, study, wrote, Output};
use ambrotor::erom::{Erom, LinearErom, RigidElement};
use ambrotor::modal::PlaneModes;
use ambrotor::report::{format_table, write_csv_rows, Cell, Figure, Panel, Series, Style};
use ambrotor::study::Study;
use anyhow::Result;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML); its `[erom]` table sets modes and stations.
    pub rotor: PathBuf,
    #[command(flatten)]
    pub output: Output,
}

fn row(e: &RigidElement) -> Vec<Cell> {
    vec![
        Cell::Text(e.name.clone()),
        Cell::Float(e.z),
        Cell::Float(e.distance),
        Cell::Float(e.mass),
        Cell::Float(e.inertia_x),
        Cell::Float(e.inertia_y),
        Cell::Float(e.inertia_z),
    ]
}

pub fn run(args: &Args) -> Result<()> {
    let s = study(&args.rotor)?;
    let erom = Erom::identify(&s.spec, s.model())?;
    show(&s, &erom, &args.output)
}

/// Table 1, residuals and the FE-vs-EROM frequencies of `erom`, identified on `study`.
pub fn show(study: &Study, erom: &Erom, output: &Output) -> Result<()> {
    let (spec, model) = (&study.spec, study.model());
    let lin = LinearErom::new(erom);
    let mut free = model.clone();
    free.bearings.clear();
    let pm = PlaneModes::lowest(&free, 2 + erom.n_modes())?;
    let fe: Vec<f64> = (0..erom.n_modes())
        .map(|r| pm.omega[2 + r] / (2.0 * std::f64::consts::PI))
        .collect();
    // Like with like: the FE modes are undamped, so the EROM column is the EROM without its
    // modal damping; the damped frequencies are shown beside it.
    let at_rest = |l: &LinearErom| -> Result<Vec<f64>> {
        Ok(l.frequencies(0.0)?.iter().step_by(2).map(|p| p.0).collect())
    };
    let undamped = Erom {
        damping_ratio: 0.0,
        ..erom.clone()
    };
    let ef = at_rest(&LinearErom::new(&undamped))?;
    let ed = at_rest(&lin)?;
    let doc = json!({
        "rotor": spec.name,
        "modes": erom.n_modes(),
        "elements": erom.elements,
        "reference_body": erom.reference,
        "residual": erom.residual,
        "residuals": erom.residuals.iter().map(|(n, r)| json!({"constraint": n, "relative_residual": r})).collect::<Vec<_>>(),
        "frequencies_hz": {"fe": fe, "erom": ef, "erom_damped": ed, "damping_ratio": erom.damping_ratio},
        "modal_mass_kg": erom.modes.iter().map(|m| m.modal_mass).collect::<Vec<_>>(),
        "spring_matrix_n_per_m": rows(erom.springs.as_ref()),
        "warnings": erom.warnings,
    });
    let headers = [
        "element",
        "z [m]",
        "distance from CG [m]",
        "mass [kg]",
        "inertia X [kg m²]",
        "inertia Y [kg m²]",
        "inertia Z [kg m²]",
    ];
    let mut rows: Vec<Vec<Cell>> = erom.elements.iter().map(row).collect();
    rows.push(row(&erom.reference));
    let mut table = format!(
        "EROM of {} ({} elastic modes per plane): Table 1\n",
        spec.name,
        erom.n_modes()
    );
    table += &format_table(&headers, &rows);
    table += &format!(
        "\nlargest relative constraint residual: {:.3e}\n",
        erom.residual
    );
    let res_rows: Vec<Vec<Cell>> = erom
        .residuals
        .iter()
        .map(|(n, r)| vec![Cell::Text(n.clone()), Cell::Float(*r)])
        .collect();
    table += &format_table(&["constraint", "relative residual"], &res_rows);
    let f_rows: Vec<Vec<Cell>> = fe
        .iter()
        .zip(ef.iter().zip(&ed))
        .enumerate()
        .map(|(i, (a, (b, d)))| {
            vec![
                Cell::Int(i as i64 + 1),
                Cell::Float(*a),
                Cell::Float(*b),
                Cell::Float(b / a - 1.0),
                Cell::Float(*d),
            ]
        })
        .collect();
    table += "\nfree-free elastic frequencies at rest, undamped (FE and EROM)\n";
    let damped = format!("EROM, ζ = {} [Hz]", erom.damping_ratio);
    table += &format_table(
        &[
            "mode",
            "FE [Hz]",
            "EROM [Hz]",
            "relative difference",
            damped.as_str(),
        ],
        &f_rows,
    );
    for w in &erom.warnings {
        table += &format!("warning: {w}\n");
    }
    output.print("erom", &doc, &table)?;
    if let Some(dir) = output.dir()? {
        let mut written = Vec::new();
        let p = dir.join("erom_table1.csv");
        let csv_rows: Vec<Vec<Cell>> = erom
            .elements
            .iter()
            .chain(std::iter::once(&erom.reference))
            .map(row)
            .collect();
        write_csv_rows(
            &p,
            &[
                "element",
                "z_m",
                "distance_m",
                "mass_kg",
                "inertia_x_kg_m2",
                "inertia_y_kg_m2",
                "inertia_z_kg_m2",
            ],
            &csv_rows,
        )?;
        written.push(p);
        let z = free.mesh.nodes.clone();
        let mut panel = Panel::new("z [m]", "translation (normalised)");
        for (r, m) in erom.modes.iter().enumerate() {
            let u: Vec<f64> = (0..z.len()).map(|i| m.shape[2 * i]).collect();
            panel = panel.series(
                Series::new(format!("FE mode {}: {:.1} Hz", r + 1, fe[r]), z.clone(), u).color(r),
            );
            let zs: Vec<f64> = erom.elements.iter().map(|e| e.z).collect();
            panel = panel.series(
                Series::new(format!("EROM stations, mode {}", r + 1), zs, m.u.clone())
                    .style(Style::Points)
                    .color(r),
            );
        }
        for e in &erom.elements {
            panel = panel.vline(e.z, e.name.clone());
        }
        let fig = Figure::new(format!(
            "Free-free modes of {} and the EROM stations",
            spec.name
        ))
        .panel(panel.legend(true));
        written.extend(fig.save(&dir.join("erom_modes"))?);
        wrote(&written);
    }
    Ok(())
}
