//! The report's run-up section: the envelope figure, each controller's verdict in words and
//! the API 617 check of the envelope, all rendered from the typed [`RunupStudy`] (the library
//! computes them, `study::runup`).

use super::{data_links, fmt};
use crate::cli::simulate::{contact_figure_pair, ContactTrace};
use ambrotor::report::html::{Block, Section};
use ambrotor::report::write_csv;
use ambrotor::sim::static_point::SAG_FRACTION;
use ambrotor::sim::verdict::Summary;
use ambrotor::sim::{AmbStatic, ControllerKind, StaticPoint};
use ambrotor::study::{RunupRun, RunupSeparation, RunupStudy};
use std::path::Path;

/// The figures of this section (the page shows them here, not among the others).
pub(super) const FIGURE_STEMS: [&str; 3] = [
    "report_runup",
    "report_runup_orbits",
    "report_runup_contact",
];

/// What each controller is, in the words of the rotor file's law `law` (`label`: its short name,
/// [`RunupStudy::law_label`]).
fn controller_words(kind: ControllerKind, (law, label): (&str, &str)) -> String {
    match kind {
        ControllerKind::Pid => format!("{label} alone (the file's {law})"),
        ControllerKind::Lq => format!("{label} + LQ (the {law} with the full-state LQ)"),
        ControllerKind::Lqg => {
            format!("{label} + LQG (the {law} with the LQ on a Kalman filter: what a DSP runs)")
        }
    }
}

/// The law's names of `r` for [`controller_words`].
fn law(r: &RunupStudy) -> (&str, &str) {
    (&r.law, &r.law_label)
}

/// The run-up section of the page.
/// The envelope figure is drawn here from the run-up (the SVG in memory, the figure the report
/// wrote as `report_runup`); `name` is the rotor's name, `rotor` its file.
pub(super) fn section(r: &RunupStudy, dir: &Path, (name, rotor): (&str, &str)) -> Section {
    let mut s = Section::new(
        "runup",
        "Run-up through the critical speeds (time simulation)",
    );
    if let Ok(svg) = ambrotor::report::figures::runup(r, name).svg(&dir.join("report_runup")) {
        s = s.block(envelope_figure(r, rotor, &svg));
    }
    match contact_blocks(r, dir, rotor) {
        Ok(blocks) => {
            for b in blocks {
                s = s.block(b);
            }
        }
        Err(e) => s = s.block(Block::text(format!("contact figures not written: {e:#}"))),
    }
    let rows: Vec<Vec<String>> = r
        .runs
        .iter()
        .map(|run| verdict_row(r, run))
        .chain(r.failed.iter().map(|f| {
            let mut row = vec![controller_words(f.controller, law(r))];
            row.extend(std::iter::repeat_n("-".to_string(), 9));
            row.push(format!(
                "NOT RUN: the controller could not be designed: {}",
                f.reason
            ));
            row
        }))
        .collect();
    s = s.block(Block::table(
        "Verdict of the run-up per controller (runup.json): passed only with every critical speed it traversed passed (inside half the backup clearance, no touchdown, the loop as built stable there), no touchdown, inside the air gap and with no control current beyond the bias. The trajectory is the design model's (the EROM under the nonlinear AMBs); the stability verdict is the design's: the loop as built on the whole flexible rotor (design.json whole_rotor) for PID alone and PID + LQG, the design model's sampled loop for PID + LQ (it feeds back the design model's full state)",
        &[
            "controller",
            "verdict",
            "largest displacement at a sensor [m]",
            "largest displacement at each AMB (of its air gap)",
            "left the air gap",
            "largest current [A]",
            "current beyond bias",
            "touchdowns (peak force, penetration)",
            "closed-loop crossings with 1× in the run [Hz] (F forward, B backward)",
            "critical speeds passed [Hz]",
            "what the simulation saw",
        ],
        rows,
    ));
    s = s.block(static_table(r));
    let rows: Vec<Vec<String>> = (r.api617.iter())
        .map(|a| separation_row(a, &r.law_label))
        .collect();
    if !rows.is_empty() {
        s = s.block(Block::text(separation_words(r)));
        s = s.block(Block::table(
            "API 617 separation margins of the run-up's response peaks near each critical speed (amplification factor AF by the half-power method on the run-up envelope, AF < 2.5 needs no margin; margins against the rotor file's [operating] range; a run that left the air gap is not read; where the loop as built is unstable the peak is a growing transient, not a resonance, and no margin is claimed)",
            &[
                "controller",
                "sensor",
                "critical speed [Hz]",
                "peak speed [Hz]",
                "amplitude [m]",
                "AF",
                "required margin [%]",
                "margin [%]",
                "verdict",
                "current beyond bias within ±15 %",
            ],
            rows,
        ));
    }
    s
}

