//! The report's verdicts on the machine in the file: PID and PID + LQG closed as the DSP runs
//! them around the whole flexible rotor (the design model's verdict beside), the spillover
//! table and the per-speed stability figure; and the captions that depend on the rotor at hand
//! (its controller kind, its own numbers).

use super::fmt;
use super::FigureInputs;
use crate::cli::design::stability::STEM;
use ambrotor::closedloop::WholeRotor;
use ambrotor::input::ControllerLaw;
use ambrotor::report::html::{Block, Section};
use ambrotor::study::{is_paper_rotor, Study};

/// The verdict section, if the design was made with the FE model.
pub(super) fn verdict_section(figs: &FigureInputs) -> Option<Section> {
    let study = figs.study;
    let d = study.design(study.design_speeds_hz()?).ok()?;
    let w = d.analyses.whole_rotor.as_ref()?;
    let doc = study.design_summary(study.design_speeds_hz()?).ok()?;
    let lq = if let Some(v) = &d.analyses.lq_as_built {
        v.verdict_line(w.law)
    } else if doc.stable_lq {
        "PID + LQ (ideal: the design model's full state measured, not realisable): stable on the design model.".to_string()
    } else {
        format!(
            "PID + LQ (ideal, design model): UNSTABLE at {:?} Hz.",
            doc.unstable_speeds_hz.lq
        )
    };
    let mut s = Section::new("verdicts", "Stability of the machine as built")
        .block(Block::text(format!("{}.", w.model_line())))
        .block(Block::text(w.verdict_line(&w.pid)))
        .block(Block::text(relabel(&lq, w.law)))
        .block(Block::text(w.verdict_line(&w.lqg)));
    let svg = figs
        .figure(STEM)
        .and_then(|f| f.svg(std::path::Path::new(STEM)).ok());
    if let Some(svg) = svg {
        let mut links = super::data_links(STEM);
        links.push("whole_rotor_spillover.csv".into());
        let links: Vec<&str> = links.iter().map(String::as_str).collect();
        let limit = if w.sample_time_s.is_some() {
            "the largest |z| of the one-sample transition matrix, stable below 1"
        } else {
            "the largest real part of the closed-loop poles, stable below 0"
        };
        let caption = format!("Per speed, {limit}: PID and PID + LQG on the whole rotor (solid) and on the design model (dashed). Made by: ambrotor design --out DIR ({STEM}.svg).");
        s = s.block(Block::figure(&svg, relabel(&caption, w.law), &links));
    }
    Some(s.block(spillover_table(w)).block(api617_table(d, w)))
}

/// API 617 per controller, failures and unstable loops marked.
fn api617_table(d: &ambrotor::closedloop::Design, w: &WholeRotor) -> Block {
    use ambrotor::closedloop::LoopController as C;
    let a = &d.analyses.acceptance;
    let opt = |v: Option<f64>| v.map_or("-".to_string(), fmt);
    let rows: Vec<Vec<String>> = [
        (C::Pid, &a.api617),
        (C::Lqg, &a.api617_lqg),
        (C::Lq, &a.api617_lq),
    ]
    .iter()
    .flat_map(|(c, peaks)| peaks.iter().map(move |p| (*c, p)))
    .map(|(c, p)| {
        vec![
            c.label_with(w.law),
            fmt(p.check.speed_hz),
            opt(p.check.amplification_factor),
            opt(p.check.required_margin_percent),
            opt(p.check.margin_percent),
            w.api617_word(c, p.check.speed_hz, p.check.pass),
            format!("{} at {}", p.placement, p.output),
        ]
    })
    .collect();
    let u = a.unbalance_g_mm.map_or("-".into(), |u| format!("{u:.3}"));
    Block::table(
        format!("API 617 unbalance response (U = {u} g mm; design.json api617, api617_lqg, api617_lq): per response peak the amplification factor, the separation margin required and found, and the verdict; a peak of a loop that is unstable as built at that speed is marked (it is not a response the machine can have)"),
        &["controller", "peak [Hz]", "AF", "required SM [%]", "SM [%]", "verdict", "seen"],
        rows,
    )
}

fn spillover_table(w: &WholeRotor) -> Block {
    let rows: Vec<Vec<String>> = w
        .spillover
        .iter()
        .filter(|m| !m.stable || m.free_free_hz < w.cutoff_hz)
        .filter_map(|m| {
            let p = m
                .poles
                .iter()
                .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))?;
            Some(vec![
                m.controller.label_with(w.law),
                w.mode_words(m.mode),
                fmt(p.frequency_hz),
                fmt(p.damping_ratio),
                fmt(p.speed_hz),
                if m.stable { "stable" } else { "UNSTABLE" }.to_string(),
            ])
        })
        .collect();
    Block::table(
        "Spillover: the modes the design model leaves out, closed-loop frequency and damping ratio of each at its least damped speed (every speed in whole_rotor_spillover.csv)",
        &["controller", "mode", "frequency [Hz]", "damping ratio", "at spin [Hz]", "verdict"],
        rows,
    )
}

