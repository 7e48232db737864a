//! The report's API 617 check at the critical speeds of the machine: per controller one table
//! of its closed-loop crossings with 1× (`design.json` `api617_at_critical_speeds`), each row
//! with its whirl, plane mode, damping ratio, amplification factor and where it comes from,
//! the separation margin required and found, and the verdict in words.

use super::fmt;
use ambrotor::closedloop::api617_crossings::{AmplificationSource, CrossingCheck};
use ambrotor::closedloop::{Design, LoopController, WholeRotor};
use ambrotor::modal::Whirl;
use ambrotor::report::html::{Block, Section};
use ambrotor::standards::api617::{AF_NO_MARGIN, HEAVY_DAMPING_RATIO};

/// The section, one table per controller with crossings; None when no controller has one.
pub(super) fn section(d: &Design, has_range: bool) -> Option<Section> {
    let w = d.analyses.whole_rotor.as_ref();
    let law = d.synthesis.law;
    let rows = &d.analyses.api617_crossings;
    let mut s = Section::new(
        "api617-crossings",
        "API 617 at the critical speeds of the machine",
    )
    .block(Block::text(super::verdicts::relabel(
        "Each controller's critical speeds are the crossings of its closed-loop Campbell diagram with 1× (PID alone and PID + LQG on the loop as built around the whole rotor, PID + LQ on the design model). At a forward crossing the amplification factor (AF) is the API 617 unbalance response's peak within the crossing's half-power band; otherwise (a backward crossing, which the forward unbalance does not excite, or no peak there) it is 1/(2ζ) of the crossing's pole. Where ζ ≤ 0 the loop is unstable at the crossing: there is no amplification factor and the standard's largest margin is required.",
        law,
    )));
    s = s.block(Block::text(failures(d, has_range)));
    for (c, list, key) in [
        (LoopController::Pid, &rows.pid, "pid"),
        (LoopController::Lq, &rows.lq, "lq"),
        (LoopController::Lqg, &rows.lqg, "lqg"),
    ] {
        if list.is_empty() {
            continue;
        }
        let table: Vec<Vec<String>> = list.iter().map(|r| row(r, c, w, has_range)).collect();
        s = s.block(Block::table(
            format!(
                "{}: API 617 at its {} crossings with 1× (design.json api617_at_critical_speeds.{key})",
                c.label_with(law),
                list.len()
            ),
            &[
                "crossing [Hz]",
                "whirl",
                "mode",
                "ζ",
                "AF",
                "AF from",
                "required SM [%]",
                "SM [%]",
                "verdict",
                "1× current beyond the bias (API 617 unbalance)",
            ],
            table,
        ));
    }
    (s.blocks.len() > 1).then_some(s)
}

/// The API 617 failures at the crossings in words, each with its controller, speed, whirl and
/// margins (or that there is none, or that nothing is judged without an operating range).
fn failures(d: &Design, has_range: bool) -> String {
    if !has_range {
        return "API 617 separation margins: not judged, the rotor file has no [operating] speed range.".into();
    }
    let rows = &d.analyses.api617_crossings;
    let law = d.synthesis.law;
    let mut failed = Vec::new();
    let mut judged = 0;
    for (c, list) in [
        (LoopController::Pid, &rows.pid),
        (LoopController::Lq, &rows.lq),
        (LoopController::Lqg, &rows.lqg),
    ] {
        for r in list {
            judged += usize::from(r.check.pass.is_some());
            if r.check.pass != Some(false) {
                continue;
            }
            let margins = match (r.check.margin_percent, r.check.required_margin_percent) {
                (Some(sm), Some(req)) => {
                    format!(": {sm:.1} % from the operating range, {req:.1} % required")
                }
                _ => String::new(),
            };
            let whirl = match r.crossing.whirl {
                Some(Whirl::Forward) => " (forward)",
                Some(Whirl::Backward) => " (backward)",
                None => "",
            };
            failed.push(format!(
                "{} at {:.1} Hz{whirl}{margins}",
                c.label_with(law),
                r.crossing.speed_hz
            ));
        }
    }
    if failed.is_empty() {
        format!("API 617 separation margins: no crossing fails ({judged} judged).")
    } else {
        format!(
            "API 617 FAILS at {} of the {judged} crossings judged: {}.",
            failed.len(),
            failed.join("; ")
        )
    }
}

