//! `DIR/report.html`: the report's one page, assembled after the analyses have written their
//! files into DIR. Figures are the SVG files beside it (inlined), in the paper's order, each
//! with a caption naming the command and the files; the numbers come from the rotor file
//! (recomputed: EROM Table 1, the paper comparison) and from the JSON files of the run.
//! Figures of DIR that the page does not know are shown at the end, so nothing is lost.

use ambrotor::control::LoopAsBuilt;
use ambrotor::erom::Erom;
use ambrotor::modal::ModalOptions;
use ambrotor::report::html::rotor::rotor_svg;
use ambrotor::report::html::{write_atomic, Block, Page, Section};
use ambrotor::study::{is_paper_rotor, paper_comparison, RunupStudy, Study};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

mod iso;
mod level1;
mod rejection;
mod runup;
mod verdicts;
use iso::iso_section;
use verdicts::{caption_for, verdict_section, STABILITY_STEM};

/// Branches per whirl direction of the report's Campbell diagram.
pub const CAMPBELL_COUNT: usize = 6;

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
     "Frequency response at rest, disturbance force at the first AMB to the displacement at the first sensor. The paper (§4.1, before its controller of §5) names peaks at the rigid modes (35 and 85 Hz) and the elastic modes (160 and 390 Hz). Three models: (1) the closed loop with the PID (solid); (2) the Fig. 4-5 model (orange dashed): the rotor on springs at the AMBs, acting on the displacement at their sensors as the loop does, whose stiffnesses put its rigid modes at the loop's 35.0 and 85.0 Hz, lightly damped (the EROM's modal damping ratio): it peaks where Fig. 4 does at the rigid modes and the 2nd elastic mode (the paper table below gives the numbers), and its 1st elastic peak is the free-free 158.8 Hz mode stiffened by the supports to about 189 Hz (as in the closed loop), which the paper names by its free-free value, \"around 160 Hz\" (Fig. 2); (3) the same supports fitted with the loop's own rigid damping (ζ 0.36 and 0.115, green dashed): no 35 Hz peak. So the closed loop's missing 35 Hz peak is its damping, not a reading of the plot: the lead-lag's phase lead at 35 Hz (44°) damps the parallel mode to ζ ≈ 0.36, and on this rotor a parallel-mode peak needs ζ below about 0.15 (tests/suite/paper_fig4.rs); below it the closed loop's response is its static compliance 1/(k_i K − k_s), the lead-lag's gain at rest being about 1/14 of its gain at 35 Hz. The fitted coefficients: ambrotor design (equivalent_bearings in design.json). The closed-loop modes at rest are listed below the figure.",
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
    ("fig10", "Fig. 10-12: PID and PID + LQ at the critical speeds", "frf_CRITICAL",
     "Response at a critical speed, PID alone and PID + LQ (the paper: Fig. 10-12 at 130, 210 and 320 Hz); the LQ lowers the elastic resonance crossing 1×.",
     "ambrotor design {r} --out DIR"),
    ("fig14", "Fig. 14-15: thrust axis with the PD of eq. 34", "thrust_frf",
     "Frequency response of the thrust axis (Fig. 14).",
     "ambrotor thrust {r} --out DIR"),
    ("fig14", "", "thrust_step", "Step response of the thrust axis (Fig. 15).", "ambrotor thrust {r} --out DIR"),
    ("beyond", "Beyond the paper", "closed_loop_campbell",
     "Closed-loop Campbell diagram with the damping ratio of every mode (PID and PID + LQ); negative damping is instability.",
     "ambrotor design {r} --out DIR"),
    ("beyond", "", "sensitivity_controller_input",
     "Sensitivity per axis at rest where ISO 14839-3 takes it: excitation added to the sensor signal at the controller input, one axis at a time, the other loops closed, PID alone with the rotor file's signal chain; zone limits A/B, B/C, C/D at |S| = 3, 4, 5. The worst over rest and the critical speeds, with the margins, is in the table of the section on ISO 14839-3 below.",
     "ambrotor design {r} --out DIR"),
    ("beyond", "", "sensitivity",
     "Sensitivity per axis at rest of the input-side loop: broken at the current input of the full-state PID + LQ loop (not ISO 14839-3's point: the full-state LQ needs every state and is not what a DSP runs); the zone lines for scale.",
     "ambrotor design {r} --out DIR"),
];

fn read(dir: &Path, name: &str) -> Option<String> {
    std::fs::read_to_string(dir.join(name)).ok()
}

fn r_name(rotor: &Path) -> String {
    rotor.display().to_string()
}

