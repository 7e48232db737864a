//! `ambrotor erom ROTOR.toml`: the EROM's Table 1, constraint residuals, FE-vs-EROM frequencies.

use super::args::float_cells;
use super::common::{study, wrote, Output};
use ambrotor::erom::{Erom, FrequencyComparison, RigidElement};
use ambrotor::report::{format_table, write_csv_rows, Cell, Figure, Panel, Series, Style};
use ambrotor::study::Study;
use anyhow::Result;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML); its `[erom]` table sets modes and stations.
    pub rotor: PathBuf,
    #[command(flatten)]
    pub output: Output,
}

fn row(e: &RigidElement) -> Vec<Cell> {
    let numbers = [
        e.z_m,
        e.distance_m,
        e.mass_kg,
        e.inertia_x_kg_m2,
        e.inertia_y_kg_m2,
        e.inertia_z_kg_m2,
    ];
    std::iter::once(Cell::Text(e.name.clone()))
        .chain(float_cells(&numbers))
        .collect()
}

/// What negative masses or inertias in Table 1 mean, when there are any (`docs/method.md` §2):
/// the elements are not pieces of the shaft but the coefficients that make the rigid bodies'
/// kinetic energy, momentum and angular momentum equal those of the FE rotor's retained modes;
/// the rotor's total mass, CG and inertias are kept by the reference body.
fn negative_note(erom: &Erom) -> Option<String> {
    let negative: Vec<String> = erom
        .elements
        .iter()
        .chain(std::iter::once(&erom.reference))
        .filter(|e| {
            [
                e.mass_kg,
                e.inertia_x_kg_m2,
                e.inertia_y_kg_m2,
                e.inertia_z_kg_m2,
            ]
            .iter()
            .any(|&v| v < 0.0)
        })
        .map(|e| e.name.clone())
        .collect();
    (!negative.is_empty()).then(|| {
        format!(
            "note: negative masses or inertias ({}) are legitimate: the EROM's elements are not \
             pieces of the shaft but equivalent rigid bodies whose masses and inertias are solved \
             so that the modes' kinetic energy, momentum and angular momentum equal the FE \
             rotor's; the whole model keeps the rotor's total mass, centre of gravity and \
             inertias (the reference body takes the rest)\n",
            negative.join(", ")
        )
    })
}

pub fn run(args: &Args) -> Result<()> {
    show(&study(&args.rotor)?, &args.output)
}

/// Table 1, residuals and the FE-vs-EROM frequencies of the study's identified EROM.
pub fn show(study: &Study, output: &Output) -> Result<()> {
    let spec = &study.spec;
    let erom = study.identified_erom()?;
    let summary = study.erom_summary()?;
    let table = table(&spec.name, erom, &summary.frequencies_hz);
    output.print("erom", &serde_json::to_value(&summary)?, &table)?;
    if let Some(dir) = output.dir()? {
        wrote(&files(erom, &summary.frequencies_hz.fe, &spec.name, dir)?);
    }
    // Shown first (the table is the diagnosis), then refused as `design` refuses it: an EROM
    // that does not reproduce the FE model is an error unless `[erom] max_frequency_error`
    // lets it through.
    study.erom()?;
    Ok(())
}

/// Table 1, the constraint residuals, the frequencies and the warnings, as text.
fn table(rotor: &str, erom: &Erom, f: &FrequencyComparison) -> String {
    let (fe, ef, ed) = (&f.fe, &f.erom, &f.erom_damped);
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
        "EROM of {rotor} ({} elastic modes per plane): Table 1\n",
        erom.n_modes()
    );
    table += &format_table(&headers, &rows);
    if let Some(note) = negative_note(erom) {
        table += &note;
    }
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
        .zip(ef.iter().zip(ed))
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
    table
}

/// `erom_table1.csv` and the figure of the FE modes at the EROM stations (`fe`: their
/// frequencies, Hz).
fn files(erom: &Erom, fe: &[f64], rotor: &str, dir: &Path) -> Result<Vec<PathBuf>> {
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
    written.extend(modes_figure(erom, fe, rotor).save(&dir.join("erom_modes"))?);
    Ok(written)
}

/// The FE modes retained by `erom` (`fe`: their frequencies, Hz) and their values at the EROM
/// stations.
pub(crate) fn modes_figure(erom: &Erom, fe: &[f64], rotor: &str) -> Figure {
    let z = erom.mesh.nodes.clone();
    let mut panel = Panel::new("z [m]", "translation (normalised)");
    for (r, m) in erom.modes.iter().enumerate() {
        let u: Vec<f64> = (0..z.len()).map(|i| m.shape[2 * i]).collect();
        panel = panel.series(
            Series::new(format!("FE mode {}: {:.1} Hz", r + 1, fe[r]), z.clone(), u).color(r),
        );
        let zs: Vec<f64> = erom.elements.iter().map(|e| e.z_m).collect();
        panel = panel.series(
            Series::new(format!("EROM stations, mode {}", r + 1), zs, m.u.clone())
                .style(Style::Points)
                .color(r),
        );
    }
    for e in &erom.elements {
        panel = panel.vline(e.z_m, e.name.clone());
    }
    Figure::new(format!("Free-free modes of {rotor} and the EROM stations"))
        .panel(panel.legend(true))
}