/// What the file's levitation controller is, in words.
fn controller_words(study: &Study) -> (&'static str, &'static str) {
    let spec = &study.spec;
    let laws: Vec<ControllerLaw> = spec
        .ambs
        .iter()
        .map(|a| spec.controller.radial.for_amb(&a.name).law.clone())
        .collect();
    match laws.first() {
        Some(ControllerLaw::LeadLag) | None => (
            "the PID (double lead-lag, eq. 27)",
            "Gain and phase of the levitation controller of eq. 27 with the tuned gain.",
        ),
        Some(ControllerLaw::Pid { .. }) => (
            "the PID of the rotor file",
            "Gain and phase of the levitation controller, the PID kp + ki/s + kd s/(1 + s/ω_d) of the rotor file ([controller] kind = \"pid\").",
        ),
        Some(ControllerLaw::Transfer { .. }) => (
            "the transfer-function controller of the rotor file",
            "Gain and phase of the levitation controller of each AMB, the transfer function of the rotor file ([controller] kind = \"transfer\").",
        ),
        Some(ControllerLaw::StateSpace { .. }) => (
            "the state-space controller of the rotor file",
            "Gain and phase of the levitation controller of each AMB, the state space of the rotor file ([controller] kind = \"statespace\").",
        ),
    }
}

/// The title and caption of figure `stem` for this rotor (`default` when it does not depend
/// on it).
pub(super) fn caption_for(
    study: &Study,
    stem: &str,
    title: &str,
    default: &str,
) -> (String, String) {
    let (name, bode) = controller_words(study);
    let law = ambrotor::control::radial_law_name(&study.spec);
    let (title, caption) = match stem {
        "controller_bode" => (format!("Fig. 8: {name}"), bode.to_string()),
        "frf_0hz" => {
            let paper = is_paper_rotor(&study.spec)
                .then(|| super::fig4::paper_rest_caption(study, study.design_speeds_hz()?))
                .flatten();
            (
                title.to_string(),
                paper.unwrap_or_else(|| rest_response(study)),
            )
        }
        s if s.starts_with("frf_") && s != "frf_30hz" && s != "frf_0hz" => (
            title.to_string(),
            format!("Response at a speed the LQ is designed for (a 1× crossing of the FE rotor's own Campbell diagram, design.json lq_target_speeds_hz; the machine's critical speeds are the closed-loop crossings): {name} alone, with PID + LQ (ideal, design model) and PID + LQG; the LQ lowers the elastic resonance crossing 1×."),
        ),
        _ => (title.to_string(), default.to_string()),
    };
    (relabel(&title, law), relabel(&caption, law))
}

/// `text` with the paper's controller names ("PID", "PID + LQ", "PID + LQG") replaced by the
/// names of the rotor file's radial law `law` (unchanged for a PID).
pub(super) fn relabel(text: &str, law: &str) -> String {
    if law == "PID" {
        return text.to_string();
    }
    let [pid, lq, lqg] = ambrotor::control::ControllerKind::ALL.map(|c| c.label_with(law));
    let lq = lq.trim_end_matches(" (ideal)").to_string();
    text.replace("PID + LQG", "\u{1}")
        .replace("PID + LQ", "\u{2}")
        .replace("PID", &pid)
        .replace('\u{1}', &lqg)
        .replace('\u{2}', &lq)
}

/// The Fig. 4 caption from this rotor's data.
fn rest_response(study: &Study) -> String {
    let spec = &study.spec;
    let amb = spec.ambs.first().map_or("-", |a| a.name.as_str());
    let sensor = spec.sensors.first().map_or("-", |s| s.name.as_str());
    let rigid = study
        .design_speeds_hz()
        .and_then(|s| study.design(s).ok())
        .map(|d| {
            let f: Vec<String> = d
                .analyses
                .rigid_modes_hz
                .iter()
                .map(|f| format!("{f:.1}"))
                .collect();
            format!(
                " The closed-loop rigid modes at rest are at {} Hz.",
                f.join(" and ")
            )
        })
        .unwrap_or_default();
    let (name, _) = controller_words(study);
    format!("Frequency response at rest, disturbance force at the first AMB ({amb}) to the displacement at the first sensor ({sensor}), the closed loop with {name}, and the rotor on the equivalent springs of the loop (dashed; ambrotor design, equivalent_bearings in design.json).{rigid} The closed-loop modes at rest are listed below the figure.")
}

#[cfg(test)]
mod tests {
    use super::relabel;

    #[test]
    fn captions_name_the_files_law() {
        let text = "PID alone, PID + LQ and PID + LQG";
        assert_eq!(relabel(text, "PID"), text);
        assert_eq!(
            relabel(text, "transfer function"),
            "transfer function alone, transfer function + LQ and transfer function + LQG"
        );
    }
}