fn envelope_figure(r: &RunupStudy, rotor: &str, svg: &str) -> Block {
    let mut links = data_links("report_runup");
    links.extend(
        r.runs
            .iter()
            .map(|run| format!("report_runup_{}.csv", run.summary.controller.name())),
    );
    links.push("runup.json".into());
    let links: Vec<&str> = links.iter().map(String::as_str).collect();
    let shortened = if (r.rate_hz_per_s - r.file_rate_hz_per_s).abs() > 1e-9 {
        format!(
            " The ramp here is {:.0} Hz/s, {:.0}× the rotor file's {:.0} Hz/s, to keep the report short: a faster passage excites the resonances less, so these peaks are lower than in `ambrotor simulate {rotor} runup`, which runs the file's ramp.",
            r.rate_hz_per_s,
            r.rate_hz_per_s / r.file_rate_hz_per_s,
            r.file_rate_hz_per_s
        )
    } else {
        String::new()
    };
    let who: Vec<String> = r
        .runs
        .iter()
        .map(|run| controller_words(run.summary.controller, law(r)))
        .collect();
    let rejection = match r.runs.iter().any(|run| run.verdict.rejection_left_out) {
        true => " The controllers run WITHOUT the rotor file's [controller.unbalance_rejection] filter (its run with the filter is the unbalance-rejection section's): the currents and amplitudes here are those of the loop without it.",
        false => "",
    };
    let rotor_only = if r.rotor_only_speeds_hz.is_empty() {
        String::new()
    } else {
        " The rotor-only crossings (the FE rotor on its supports, campbell.json) are the dashed lines.".to_string()
    };
    Block::figure(
        svg,
        format!(
            "Largest radial displacement at each sensor against spin speed (bins of 2 Hz) while the speed is ramped from {:.0} to {:.0} Hz, the nonlinear rotor on its nonlinear AMBs under the digital controllers at {} Hz: {}. On each controller's curve, its critical speeds inside the run's range: the crossings of its closed-loop Campbell diagram with 1× on the loop as built (design.json closed_loop_critical_speeds_hz), forward whirl filled circles, backward hollow squares, as the design lists them; each is in the table below with whether the run passed it.{rejection}{rotor_only}{shortened}{} Made by: ambrotor report {rotor} --out DIR (report_runup.svg).",
            r.start_hz,
            r.end_hz,
            r.sample_rate_hz,
            who.join("; "),
            r.default_unbalance
                .as_ref()
                .map_or(String::new(), |u| format!(" Unbalance: {u}."))
        ),
        &links,
    )
}

/// One controller's row of the verdict table.
fn verdict_row(r: &RunupStudy, run: &RunupRun) -> Vec<String> {
    let m = &run.summary;
    let beyond: Vec<String> = m
        .current_beyond_bias
        .iter()
        .map(|b| b.to_string())
        .collect();
    let contact: Vec<String> = m
        .backup_bearings
        .iter()
        .zip(&m.peak_contact_force_n)
        .zip(&m.max_penetration_m)
        .filter(|((_, f), _)| **f > 0.0)
        .map(|((b, f), p)| format!("{b}: {f:.0} N, {:.1} µm", 1e6 * p))
        .collect();
    let crossings: Vec<String> = r
        .crossings_in_range(run)
        .map(|c| {
            let w = crate::cli::common::whirl_mark(c.whirl);
            format!("{:.1}{w}", c.speed_hz)
        })
        .collect();
    let or = |v: Vec<String>, none: &str| {
        if v.is_empty() {
            none.to_string()
        } else {
            v.join("; ")
        }
    };
    vec![
        controller_words(m.controller, law(r)),
        run.verdict.words(),
        fmt(m.largest_displacement_m()),
        amb_displacements(r, m),
        left_gap(m),
        fmt(m.largest_current_a()),
        or(beyond, "no"),
        if contact.is_empty() {
            "none".into()
        } else {
            format!("{}: {}", m.touchdowns.len(), contact.join("; "))
        },
        or(crossings, "none"),
        format!("{:.1?}", m.passed_critical_speeds_hz),
        m.verdict.clone(),
    ]
}