/// The closed-loop modes at rest with the PID (frequency, damping ratio), from the design.
fn rest_modes(study: &Study) -> Option<Block> {
    let d = study.design(study.design_speeds_hz()?).ok()?;
    let at_rest = d.campbell_pid.first()?;
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut last = f64::NAN;
    for m in &at_rest.modes {
        if (m.frequency_hz - last).abs() <= 1e-6 * last.abs() || m.frequency_hz > 1000.0 {
            continue;
        }
        last = m.frequency_hz;
        rows.push(vec![fmt(m.frequency_hz), fmt(m.damping_ratio)]);
    }
    Some(Block::table(
        format!(
            "Closed-loop modes at rest with the PID (each a pair, x and y), spin {} Hz",
            at_rest.speed_hz
        ),
        &["frequency [Hz]", "damping ratio"],
        rows,
    ))
}

fn json(dir: &Path, name: &str) -> Option<serde_json::Value> {
    serde_json::from_str(&read(dir, name)?).ok()
}

fn data_links(dir: &Path, stem: &str) -> Vec<String> {
    [format!("{stem}.csv"), format!("{stem}.png")]
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .collect()
}

fn fmt(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

/// Table 1 in both frames: distance from the centre of gravity and from B5 (the paper's).
fn table1(erom: &Erom) -> Block {
    let b5 = erom.elements.iter().find(|e| e.name == "B5").map(|e| e.z_m);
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

/// Builds the page for the rotor file `rotor` from the files in `dir` and writes
/// `dir/report.html` (and `dir/paper.json` for the paper's rotor).
pub fn write(
    rotor: &Path,
    (study, lab): (&Study, &LoopAsBuilt),
    dir: &Path,
    speeds_hz: &[f64],
    runup: Option<&RunupStudy>,
) -> Result<PathBuf> {
    let spec = &study.spec;
    let model = study.model();
    let r = rotor.display().to_string();
    let mp = model.mass_properties();
    let mut page = Page::new(format!("ambrotor report: {}", spec.name))
        .intro(format!(
            "Rotor file {r}. {}. Every verdict below is on one loop: {}. The figures are the SVG files beside this page; each caption names the command that made it.",
            spec.description,
            lab.line()
        ));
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
    page = page.section(
        Section::new("rotor", "The rotor, to scale")
            .block(Block::figure(
                &rotor_svg(spec, &stations),
                "The rotor drawn to scale (z left to right from the bottom end; diameters vertical at the same scale): shaft sections, disks, AMBs (red), sensors (green) and EROM stations (blue, dashed).",
                &[],
            ))
            .block(info),
    );
    let mut used = Vec::new();
    let mut current: Option<Section> = None;
    // The responses at the critical speeds: frf_<speed>hz other than at 0 and 30 Hz.
    let mut critical: Vec<(f64, String)> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| {
            let n = e.ok()?.file_name().to_string_lossy().to_string();
            let v: f64 = n
                .strip_prefix("frf_")?
                .strip_suffix("hz.svg")?
                .parse()
                .ok()?;
            (v != 0.0 && v != 30.0).then(|| (v, format!("frf_{v}hz")))
        })
        .collect();
    critical.sort_by(|a, b| a.0.total_cmp(&b.0));
    let expanded = FIGURES.iter().flat_map(|&(id, title, stem, caption, cmd)| {
        if stem == "frf_CRITICAL" {
            critical
                .iter()
                .enumerate()
                .map(|(i, (v, s))| {
                    let t = if i == 0 { title } else { "" };
                    (
                        id,
                        t,
                        s.clone(),
                        format!("{caption} Here at {v} Hz spin."),
                        cmd,
                    )
                })
                .collect::<Vec<_>>()
        } else {
            vec![(id, title, stem.to_string(), caption.to_string(), cmd)]
        }
    });
    for (id, title, stem, caption, cmd) in expanded.collect::<Vec<_>>() {
        let stem = stem.as_str();
        let Some(svg) = read(dir, &format!("{stem}.svg")) else {
            continue;
        };
        used.push(stem.to_string());
        if current.as_ref().is_none_or(|s| s.id != id) {
            if let Some(s) = current.take() {
                page = page.section(s);
            }
            let t = if title.is_empty() { id } else { title };
            current = Some(Section::new(id, t));
        }
        let links = data_links(dir, stem);
        let links: Vec<&str> = links.iter().map(String::as_str).collect();
        let (title, caption) = caption_for(study, stem, title, &caption);
        if !title.is_empty() {
            current = current.map(|mut s| {
                s.title = title.clone();
                s
            });
        }
        let text = format!(
            "{caption} Made by: {} ({stem}.svg).",
            cmd.replace("{r}", &r)
        );
        let s = current
            .take()
            .map(|s| s.block(Block::figure(&svg, text, &links)));
        current = s;
        if stem == "frf_0hz" {
            if let Some(b) = rest_modes(study) {
                current = current.map(|s| s.block(b));
            }
        }
        if stem == "erom_modes" {
            if let Ok(erom) = study.erom() {
                current = current.map(|s| s.block(table1(erom)));
            }
        }
    }
    if let Some(s) = current.take() {
        page = page.section(s);
    }
    // Figures of DIR the list above does not know.
    let mut other = Section::new("other", "Other figures");
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    names.sort();
    for p in names {
        let stem = p
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        if used.contains(&stem)
            || runup::FIGURE_STEMS.contains(&stem.as_str())
            || stem == STABILITY_STEM
            || stem == level1::LEVEL1_STEM
            || stem == rejection::REJECTION_STEM
        {
            continue;
        }
        if let Ok(svg) = std::fs::read_to_string(&p) {
            let links = data_links(dir, &stem);
            let links: Vec<&str> = links.iter().map(String::as_str).collect();
            other = other.block(Block::figure(&svg, format!("{stem}.svg"), &links));
        }
    }
    if let Some(r) = runup {
        page = page.section(runup::section(r, dir, &r_name(rotor)));
    }
    if let Some(s) = verdict_section(study, dir) {
        page = page.section(s);
    }
    if let Some(s) = iso_section(study) {
        page = page.section(s);
    }
    if let Some(s) = level1::level1_section(study, dir, &r_name(rotor)) {
        page = page.section(s);
    }
    if let Some(s) = rejection::rejection_section(study, dir, &r_name(rotor)) {
        page = page.section(s);
    }
    if !other.blocks.is_empty() {
        page = page.section(other);
    }
    let design = study
        .design_speeds_hz()
        .and_then(|s| study.design_summary(s).ok())
        .and_then(|d| serde_json::to_value(d).ok());
    if is_paper_rotor(spec) {
        let rigid: Option<Vec<f64>> = design
            .as_ref()
            .and_then(|d| serde_json::from_value(d["rigid_modes_hz"].clone()).ok());
        let opts = ModalOptions {
            count: CAMPBELL_COUNT,
            basis: None,
        };
        let campbell = study.campbell(speeds_hz, &opts, None)?;
        // The Fig. 4 peaks of the springs model at rest (light damping), from the design.
        let fig4: Option<Vec<f64>> = study
            .design_speeds_hz()
            .and_then(|s| study.design(s).ok())
            .and_then(|d| {
                let sets = super::design::equivalent::equivalent(study, d);
                let h = super::design::equivalent::curve(sets.first()?, 0.0)?;
                let r = d.responses.iter().find(|r| r.speed_hz == 0.0)?;
                Some(ambrotor::closedloop::equivalent::peaks_hz(
                    &r.frequency_hz,
                    h,
                ))
            });
        let rows = paper_comparison(spec, model, &campbell, rigid.as_deref(), fig4.as_deref())?;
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
        page = page.section(
            Section::new("paper", "The paper beside us").block(Block::table(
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
            )),
        );
    }
    let mut checks = Section::new("checks", "Numbers a reviewer checks");
    if let Some(e) = json(dir, "erom.json") {
        let rows: Vec<Vec<String>> = e["residuals"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|r| {
                vec![
                    r["constraint"].as_str().unwrap_or("").to_string(),
                    fmt(r["relative_residual"].as_f64().unwrap_or(f64::NAN)),
                ]
            })
            .collect();
        checks = checks.block(Block::table(
            "EROM constraint residuals (erom.json)",
            &["constraint", "relative residual"],
            rows,
        ));
    }
    if let Some(d) = &design {
        let num = |k: &str| d[k].as_f64().map_or("-".to_string(), fmt);
        let yes = |k: &str| match d[k].as_bool() {
            Some(true) => "stable".to_string(),
            Some(false) => "UNSTABLE".to_string(),
            None => "-".to_string(),
        };
        let [pid, lq, lqg] = ambrotor::control::ControllerKind::ALL.map(|c| c.label_for(spec));
        checks = checks.block(Block::table(
            "Control design (design.json)",
            &["quantity", "value"],
            vec![
                vec!["LQ Riccati residual".into(), num("riccati_residual")],
                vec![
                    "Kalman Riccati residual".into(),
                    num("kalman_riccati_residual"),
                ],
                vec![
                    format!("{pid} over the speed range, as built"),
                    yes("stable_pid"),
                ],
                vec![
                    format!("{lq} over the speed range (design model)"),
                    yes("stable"),
                ],
                vec![
                    format!("{lqg} over the speed range, as built"),
                    yes("stable_lqg"),
                ],
            ],
        ));
    }
    if !checks.blocks.is_empty() {
        page = page.section(checks);
    }
    let path = dir.join("report.html");
    page.write(&path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}
