//! `DIR/report.html`: the report's one page. Its figures (inlined SVG, in the paper's order, each
//! with a caption naming the command and the files it wrote), tables, numbers and captions are
//! drawn from the study's typed results (the ones the JSON files were written from) with the
//! builders the commands save their files with; nothing is read back from DIR.

use ambrotor::closedloop::ResponseKind;
use ambrotor::control::LoopAsBuilt;
use ambrotor::erom::Erom;
use ambrotor::report::html::rotor::rotor_svg;
use ambrotor::report::html::{write_atomic, Block, Page, Section};
use ambrotor::study::{
    is_paper_rotor, paper_comparison, DesignSummary, RestModes, RunupStudy, Study,
};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

mod crossings;
mod fig4;
mod figures;
mod iso;
mod level1;
mod rejection;
mod runup;
mod verdicts;
pub(crate) use figures::THRUST_STEP_N;
use figures::{data_links, FigureInputs};
use iso::iso_section;
use verdicts::{caption_for, verdict_section};

/// (section id, section title, file stem, caption, producing command). `{r}` in a caption is
/// the rotor file.
const FIGURES: &[(&str, &str, &str, &str, &str)] = &[
    ("fig2", "Fig. 2: mode shapes (FE, free-free)", "mode_shapes",
     "Free-free mode shapes of the FE model at rest (translation along z; rigid-body motions dashed); AMB and sensor stations marked.",
     "ambrotor modes {r} --out DIR"),
    ("fig2", "", "erom_modes",
     "The retained elastic modes of the FE model and their values at the EROM stations (the rigid body elements of Fig. 3).",
     "ambrotor erom {r} --out DIR"),
    ("fig4", "Fig. 4-5: frequency responses at 0 and 30 Hz", "frf_0hz",
     "Frequency response at rest, disturbance force at the first AMB to the displacement at the first sensor.",
     "ambrotor design {r} --out DIR"),
    ("fig4", "", "frf_30hz",
     "The same responses at 30 Hz spin (Fig. 5): the gyroscopic effect splits each peak of the springs model into a backward and a forward one.",
     "ambrotor design {r} --out DIR"),
    ("fig6", "Fig. 6: Campbell diagram", "campbell",
     "Natural frequencies of the free-free FE rotor against spin speed (forward solid, backward dashed, one colour per mode), the 1× line and the critical speeds where a branch crosses it.",
     "ambrotor campbell {r} --out DIR"),
    ("fig8", "Fig. 8: the PID (double lead-lag, eq. 27)", "controller_bode",
     "Gain and phase of the levitation controller of eq. 27 with the tuned gain.",
     "ambrotor design {r} --out DIR"),
    ("fig10", "Fig. 10-12: PID and PID + LQ at the speeds the LQ is designed for", "frf_CRITICAL",
     "Response at a speed the LQ is designed for (a 1× crossing of the FE rotor's own Campbell diagram, the paper's critical speed: Fig. 10-12 at 130, 210 and 320 Hz), PID alone and PID + LQ; the LQ lowers the elastic resonance crossing 1×.",
     "ambrotor design {r} --out DIR"),
    ("fig14", "Fig. 14-15: thrust axis with the PD of eq. 34", "thrust_frf",
     "Frequency response of the thrust axis (Fig. 14).",
     "ambrotor thrust {r} --out DIR"),
    ("fig14", "", "thrust_step", "Step response of the thrust axis (Fig. 15).", "ambrotor thrust {r} --out DIR"),
    ("beyond", "Closed-loop Campbell diagram and sensitivity", "closed_loop_campbell",
     "Closed-loop Campbell diagram with the damping ratio of every mode (PID and PID + LQ); negative damping is instability.",
     "ambrotor design {r} --out DIR"),
    ("beyond", "", "sensitivity_controller_input",
     "Sensitivity per axis at rest where ISO 14839-3 takes it: excitation added to the sensor signal at the controller input, one axis at a time, the other loops closed, PID alone with the rotor file's signal chain; zone limits A/B, B/C, C/D at |S| = 3, 4, 5. The worst over rest and the speeds the LQ is designed for, with the margins, is in the table of the section on ISO 14839-3 below.",
     "ambrotor design {r} --out DIR"),
    ("beyond", "", "sensitivity",
     "Sensitivity per axis at rest of the input-side loop: broken at the current input of the full-state PID + LQ loop (not ISO 14839-3's point: the full-state LQ needs every state and is not what a DSP runs); the zone lines for scale.",
     "ambrotor design {r} --out DIR"),
];