/// Each AMB's largest radial displacement in the run, with its fraction of the air gap.
fn amb_displacements(r: &RunupStudy, m: &Summary) -> String {
    let cells: Vec<String> = (r.ambs.iter().zip(&m.max_amb_displacement_m))
        .zip(&r.amb_air_gaps_m)
        .map(|((a, d), gap)| match gap {
            Some(g) => format!(
                "{a}: {:.1} µm ({:.1} % of its {:.0} µm gap)",
                1e6 * d,
                100.0 * d / g,
                1e6 * g
            ),
            None => format!("{a}: {:.1} µm", 1e6 * d),
        })
        .collect();
    if cells.is_empty() {
        "-".into()
    } else {
        cells.join("; ")
    }
}

/// Where the rotor left an AMB's air gap, in words (`no` when it stayed inside).
fn left_gap(m: &Summary) -> String {
    match &m.left_gap {
        Some(l) => format!(
            "LEFT the gap at {}: {:.1} Hz (t = {:.3} s), {:.1} µm against its {:.0} µm gap",
            l.amb,
            l.speed_hz,
            l.time_s,
            1e6 * l.displacement_m,
            1e6 * l.air_gap_m
        ),
        None if m.diverged_at_s.is_some() => "the motion diverged".into(),
        None => "no".into(),
    }
}

/// The static operating point of each controller's loop per AMB: where the rotor hangs under
/// its weight at the run's start speed, the currents that hold it there, and the flags.
fn static_table(r: &RunupStudy) -> Block {
    let mut rows: Vec<Vec<String>> = Vec::new();
    for run in &r.runs {
        let who = run.summary.controller.label_with(&r.law_label);
        let Some(sp) = &run.summary.static_point else {
            let mut row = vec![who, "-".into()];
            row.extend(std::iter::repeat_n("-".to_string(), 5));
            row.push("not solved: the loop's static point could not be found".into());
            rows.push(row);
            continue;
        };
        for a in &sp.ambs {
            rows.push(static_row(&who, sp, a));
        }
    }
    Block::table(
        format!("Static operating point per controller and AMB at the run's start speed, {:.0} Hz (runup.json summary.static_point): the loop as the simulation builds it under gravity, the linear loop's equilibrium refined by Newton's method on the AMB force law; flagged beyond {:.0} % of the air gap, over the current limit, or where the loop cannot hold the rotor (unstable at rest); a vertical rotor carries no weight on its radial AMBs and hangs at their centres", r.start_hz, 100.0 * SAG_FRACTION),
        &[
            "controller",
            "AMB",
            "displacement x, y [µm]",
            "of the air gap [%]",
            "current x, y [A]",
            "bias [A]",
            "current limit [A]",
            "flags",
        ],
        rows,
    )
}

