//! The API 617 rows of a loop unstable as built, marked (`loop_unstable`): a response peak or a
//! crossing's separation check of PID alone or PID + LQG where the whole-rotor verdict finds
//! the loop unstable at the analysed speed nearest the row's, of PID + LQ where its sampled
//! loop as built is (`lq_as_built.rs`). Such a peak is no response the machine can have and its
//! amplification factor no resonance of a stable loop.

use super::{Acceptance, Api617Crossings, LoopController, LqAsBuilt, WholeRotor};

impl LqAsBuilt {
    /// True when the loop is unstable at the analysed speed nearest `speed_hz`.
    pub fn unstable_near(&self, speed_hz: f64) -> bool {
        let distance = |s: &f64| (s - speed_hz).abs();
        self.speeds_hz
            .iter()
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
            .is_some_and(|s| self.unstable_speeds_hz.contains(s))
    }
}

/// True when `c`'s loop as built is unstable near `speed_hz` (false where it was not judged:
/// no whole rotor for PID and PID + LQG, an analog loop for PID + LQ).
fn unstable(
    (whole, lq): (Option<&WholeRotor>, Option<&LqAsBuilt>),
    c: LoopController,
    speed_hz: f64,
) -> bool {
    match c {
        LoopController::Lq => lq.is_some_and(|v| v.unstable_near(speed_hz)),
        _ => whole.is_some_and(|w| w.unstable_near(c, speed_hz)),
    }
}

/// `acceptance`'s API 617 peaks and the crossings' rows marked (module doc).
pub(super) fn mark(
    acceptance: &mut Acceptance,
    mut crossings: Api617Crossings,
    on: (Option<&WholeRotor>, Option<&LqAsBuilt>),
) -> Api617Crossings {
    use LoopController::{Lq, Lqg, Pid};
    for (c, peaks) in [
        (Pid, &mut acceptance.api617),
        (Lq, &mut acceptance.api617_lq),
        (Lqg, &mut acceptance.api617_lqg),
    ] {
        for p in peaks.iter_mut() {
            p.loop_unstable = unstable(on, c, p.check.speed_hz);
        }
    }
    for (c, rows) in [
        (Pid, &mut crossings.pid),
        (Lq, &mut crossings.lq),
        (Lqg, &mut crossings.lqg),
    ] {
        for r in rows.iter_mut() {
            r.loop_unstable = unstable(on, c, r.crossing.speed_hz);
        }
    }
    crossings
}
