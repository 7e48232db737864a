//! The acceptance part of `ambrotor design`: margins and ISO 14839-3 zones at the controller
//! input, the API 617 unbalance table, the closed-loop critical speeds and the static load of a
//! horizontal rotor, as table rows (the JSON keys are `ambrotor::study::DesignDocument`'s).

use ambrotor::closedloop::gravity::StaticLoad;
use ambrotor::closedloop::{ControllerVerdict, Design, LoopController, MachineCriticals};
use ambrotor::report::{format_table, Cell};

fn opt(v: Option<f64>) -> Cell {
    v.map_or(Cell::Text("-".into()), Cell::Float)
}

/// The rows of `v`; `unstable`: its loop is unstable as built (each zone then says so).
fn verdict_rows(v: &ControllerVerdict, unstable: bool) -> Vec<Vec<Cell>> {
    v.axes
        .iter()
        .flatten()
        .map(|a| {
            vec![
                Cell::Text(a.axis.clone()),
                Cell::Float(a.stability.sensitivity_peak),
                Cell::Float(20.0 * a.stability.sensitivity_peak.log10()),
                Cell::Float(a.stability.sensitivity_peak_hz),
                Cell::Text(super::zone_words(a.stability.zone.letter(), unstable)),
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
    match &d.analyses.whole_rotor {
        Some(w) => w.api617_word(c, speed_hz, pass),
        None => match pass {
            Some(true) => "pass".into(),
            Some(false) => "FAIL".into(),
            None => "-".into(),
        },
    }
}

pub fn acceptance_table(d: &Design, loads: &[StaticLoad], operating: bool) -> String {
    let a = &d.analyses.acceptance;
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
        "\nat the controller input (ISO 14839-3: excitation added to the sensor signal, one axis at a time), worst of rest and the speeds the LQ is designed for\n{} alone, with the signal chain ({how}):\n",
        d.synthesis.law
    );
    let unstable = |c: LoopController| super::unstable_as_built(d, c);
    t += &format_table(&head, &verdict_rows(&a.pid, unstable(LoopController::Pid)));
    t += &format!(
        "{} (Kalman filter), with the signal chain ({how}):\n",
        LoopController::Lqg.label_with(d.synthesis.law)
    );
    t += &format_table(&head, &verdict_rows(&a.lqg, unstable(LoopController::Lqg)));
    let c = &d.analyses.critical;
    let [pid_l, lq_l, lqg_l] = LoopController::ALL.map(|c| c.label_with(d.synthesis.law));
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
    let a = &d.analyses.acceptance;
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
                Cell::Text(c.label_with(d.synthesis.law)),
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