/// One AMB's row of [`static_table`].
fn static_row(who: &str, sp: &StaticPoint, a: &AmbStatic) -> Vec<String> {
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    let [x, y] = a.displacement_m;
    let [ix, iy] = a.current_a;
    let mut flags = Vec::new();
    if sp.spectral_radius >= 1.0 {
        flags.push(format!(
            "the loop is UNSTABLE at rest (|z| {:.5}): it cannot hold the rotor here",
            sp.spectral_radius
        ));
    }
    if a.beyond_sag_fraction {
        flags.push(format!(
            "hangs beyond {:.0} % of the air gap",
            100.0 * SAG_FRACTION
        ));
    }
    if a.over_limit {
        flags.push("bias plus static current OVER the current limit".into());
    }
    vec![
        who.to_string(),
        a.amb.clone(),
        format!("{:.2}, {:.2}", 1e6 * x, 1e6 * y),
        if a.gap_fraction.is_finite() {
            format!("{:.1}", 100.0 * a.gap_fraction)
        } else {
            "-".into()
        },
        format!("{ix:.3}, {iy:.3}"),
        opt(a.bias_current_a),
        opt(a.current_limit_a),
        if flags.is_empty() {
            "none".into()
        } else {
            flags.join("; ")
        },
    ]
}

/// The run-up's API 617 separation checks in words: the crossings (controller and critical
/// speed) at which a sensor's peak fails its margin, each with its margins, or that none fails
/// of those judged, or why none is judged; the crossings where the loop as built is unstable
/// (no margin claimed) counted apart.
fn separation_words(r: &RunupStudy) -> String {
    let mut crossings: Vec<(ControllerKind, f64)> = Vec::new();
    let (mut failed, mut unstable, mut no_range) = (Vec::new(), 0, false);
    for a in &r.api617 {
        let key = (a.controller, a.critical_speed_hz);
        let first = !crossings.contains(&key);
        if first {
            crossings.push(key);
            unstable += usize::from(a.loop_unstable);
        }
        let Some(chk) = a.check.filter(|_| !a.loop_unstable) else {
            continue;
        };
        no_range |= chk.pass.is_none();
        if chk.pass == Some(false) && !failed.iter().any(|f: &(_, String)| f.0 == key) {
            let margins = match (chk.margin_percent, chk.required_margin_percent) {
                (Some(sm), Some(req)) => {
                    format!(": {sm:.1} % from the operating range, {req:.1} % required")
                }
                _ => String::new(),
            };
            let who = a.controller.label_with(&r.law_label);
            let what = format!(
                "{who} at {:.1} Hz ({}{margins})",
                a.critical_speed_hz, a.sensor
            );
            failed.push((key, what));
        }
    }
    let judged = (crossings.iter())
        .filter(|k| {
            (r.api617.iter()).any(|a| {
                (a.controller, a.critical_speed_hz) == **k
                    && !a.loop_unstable
                    && a.check.is_some_and(|c| c.pass.is_some())
            })
        })
        .count();
    let apart = match unstable {
        0 => String::new(),
        n => format!(
            " At {n} of the {} crossings the loop as built is unstable: no margin is claimed there.",
            crossings.len()
        ),
    };
    let head = "API 617 separation margins of the run-up";
    if !failed.is_empty() {
        let each: Vec<String> = failed.into_iter().map(|f| f.1).collect();
        return format!(
            "{head} FAIL at {} of the {judged} crossings judged: {}.{apart}",
            each.len(),
            each.join("; ")
        );
    }
    match judged {
        0 if no_range => {
            format!("{head}: not judged, the rotor file has no [operating] speed range.{apart}")
        }
        0 => format!("{head}: not judged, no response peak within ±15 % of a crossing.{apart}"),
        n => format!("{head}: no crossing fails ({n} judged).{apart}"),
    }
}

