//! The acceptance part of `ambrotor design`: margins and ISO 14839-3 zones at the controller
//! input, the API 617 unbalance table, the closed-loop critical speeds and the static load of a
//! horizontal rotor, as table rows and as the JSON keys added to the design summary.

use ambrotor::closedloop::gravity::StaticLoad;
use ambrotor::closedloop::{
    AxisVerdict, ControllerVerdict, Design, LoopController, MachineCriticals,
};
use ambrotor::report::{format_table, Cell};
use anyhow::Result;
use serde_json::{json, Map, Value};

fn opt(v: Option<f64>) -> Cell {
    v.map_or(Cell::Text("-".into()), Cell::Float)
}

fn verdict_rows(v: &ControllerVerdict) -> Vec<Vec<Cell>> {
    v.axes
        .iter()
        .flatten()
        .map(|a| {
            vec![
                Cell::Text(a.axis.clone()),
                Cell::Float(a.stability.sensitivity_peak),
                Cell::Float(20.0 * a.stability.sensitivity_peak.log10()),
                Cell::Float(a.stability.sensitivity_peak_hz),
                Cell::Text(a.stability.zone.letter().to_string()),
                opt(a.stability.gain_margin_db),
                opt(a.stability.phase_margin_deg),
                Cell::Float(a.speed_hz),
            ]
        })
        .collect()
}

/// The text of the acceptance checks.
/// The API 617 verdict word, marked when the loop is unstable as built there.
fn api617_word(d: &Design, c: LoopController, speed_hz: f64, pass: Option<bool>) -> String {
    match &d.whole_rotor {
        Some(w) => w.api617_word(c, speed_hz, pass),
        None => match pass {
            Some(true) => "pass".into(),
            Some(false) => "FAIL".into(),
            None => "-".into(),
        },
    }
}

pub fn acceptance_table(d: &Design, loads: &[StaticLoad], operating: bool) -> String {
    let a = &d.acceptance;
    let head = [
        "axis",
        "|S|max",
        "|S|max [dB]",
        "at [Hz]",
        "ISO zone",
        "gain margin [dB]",
        "phase margin [deg]",
        "worst at spin [Hz]",
    ];
    let how = if a.sampled {
        "sampled-data loop, exact on the unit circle"
    } else {
        "delay exact"
    };
    let mut t = format!(
        "\nat the controller input (ISO 14839-3: excitation added to the sensor signal, one axis at a time), worst of rest and the critical speeds\n{} alone, with the signal chain ({how}):\n",
        d.law
    );
    t += &format_table(&head, &verdict_rows(&a.pid));
    t += &format!(
        "{} (Kalman filter), with the signal chain ({how}):\n",
        LoopController::Lqg.label_with(d.law)
    );
    t += &format_table(&head, &verdict_rows(&a.lqg));
    let c = &d.critical;
    let [pid_l, lq_l, lqg_l] = LoopController::ALL.map(|c| c.label_with(d.law));
    t += &format!(
        "closed-loop critical speeds (crossings of the closed-loop Campbell with 1x on the loop as built, whole rotor in {} plane modes; {lq_l} on the design model):\n  {pid_l}: {}\n  {lq_l}: {}\n  {lqg_l}: {}\n",
        c.plane_modes,
        MachineCriticals::words(&c.pid),
        MachineCriticals::words(&c.lq),
        MachineCriticals::words(&c.lqg)
    );
    if let Some(u) = a.unbalance_g_mm {
        t += &api617_table(d, u, operating);
    }
    if !loads.is_empty() {
        t += &loads_table(loads);
    }
    t
}

/// The API 617 unbalance response per controller (`u`: the unbalance, g mm).
fn api617_table(d: &Design, u: f64, operating: bool) -> String {
    let a = &d.acceptance;
    let mut t = String::new();
    t += &format!(
        "\nAPI 617 unbalance response (per controller, U = 6350 W/N = {u:.3} g mm split over the AMB stations){}\n",
        if operating {
            ""
        } else {
            "; no [operating] range: no separation verdict"
        }
    );
    let per_controller = [
        (LoopController::Pid, &a.api617),
        (LoopController::Lqg, &a.api617_lqg),
        (LoopController::Lq, &a.api617_lq),
    ];
    let rows: Vec<Vec<Cell>> = per_controller
        .iter()
        .flat_map(|(c, peaks)| peaks.iter().map(move |p| (c, p)))
        .map(|(c, p)| {
            vec![
                Cell::Text(c.label_with(d.law)),
                Cell::Float(p.check.speed_hz),
                opt(p.check.amplification_factor),
                opt(p.check.required_margin_percent),
                opt(p.check.margin_percent),
                Cell::Text(api617_word(d, *c, p.check.speed_hz, p.check.pass)),
                Cell::Text(format!("{} at {}", p.placement, p.output)),
            ]
        })
        .collect();
    t += &format_table(
        &[
            "controller",
            "peak [Hz]",
            "AF",
            "required SM [%]",
            "SM [%]",
            "verdict",
            "seen",
        ],
        &rows,
    );
    t
}

