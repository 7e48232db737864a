//! `ambrotor stability ROTOR.toml`: the API 617 Level I stability analysis of the AMB loop as
//! built (`ambrotor::study::stability`): the anticipated cross-coupling Q_A of the impellers,
//! the log decrement of the first forward mode against the added cross-coupling, Q_0, the
//! screening criteria and the verdict; `--out DIR` writes `stability.json`, `stability.csv`
//! and the δ(Q) figure `stability_log_decrement` (SVG + PNG).

use super::common::{study, wrote, Output};
use ambrotor::closedloop::LoopController;
use ambrotor::report::{format_table, write_csv, Cell, Figure, Panel, Series, Style};
use ambrotor::standards::api617_level1::{MIN_LOG_DECREMENT, MIN_Q_RATIO};
use ambrotor::study::stability::{StabilityOptions, StabilityStudy};
use anyhow::Result;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rotor file (TOML) with [[impeller]] entries and [operating] max_speed_hz.
    pub rotor: PathBuf,
    /// PID alone or PID + LQG; default the one the design recommends, stated.
    #[arg(long, value_enum)]
    pub controller: Option<LoopController>,
    /// Points of the log decrement curve against Q.
    #[arg(long, default_value_t = 41)]
    pub points: usize,
    /// Speed range START:STOP:COUNT (Hz) of the design whose controller is analysed, as
    /// `ambrotor design --speeds` (the Level I analyses the controller that design reports).
    #[arg(long, default_value = "0:400:41")]
    pub speeds: String,
    #[command(flatten)]
    pub output: Output,
}

fn table(r: &StabilityStudy, rotor: &str) -> String {
    let rows: Vec<Vec<Cell>> = r
        .impellers
        .iter()
        .map(|i| {
            vec![
                Cell::Text(i.name.clone()),
                Cell::Float(i.z),
                Cell::Float(i.qa_n_per_m),
            ]
        })
        .collect();
    let q0 = r.q0_n_per_m.map_or_else(
        || format!("above {:.4e}", r.q0_bracket_n_per_m[0]),
        |q| format!("{q:.4e}"),
    );
    format!(
        "API 617 Level I stability of {rotor} at the maximum continuous speed {} Hz ({} rpm)\n\
         loop as built: {} ({}), {} model\n\n{}\n\
         anticipated cross-coupling QA = {:.4e} N/m\n\
         first forward mode at Q = 0: {:.2} Hz, log decrement {:.4}\n\
         first forward mode at QA:    {:.2} Hz, log decrement {:.4} (criterion ≥ {MIN_LOG_DECREMENT})\n\
         Q0 (log decrement zero) = {q0} N/m, Q0/QA = {:.3} (criterion ≥ {MIN_Q_RATIO})\n\
         whole loop stable at QA: {}\n{}\n",
        r.speed_hz,
        60.0 * r.speed_hz,
        r.controller.label_with(r.law),
        r.controller_choice,
        r.loop_model,
        format_table(&["impeller", "z [m]", "q_A [N/m]"], &rows),
        r.qa_n_per_m,
        r.mode_at_zero.frequency_hz,
        r.mode_at_zero.log_decrement,
        r.mode_at_qa.frequency_hz,
        r.mode_at_qa.log_decrement,
        r.screening.q_ratio,
        r.loop_stable_at_qa,
        r.verdict.join("\n"),
    )
}

pub(super) fn figure(r: &StabilityStudy, rotor: &str) -> Figure {
    let q: Vec<f64> = r.curve.iter().map(|p| p.q_n_per_m).collect();
    let d: Vec<f64> = r.curve.iter().map(|p| p.log_decrement).collect();
    let (lo, hi) = (0.0, q.last().copied().unwrap_or(1.0));
    let mut p = Panel::new("added cross-coupled stiffness Q [N/m]", "log decrement δ")
        .series(Series::new("first forward mode", q, d))
        .series(
            Series::new(
                format!("δ = {MIN_LOG_DECREMENT} (criterion at QA)"),
                vec![lo, hi],
                vec![MIN_LOG_DECREMENT; 2],
            )
            .style(Style::Dashed)
            .color(1),
        )
        .vline(r.qa_n_per_m, "QA")
        .marker(
            r.qa_n_per_m,
            r.log_decrement,
            format!("δ(QA) = {:.3}", r.log_decrement),
        );
    if let Some(q0) = r.q0_n_per_m {
        p = p.vline(q0, "Q0");
    }
    Figure::new(format!(
        "{rotor}: API 617 Level I, {} at {} Hz",
        r.controller.label_with(r.law),
        r.speed_hz
    ))
    .panel(p.legend(true))
}

pub fn run(args: &Args) -> Result<()> {
    anyhow::ensure!(args.points >= 2, "--points must be at least 2");
    anyhow::ensure!(
        args.controller != Some(LoopController::Lq),
        "--controller: stability takes pid or lqg (the LQ measures the full state: no DSP runs it)"
    );
    let s = study(&args.rotor)?;
    let opts = StabilityOptions {
        controller: args.controller,
        curve_points: args.points,
        speeds_hz: super::campbell::parse_range(&args.speeds, "--speeds")?,
    };
    let r = s.stability(&opts)?;
    let rotor = &s.spec.name;
    let doc = json!({
        "rotor": rotor,
        "speed_hz": r.speed_hz,
        "log_decrement": r.log_decrement,
        "q0_n_per_m": r.q0_n_per_m,
        "qa_n_per_m": r.qa_n_per_m,
        "level1_pass": r.level1_pass,
        "level2_required": r.level2_required,
        "criteria": {
            "edition": "API 617 7th ed. (2002) 2.6.5 / API RP 684 2nd ed. (2005) SP6.8.5.10",
            "min_log_decrement_at_qa": MIN_LOG_DECREMENT,
            "min_q0_over_qa": MIN_Q_RATIO,
            "csr_criterion_below_q0_over_qa": ambrotor::standards::api617_level1::CSR_Q_RATIO,
            "screening": r.screening,
        },
        "analysis": r,
    });
    args.output.print("stability", &doc, &table(&r, rotor))?;
    if let Some(dir) = args.output.dir()? {
        let mut files = Vec::new();
        let p = dir.join("stability.csv");
        let col = |f: fn(&ambrotor::study::stability::CurvePoint) -> f64| {
            r.curve.iter().map(f).collect::<Vec<f64>>()
        };
        write_csv(
            &p,
            &["q_n_per_m", "log_decrement", "frequency_hz", "loop_stable"],
            &[
                col(|c| c.q_n_per_m),
                col(|c| c.log_decrement),
                col(|c| c.frequency_hz),
                col(|c| f64::from(u8::from(c.loop_stable))),
            ],
        )?;
        files.push(p);
        files.extend(figure(&r, rotor).save(&dir.join("stability_log_decrement"))?);
        wrote(&files);
    }
    Ok(())
}