/// The closed-loop modes at rest with the PID (frequency, damping ratio), from the design.
fn rest_modes(study: &Study) -> Option<Block> {
    let d = study.design(study.design_speeds_hz()?).ok()?;
    let at_rest = RestModes::of(d)?;
    let rows: Vec<Vec<String>> = (at_rest.modes.iter())
        .map(|m| vec![fmt(m.frequency_hz), fmt(m.damping_ratio)])
        .collect();
    Some(Block::table(
        format!(
            "Closed-loop modes at rest with the {} (each a pair, x and y), spin {} Hz",
            ambrotor::control::radial_law_name(&study.spec),
            at_rest.speed_hz
        ),
        &["frequency [Hz]", "damping ratio"],
        rows,
    ))
}

fn fmt(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

/// Table 1: distance from the centre of gravity, and on the paper's rotor also from B5 (the
/// paper's frame).
fn table1(erom: &Erom, paper: bool) -> Block {
    let b5 = (erom.elements.iter())
        .find(|e| paper && e.name == "B5")
        .map(|e| e.z_m);
    let mut rows: Vec<Vec<String>> = Vec::new();
    for e in erom.elements.iter().chain(std::iter::once(&erom.reference)) {
        let mut r = vec![e.name.clone(), fmt(e.z_m), fmt(e.distance_m)];
        if let Some(z5) = b5 {
            r.push(fmt(e.z_m - z5));
        }
        r.extend([
            fmt(e.mass_kg),
            fmt(e.inertia_x_kg_m2),
            fmt(e.inertia_y_kg_m2),
            fmt(e.inertia_z_kg_m2),
        ]);
        rows.push(r);
    }
    let mut h = vec!["element", "z [m]", "from CG [m]"];
    if b5.is_some() {
        h.push("from B5 [m] (paper's frame)");
    }
    h.extend(["mass [kg]", "J_X [kg m²]", "J_Y [kg m²]", "J_P [kg m²]"]);
    Block::table(
        format!(
            "Table 1: the EROM's rigid body elements and reference body (largest constraint residual {:.2e}); ambrotor erom, erom_table1.csv",
            erom.residual
        ),
        &h,
        rows,
    )
}

/// Builds the page for the rotor file `rotor` from the study's results and writes
/// `dir/report.html` (and `dir/paper.json` for the paper's rotor); `count` is the modes table's.
pub fn write(
    rotor: &Path,
    (study, lab): (&Study, &LoopAsBuilt),
    dir: &Path,
    (speeds_hz, count): (&[f64], usize),
    runup: Option<&RunupStudy>,
) -> Result<PathBuf> {
    let spec = &study.spec;
    let r = rotor.display().to_string();
    let figs = FigureInputs {
        study,
        speeds_hz,
        count,
    };
    let mut page = Page::new(format!("ambrotor report: {}", spec.name))
        .intro(format!(
            "Rotor file {r}. {}. Every verdict below is on one loop: {}. The figures are drawn from the results the files beside this page were written from; each caption names the command that made it.",
            spec.description,
            lab.line()
        ))
        .section(rotor_section(study));
    for s in figure_sections(&figs, &r) {
        page = page.section(s);
    }
    let sections = [
        runup.map(|u| runup::section(u, dir, (&spec.name, &r))),
        verdict_section(&figs),
        study
            .computed_design(speeds_hz)
            .and_then(|d| crossings::section(d, spec.operating.is_some())),
        iso_section(study),
        level1::level1_section(study, dir, &r, speeds_hz),
        rejection::rejection_section(study, dir, speeds_hz, &r),
        paper_section(study, dir, speeds_hz)?,
        checks_section(study, speeds_hz),
    ];
    for s in sections.into_iter().flatten() {
        page = page.section(s);
    }
    let path = dir.join("report.html");
    page.write(&path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// The rotor drawn to scale and its mass properties.
fn rotor_section(study: &Study) -> Section {
    let (spec, model) = (&study.spec, study.model());
    let mp = model.mass_properties();
    let stations: Vec<(f64, String)> = match (&spec.erom.stations, &spec.erom.names) {
        (Some(z), Some(n)) => z.iter().copied().zip(n.iter().cloned()).collect(),
        _ => Vec::new(),
    };
    let info = Block::table(
        "The rotor (ambrotor info, info.json)",
        &["quantity", "value"],
        vec![
            vec!["length [m]".into(), fmt(spec.length())],
            vec!["mass [kg]".into(), fmt(mp.mass_kg)],
            vec!["centre of gravity z [m]".into(), fmt(mp.cg_z_m)],
            vec![
                "diametral inertia about the CG [kg m²]".into(),
                fmt(mp.diametral_inertia_kg_m2),
            ],
            vec!["polar inertia [kg m²]".into(), fmt(mp.polar_inertia_kg_m2)],
            vec!["FE elements".into(), model.elements.len().to_string()],
        ],
    );
    Section::new("rotor", "The rotor, to scale")
        .block(Block::figure(
            &rotor_svg(spec, &stations),
            "The rotor drawn to scale (z left to right from the bottom end; diameters vertical at the same scale): shaft sections, disks, AMBs (red), sensors (green) and EROM stations (blue, dashed).",
            &[],
        ))
        .block(info)
}

/// The figures of [`FIGURES`] in the paper's order, the responses at the design's critical
/// speeds in place of `frf_CRITICAL`; each (section id, title, stem, caption, command).
fn figure_list(
    study: &Study,
    speeds_hz: &[f64],
) -> Vec<(&'static str, String, String, String, &'static str)> {
    // The design's responses at its critical speeds (`ambrotor design` names them by speed).
    let mut critical: Vec<String> = study
        .computed_design(speeds_hz)
        .map(|d| {
            d.analyses
                .responses
                .iter()
                .filter(|r| r.kind == ResponseKind::CriticalSpeed)
                .map(|r| format!("{:.0}", r.speed_hz))
                .collect()
        })
        .unwrap_or_default();
    critical.dedup();
    FIGURES
        .iter()
        .flat_map(|&(id, title, stem, caption, cmd)| {
            if stem != "frf_CRITICAL" {
                return vec![(
                    id,
                    title.to_string(),
                    stem.to_string(),
                    caption.to_string(),
                    cmd,
                )];
            }
            critical
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let t = if i == 0 { title } else { "" };
                    let c = format!("{caption} Here at {v} Hz spin.");
                    (id, t.to_string(), format!("frf_{v}hz"), c, cmd)
                })
                .collect()
        })
        .collect()
}

/// The sections of the known figures the study has results for.
fn figure_sections(figs: &FigureInputs, r: &str) -> Vec<Section> {
    let study = figs.study;
    let mut sections: Vec<Section> = Vec::new();
    for (id, title, stem, caption, cmd) in figure_list(study, figs.speeds_hz) {
        let Some(svg) = figs
            .figure(&stem)
            .and_then(|f| f.svg(Path::new(&stem)).ok())
        else {
            continue;
        };
        if sections.last().is_none_or(|s| s.id != id) {
            let t = if title.is_empty() { id } else { title.as_str() };
            sections.push(Section::new(id, t));
        }
        let links = data_links(&stem);
        let links: Vec<&str> = links.iter().map(String::as_str).collect();
        let (title, caption) = caption_for(study, &stem, &title, &caption);
        let Some(mut s) = sections.pop() else {
            continue;
        };
        if !title.is_empty() {
            s.title = title;
        }
        let text = format!("{caption} Made by: {} ({stem}.svg).", cmd.replace("{r}", r));
        s = s.block(Block::figure(&svg, text, &links));
        if stem == "frf_0hz" {
            if let Some(b) = rest_modes(study) {
                s = s.block(b);
            }
        }
        if stem == "erom_modes" {
            if let Ok(erom) = study.erom() {
                s = s.block(table1(erom, is_paper_rotor(&study.spec)));
            }
        }
        sections.push(s);
    }
    sections
}

/// The paper's numbers beside ours, on the paper's rotor (also written as `paper.json`).
fn paper_section(study: &Study, dir: &Path, speeds_hz: &[f64]) -> Result<Option<Section>> {
    let spec = &study.spec;
    if !is_paper_rotor(spec) {
        return Ok(None);
    }
    let rigid = study
        .computed_design(speeds_hz)
        .map(|d| d.analyses.rigid_modes_hz.as_slice());
    let campbell = study.critical_speed_campbell(speeds_hz)?;
    // The Fig. 4 peaks of the springs model at rest (light damping), from the design.
    let fig4: Option<Vec<f64>> = study
        .computed_design(speeds_hz)
        .and_then(|_| study.equivalent_bearings(speeds_hz).ok())
        .and_then(|e| Some(e.light_damping.response(0.0)?.peaks_hz.clone()));
    let rows = paper_comparison(spec, study.model(), &campbell, rigid, fig4.as_deref())?;
    write_atomic(
        &dir.join("paper.json"),
        serde_json::to_string_pretty(&rows)?.as_bytes(),
    )?;
    let t: Vec<Vec<String>> = rows
        .iter()
        .map(|p| {
            let dev = if p.deviation_kind == "mm" {
                format!("{:+.2} mm", p.deviation)
            } else {
                format!("{:+.2} %", 100.0 * p.deviation)
            };
            vec![
                p.quantity.clone(),
                p.unit.clone(),
                fmt(p.paper),
                fmt(p.ours),
                dev,
                p.source.clone(),
            ]
        })
        .collect();
    Ok(Some(Section::new("paper", "The paper beside us").block(
        Block::table(
            "Every number the paper states, ours computed from the rotor file (paper.json)",
            &[
                "quantity",
                "unit",
                "paper",
                "ours",
                "deviation",
                "where in the paper",
            ],
            t,
        ),
    )))
}

/// The EROM's constraint residuals and the design's Riccati residuals and verdicts.
fn checks_section(study: &Study, speeds_hz: &[f64]) -> Option<Section> {
    let spec = &study.spec;
    let mut checks = Section::new("checks", "Numbers a reviewer checks");
    // The EROM of the report's EROM section (rotors on AMBs or free).
    let erom = (spec.bearings.is_empty() || !spec.ambs.is_empty())
        .then(|| study.erom().ok())
        .flatten();
    if let Some(e) = erom {
        let rows: Vec<Vec<String>> = e
            .residuals
            .iter()
            .map(|(n, r)| vec![n.clone(), fmt(*r)])
            .collect();
        checks = checks.block(Block::table(
            "EROM constraint residuals (erom.json)",
            &["constraint", "relative residual"],
            rows,
        ));
    }
    if let Some(d) = study.computed_design(speeds_hz) {
        let doc = DesignSummary::new(&spec.name, d);
        let num = |v: f64| if v.is_finite() { fmt(v) } else { "-".into() };
        let yes = |s: bool| if s { "stable" } else { "UNSTABLE" }.to_string();
        let [pid, lq, lqg] = ambrotor::control::ControllerKind::ALL.map(|c| c.label_for(spec));
        checks = checks.block(Block::table(
            "Control design (design.json)",
            &["quantity", "value"],
            vec![
                vec!["LQ Riccati residual".into(), num(doc.riccati_residual)],
                vec![
                    "Kalman Riccati residual".into(),
                    num(doc.kalman_riccati_residual),
                ],
                vec![
                    format!("{pid} over the speed range, as built"),
                    yes(doc.stable_pid),
                ],
                vec![
                    format!("{lq} over the speed range (design model)"),
                    yes(doc.stable),
                ],
                vec![
                    format!("{lqg} over the speed range, as built"),
                    yes(doc.stable_lqg),
                ],
            ],
        ));
    }
    (!checks.blocks.is_empty()).then_some(checks)
}

#[cfg(test)]
mod tests;