fn separation_row(a: &RunupSeparation, label: &str) -> Vec<String> {
    let opt = |v: Option<f64>| v.map_or("-".to_string(), fmt);
    let mut row = vec![
        a.controller.label_with(label),
        a.sensor.clone(),
        fmt(a.critical_speed_hz),
    ];
    let beyond: Vec<String> = a
        .current_beyond_bias
        .iter()
        .map(|b| b.to_string())
        .collect();
    let beyond = if beyond.is_empty() {
        "no".to_string()
    } else {
        beyond.join("; ")
    };
    let (Some(p), Some(chk)) = (a.peak, a.check) else {
        row.push(
            if a.traversed {
                "no peak within ±15 %"
            } else {
                "-"
            }
            .into(),
        );
        row.extend(std::iter::repeat_n("-".to_string(), 4));
        row.push(match (a.traversed, a.loop_unstable) {
            (false, _) => "NOT READ: the run did not traverse this crossing".into(),
            (true, true) => "NOT JUDGED: the loop as built is unstable here".into(),
            (true, false) => "none required (no resonance)".into(),
        });
        row.push(beyond);
        return row;
    };
    row.extend([
        fmt(p.speed_hz),
        fmt(p.amplitude),
        opt(chk.amplification_factor),
        opt(chk.required_margin_percent),
        opt(chk.margin_percent),
    ]);
    row.push(match (a.loop_unstable, chk.pass) {
        (true, _) => "NOT JUDGED: the loop as built is unstable here".into(),
        (false, Some(true)) => "pass".into(),
        (false, Some(false)) => "FAIL".into(),
        (false, None) => "- (no [operating] range)".into(),
    });
    row.push(beyond);
    row
}

/// The orbits of the backup stations in their clearance and the contact forces against time,
/// written into `dir` (SVG, PNG and one CSV) when a run touched down.
fn contact_blocks(r: &RunupStudy, dir: &Path, rotor: &str) -> anyhow::Result<Vec<Block>> {
    if r.backup_bearings.is_empty() || r.runs.iter().all(|run| !run.summary.touchdown) {
        return Ok(Vec::new());
    }
    let traces: Vec<ContactTrace> = r
        .runs
        .iter()
        .map(|run| ContactTrace {
            label: run.summary.controller.name().to_uppercase(),
            time_s: &run.contact_time_s,
            backup_m: &run.backup_m,
            contact_n: &run.contact_n,
        })
        .collect();
    let [orbits, forces] = contact_figure_pair(&r.backup_bearings, &traces);
    let mut headers = vec!["time_s".to_string()];
    let mut cols = vec![r.runs[0].contact_time_s.clone()];
    for run in &r.runs {
        let k = run.summary.controller.name();
        for (b, bb) in r.backup_bearings.iter().enumerate() {
            for (name, col) in [
                ("x_m", &run.backup_m[2 * b]),
                ("y_m", &run.backup_m[2 * b + 1]),
                ("contact_n", &run.contact_n[b]),
            ] {
                headers.push(format!("{k}_{}_{name}", bb.name));
                cols.push(col.clone());
            }
        }
    }
    let csv = format!("{}.csv", FIGURE_STEMS[2]);
    let hr: Vec<&str> = headers.iter().map(String::as_str).collect();
    write_csv(&dir.join(&csv), &hr, &cols)?;
    let mut blocks = Vec::new();
    let rows: Vec<String> = r
        .runs
        .iter()
        .flat_map(|run| &run.summary.touchdowns)
        .take(1)
        .map(|t| {
            format!(
                " The first touchdown: {} at {:.1} Hz (t = {:.3} s), {:.0} N peak.",
                t.station, t.speed_hz, t.time_s, t.peak_force_n
            )
        })
        .collect();
    for (stem, fig, what) in [
        (FIGURE_STEMS[1], orbits, "Orbit of each backup-bearing station in its clearance circle (dashed) over the run-up, per controller: inside the circle the rotor is free, on it the station rolls or slides on the bearing, beyond it by the bearing's elastic deflection."),
        (FIGURE_STEMS[2], forces, "Normal contact force on each backup bearing against time over the run-up, per controller."),
    ] {
        // Drawn in memory and saved beside the page (the report writes these files here).
        let (_, svg) = fig.save_with_svg(&dir.join(stem))?;
        let png = format!("{stem}.png");
        let links = [png.as_str(), csv.as_str(), "runup.json"];
        blocks.push(Block::figure(
            &svg,
            format!(
                "{what}{} Every touchdown is a row of runup.json (time, speed, bearing, peak force, duration, whirl). Made by: ambrotor report {rotor} --out DIR; the file's ramp: ambrotor simulate {rotor} runup --out DIR (backup_orbits, contact_force).",
                rows.concat()
            ),
            &links,
        ));
    }
    Ok(blocks)
}