/// One row of controller `c`'s table.
fn row(
    r: &CrossingCheck,
    c: LoopController,
    w: Option<&WholeRotor>,
    has_range: bool,
) -> Vec<String> {
    let x = &r.crossing;
    let opt = |v: Option<f64>| v.map_or("-".to_string(), fmt);
    let whirl = match x.whirl {
        Some(Whirl::Forward) => "forward",
        Some(Whirl::Backward) => "backward",
        _ => "-",
    };
    let mode = match (x.mode, w) {
        (Some(m), Some(w)) => w.mode_words(m),
        (Some(m), None) => format!("plane mode {m}"),
        (None, _) => "design model".to_string(),
    };
    let source = match r.amplification_source {
        AmplificationSource::Response => match r.response_peak_hz {
            Some(p) => format!("unbalance response peak at {p:.1} Hz"),
            None => "unbalance response".to_string(),
        },
        AmplificationSource::Damping => "1/(2ζ)".to_string(),
        AmplificationSource::None => "none (ζ ≤ 0)".to_string(),
    };
    let unstable_as_built = w.is_some_and(|w| w.unstable_near(c, x.speed_hz));
    vec![
        fmt(x.speed_hz),
        whirl.to_string(),
        mode,
        format!("{:.4}", x.damping_ratio),
        opt(r.check.amplification_factor),
        source,
        opt(r.check.required_margin_percent),
        opt(r.check.margin_percent),
        verdict(r, unstable_as_built, has_range),
        beyond_bias(r),
    ]
}

/// The AMBs whose 1× control current under the API 617 unbalance exceeds the bias across the
/// crossing's band, with the peak and the speeds, in words (`none` when none does).
pub(super) fn beyond_bias(r: &CrossingCheck) -> String {
    if r.current_beyond_bias.is_empty() {
        return "none".to_string();
    }
    r.current_beyond_bias
        .iter()
        .map(|b| {
            format!(
                "{}: {:.3} A at {:.1} Hz against its {:.3} A bias ({:.1}-{:.1} Hz): beyond the linear range",
                b.amb,
                b.peak_current_a,
                b.peak_speed_hz,
                b.bias_current_a,
                b.speed_range_hz[0],
                b.speed_range_hz[1]
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The verdict of a row in words.
fn verdict(r: &CrossingCheck, unstable_as_built: bool, has_range: bool) -> String {
    let chk = &r.check;
    let mut v = match (chk.pass, chk.required_margin_percent, chk.margin_percent) {
        (None, _, _) if !has_range => {
            "not judged: the rotor file has no [operating] speed range".to_string()
        }
        (None, _, _) => "not judged".to_string(),
        (Some(true), None, _) => format!("pass: AF below {AF_NO_MARGIN}, no margin required"),
        (Some(true), Some(req), Some(sm)) => {
            format!("pass: {sm:.1} % from the operating range, {req:.1} % required")
        }
        (Some(false), Some(req), Some(sm)) => {
            format!("FAIL: {sm:.1} % from the operating range, {req:.1} % required")
        }
        (Some(p), _, _) => if p { "pass" } else { "FAIL" }.to_string(),
    };
    let z = r.crossing.damping_ratio;
    if z >= HEAVY_DAMPING_RATIO {
        v += &format!("; a heavily damped pole (ζ {z:.2}), not a resonance an unbalance builds up");
    }
    if z <= 0.0 {
        v += "; the loop is UNSTABLE at this crossing (ζ ≤ 0)";
    } else if unstable_as_built {
        v += "; the loop as built is UNSTABLE at this speed: not a state the machine can hold";
    }
    v
}
