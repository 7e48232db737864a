//! The stability verdicts of `ambrotor design` in words: each controller on its loop as built
//! (the whole rotor for PID alone and PID + LQG, the sampled loop for PID + LQ), the top-level
//! verdict, and the ISO 14839-3 zone of a loop unstable as built.

use ambrotor::closedloop::{Design, LoopController, WholeRotor};
use ambrotor::input::RotorSpec;
use ambrotor::study::DesignSummary;

/// True when controller `c` of `d` is unstable as built at some analysed speed (the whole
/// rotor for PID and PID + LQG, the sampled loop for PID + LQ; false where not judged).
pub fn unstable_as_built(d: &Design, c: LoopController) -> bool {
    let a = &d.analyses;
    match (c, &a.whole_rotor, &a.lq_as_built) {
        (LoopController::Lq, _, Some(v)) => !v.stable,
        (LoopController::Pid, Some(w), _) => !w.pid.stable,
        (LoopController::Lqg, Some(w), _) => !w.lqg.stable,
        _ => false,
    }
}

/// An ISO 14839-3 zone letter, with the words of a loop unstable as built.
pub fn zone_words(zone: char, unstable: bool) -> String {
    if unstable {
        format!("zone {zone} (loop unstable as built: not a verdict)")
    } else {
        zone.to_string()
    }
}

/// The whole-rotor verdicts in words, with the ideal PID + LQ line `lq` between them and the
/// spillover table after.
fn whole_rotor_text(w: &WholeRotor, lq: &str, spec: &RotorSpec) -> String {
    let mut t = format!("{}\n", w.model_line());
    t += &format!("{}\n", super::speeds::verdict(w, &w.pid, spec));
    t += lq;
    t += &format!("{}\n", super::speeds::verdict(w, &w.lqg, spec));
    let lines = w.spillover_lines();
    if !lines.is_empty() {
        t += "spillover (modes the design model leaves out; least damped over the speeds):\n";
        t += &lines.join("\n");
        t += "\n";
    }
    t
}

/// The stability verdicts (whole rotor, or the design model without it) and the LQ weight.
pub fn verdicts_text(d: &Design, doc: &DesignSummary, speeds: &[f64], spec: &RotorSpec) -> String {
    let mut t = String::new();
    let say = |name: &str, ok: bool, bad: &[f64]| {
        if ok {
            format!(
                "{name}: stable over {}-{} Hz\n",
                speeds[0],
                speeds[speeds.len() - 1]
            )
        } else {
            let v = format!("{name}: UNSTABLE at {bad:?} Hz\n");
            super::speeds::with_operating_range(v, spec, bad)
        }
    };
    let bad = &doc.unstable_speeds_hz;
    match &d.analyses.whole_rotor {
        Some(w) => {
            let lq = match &d.analyses.lq_as_built {
                Some(v) => format!("{}\n", v.verdict_line(d.synthesis.law)),
                None => say(
                    &format!(
                        "{} (design model)",
                        LoopController::Lq.label_with(d.synthesis.law)
                    ),
                    doc.stable_lq,
                    &bad.lq,
                ),
            };
            t += &whole_rotor_text(w, &lq, spec)
        }
        None => {
            let [pid, lq, lqg] = LoopController::ALL.map(|c| c.label_with(d.synthesis.law));
            t += &say(&pid, doc.stable_pid, &bad.pid);
            t += &say(&lq, doc.stable_lq, &bad.lq);
            t += &say(&format!("{lqg} (Kalman filter)"), doc.stable_lqg, &bad.lqg);
        }
    }
    t += &format!(
        "every controller stable as built (design.json stable): {}\n",
        if doc.stable { "yes" } else { "NO" }
    );
    t += &format!(
        "LQ weight {:e}{}; Riccati residual {:.2e}\n\n",
        d.synthesis.lq.weight,
        match &d.synthesis.weight.unmet {
            None => String::new(),
            Some(why) => format!(
                " ({} dB not reached at every peak: {why})",
                d.synthesis.options.target_reduction_db
            ),
        },
        d.synthesis.lq.residual
    );
    t
}
