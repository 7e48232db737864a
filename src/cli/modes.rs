//! `ambrotor modes ROTOR.toml [--speed HZ] [--count N]`: modes at one speed.

use super::args::{ModesArgs, RotorAt};
use super::common::{study, wrote, Output};
use ambrotor::modal::{ModalOptions, Modes};
use ambrotor::report::{self, format_table, write_csv, write_csv_rows, Cell};
use ambrotor::study::Study;
use anyhow::Result;
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub at: RotorAt,
    /// Number of oscillating modes to report (forward and backward counted separately).
    #[arg(long, default_value_t = 8)]
    pub count: usize,
    #[command(flatten)]
    pub model: ModesArgs,
    #[command(flatten)]
    pub output: Output,
}

pub fn run(args: &Args) -> Result<()> {
    show(&study(&args.at.rotor)?, args)
}

/// The modes of a study at `args.at` (its rotor file is the study's).
pub fn show(study: &Study, args: &Args) -> Result<()> {
    let speed_hz = args.at.hz()?;
    anyhow::ensure!(args.count >= 1, "--count must be at least 1");
    if args.model.amb {
        return super::campbell::amb::modes(
            &args.at.rotor,
            speed_hz,
            args.count,
            args.model.choice(),
            &args.output,
        );
    }
    let opts = ModalOptions {
        count: args.count,
        basis: args.model.basis,
    };
    let modes = study.modes(speed_hz, &opts)?;
    let doc = modes_doc(study, &modes, speed_hz);
    let table = modes_table(&study.spec.name, &modes, speed_hz);
    args.output.print("modes", &doc, &table)?;
    if let Some(dir) = args.output.dir()? {
        wrote(&write_files(study, &modes, (speed_hz, &opts), dir)?);
    }
    Ok(())
}

/// The JSON document of the modes at `speed_hz`.
fn modes_doc(study: &Study, modes: &Modes, speed_hz: f64) -> serde_json::Value {
    let z = &study.model().mesh.nodes;
    json!({
        "rotor": study.spec.name,
        "speed_hz": speed_hz,
        "basis_size": modes.basis_size,
        "isotropic": modes.isotropic,
        "frequency_hz": modes.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>(),
        "rigid_body_modes": modes.rigid_body.iter().map(|r| json!({"kind": r.kind, "frequency_hz": 0.0, "modal_mass": r.modal_mass})).collect::<Vec<_>>(),
        "modes": modes.modes.iter().enumerate().map(|(i, m)| json!({
            "index": i + 1,
            "frequency_hz": m.frequency_hz,
            "damping_ratio": m.damping_ratio,
            "whirl": m.whirl,
            "whirl_ratio": m.whirl_ratio,
            "rigid": m.rigid,
            "modal_mass_kg": m.modal_mass,
            "eigenvalue": {"re": m.eigenvalue.re, "im": m.eigenvalue.im},
            "shape": {
                "z_m": z,
                "x_re": m.x.iter().map(|v| v.re).collect::<Vec<_>>(),
                "x_im": m.x.iter().map(|v| v.im).collect::<Vec<_>>(),
                "y_re": m.y.iter().map(|v| v.re).collect::<Vec<_>>(),
                "y_im": m.y.iter().map(|v| v.im).collect::<Vec<_>>(),
            },
        })).collect::<Vec<_>>(),
    })
}

/// The table of the modes at `speed_hz`: the rigid-body modes, then the oscillating ones.
fn modes_table(name: &str, modes: &Modes, speed_hz: f64) -> String {
    let mut rows: Vec<Vec<Cell>> = modes
        .rigid_body
        .iter()
        .map(|r| {
            vec![
                Cell::Text("-".into()),
                Cell::Float(0.0),
                Cell::Text("-".into()),
                Cell::Text("-".into()),
                Cell::Text(format!("rigid body: {}", r.kind)),
            ]
        })
        .collect();
    rows.extend(modes.modes.iter().enumerate().map(|(i, m)| {
        vec![
            Cell::Int(i as i64 + 1),
            Cell::Float(m.frequency_hz),
            Cell::Float(m.damping_ratio),
            Cell::Text(m.whirl.to_string()),
            Cell::Text(if m.rigid {
                "rigid".into()
            } else {
                "elastic".into()
            }),
        ]
    }));
    format!(
        "modes of {} at {} Hz ({} rpm)\n{}",
        name,
        speed_hz,
        speed_hz * 60.0,
        format_table(
            &["mode", "frequency [Hz]", "damping ratio", "whirl", "kind"],
            &rows
        )
    )
}

/// modes.csv, mode_shapes.csv and the mode-shape figure in `dir`; the files written.
fn write_files(
    study: &Study,
    modes: &Modes,
    (speed_hz, opts): (f64, &ModalOptions),
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let p = dir.join("modes.csv");
    let csv_rows: Vec<Vec<Cell>> = modes
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            vec![
                Cell::Int(i as i64 + 1),
                Cell::Float(m.frequency_hz),
                Cell::Float(m.damping_ratio),
                Cell::Text(m.whirl.to_string()),
                Cell::Text(m.rigid.to_string()),
                Cell::Float(m.modal_mass),
            ]
        })
        .collect();
    let heads = [
        "mode",
        "frequency_hz",
        "damping_ratio",
        "whirl",
        "rigid",
        "modal_mass_kg",
    ];
    write_csv_rows(&p, &heads, &csv_rows)?;
    written.push(p);
    let p = dir.join("mode_shapes.csv");
    let z = &study.model().mesh.nodes;
    let mut headers = vec!["z_m".to_string()];
    let mut cols = vec![z.clone()];
    for (i, m) in modes.modes.iter().enumerate() {
        let shape = ambrotor::study::real_shape(&m.x, &m.y);
        headers.push(format!("mode{}_x", i + 1));
        cols.push(shape.0);
        headers.push(format!("mode{}_y", i + 1));
        cols.push(shape.1);
    }
    let h: Vec<&str> = headers.iter().map(String::as_str).collect();
    write_csv(&p, &h, &cols)?;
    written.push(p);
    let fig = report::figures::mode_shapes(&study.mode_shapes(speed_hz, opts)?);
    written.extend(fig.save(&dir.join("mode_shapes"))?);
    Ok(written)
}