/// The static load of a horizontal rotor per AMB.
fn loads_table(loads: &[StaticLoad]) -> String {
    let mut t = String::new();
    t += "\nstatic load of the horizontal rotor (weight carried by the AMBs)\n";
    let rows: Vec<Vec<Cell>> = loads
        .iter()
        .map(|l| {
            vec![
                Cell::Text(l.amb.clone()),
                Cell::Float(l.load_n),
                opt(l.bias_current_a),
                Cell::Float(l.control_current_a),
                Cell::Text(if l.over_limit { "over the limit" } else { "" }.into()),
            ]
        })
        .collect();
    t += &format_table(
        &[
            "AMB",
            "load [N]",
            "bias current [A]",
            "control current [A]",
            "",
        ],
        &rows,
    );
    t
}

/// One per-axis JSON value of a verdict.
type Field = dyn Fn(&AxisVerdict) -> Value;

/// The per-axis keys of one controller, with `suffix` (`""` or `"_pid"`).
fn verdict_json(out: &mut Map<String, Value>, v: &ControllerVerdict, suffix: &str) {
    let by_axis = |f: &Field| -> Value {
        Value::Object(
            v.axes
                .iter()
                .flatten()
                .map(|a| (a.axis.clone(), f(a)))
                .collect(),
        )
    };
    let keys: [(&str, &Field); 6] = [
        ("sensitivity_peaks", &|a| {
            json!(a.stability.sensitivity_peak)
        }),
        ("sensitivity_peak_hz", &|a| {
            json!(a.stability.sensitivity_peak_hz)
        }),
        ("iso_zone", &|a| {
            json!(a.stability.zone.letter().to_string())
        }),
        ("gain_margin_db", &|a| json!(a.stability.gain_margin_db)),
        ("phase_margin_deg", &|a| json!(a.stability.phase_margin_deg)),
        ("sensitivity_worst_speed_hz", &|a| json!(a.speed_hz)),
    ];
    for (k, f) in keys {
        out.insert(format!("{k}{suffix}"), by_axis(f));
    }
}

/// Adds the acceptance keys to the design summary `doc` (an object). The summary's own
/// `sensitivity_peaks`, `sensitivity_peaks_pid` and `sensitivity_zones` (the full-state LQ loop
/// broken at the path input) are kept as `*_input_side`.
pub fn acceptance_json(doc: &mut Value, d: &Design, loads: &[StaticLoad]) -> Result<()> {
    let Some(out) = doc.as_object_mut() else {
        anyhow::bail!("the design summary is not a JSON object");
    };
    for (old, new) in [
        ("sensitivity_peaks", "sensitivity_peaks_lq_input_side"),
        ("sensitivity_peaks_pid", "sensitivity_peaks_pid_input_side"),
        ("sensitivity_zones", "sensitivity_zones_lq_input_side"),
    ] {
        if let Some(v) = out.remove(old) {
            out.insert(new.into(), v);
        }
    }
    let a = &d.acceptance;
    verdict_json(out, &a.lqg, "");
    verdict_json(out, &a.pid, "_pid");
    out.insert("sampled_data_loop".into(), json!(a.sampled));
    out.insert("api617_unbalance_g_mm".into(), json!(a.unbalance_g_mm));
    out.insert("api617".into(), serde_json::to_value(&a.api617)?);
    out.insert("api617_lqg".into(), serde_json::to_value(&a.api617_lqg)?);
    out.insert("api617_lq".into(), serde_json::to_value(&a.api617_lq)?);
    out.insert(
        "closed_loop_critical_speeds_hz".into(),
        serde_json::to_value(&d.critical)?,
    );
    out.insert(
        "api617_at_critical_speeds".into(),
        serde_json::to_value(&d.api617_crossings)?,
    );
    out.insert("static_load".into(), serde_json::to_value(loads)?);
    Ok(())
}
