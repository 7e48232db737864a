//! The whole-rotor verdicts in words: what `design`, `campbell --amb` and the report say of
//! each controller on the machine in the file (`whole_rotor.rs` computes them).

use super::whole_rotor::{ControllerOnRotor, LoopPole, SpilloverMode, WholeRotor};
use super::LoopController;

/// The structural damping ratio of an assembled steel rotor (material hysteresis, fits and
/// laminations): 0.001 to 0.005. An undamped mode that the loop leaves less negatively damped
/// than the upper end is decided by the damping a rotor file without it leaves out (modal
/// damping adds to the loop's, to first order).
pub const STRUCTURAL_DAMPING: (f64, f64) = (0.001, 0.005);

/// `0-40, 100-400` style runs of the grid speeds in `bad` (consecutive on `grid`).
pub fn speed_runs(grid: &[f64], bad: &[f64]) -> String {
    let mut runs: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<usize> = None;
    for (i, s) in grid.iter().enumerate() {
        if !bad.contains(s) {
            continue;
        }
        match (prev, runs.last_mut()) {
            (Some(p), Some(last)) if p + 1 == i => last.1 = *s,
            _ => runs.push((*s, *s)),
        }
        prev = Some(i);
    }
    runs.iter()
        .map(|(a, b)| {
            if a == b {
                format!("{a}")
            } else {
                format!("{a}-{b}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

impl WholeRotor {
    /// The plane mode `mode` in words: `plane mode 6 (4th elastic, 1620.4 Hz at rest)`.
    pub fn mode_words(&self, mode: usize) -> String {
        let at_rest = self
            .mode_frequencies_hz
            .get(mode.wrapping_sub(1))
            .filter(|f| **f > 0.0)
            .map(|f| format!(", {f:.1} Hz at rest"))
            .unwrap_or_default();
        if mode <= self.rigid_modes {
            format!("plane mode {mode} (rigid{at_rest})")
        } else {
            let e = mode - self.rigid_modes;
            format!("plane mode {mode} ({}{} elastic{at_rest})", e, ordinal(e))
        }
    }

    /// The model the verdicts are on, in one line.
    pub fn model_line(&self) -> String {
        let lp = match self.sample_time_s {
            Some(t) => format!("the sampled loop at {:.0} Hz", 1.0 / t),
            None => "the continuous loop".into(),
        };
        format!(
            "whole rotor: FE rotor in {} plane modes (to {:.0} Hz; {} below {:.0} Hz, last change \
             {:.1e}), {lp}; the design model keeps {} elastic modes",
            self.plane_modes,
            self.highest_mode_hz,
            if self.converged {
                "converged"
            } else {
                "NOT converged"
            },
            self.cutoff_hz,
            self.convergence_change,
            self.design_model_elastic_modes
        )
    }

    /// The verdict of one controller in words (one or two sentences).
    pub fn verdict_line(&self, c: &ControllerOnRotor) -> String {
        let name = c.controller.label_with(self.law);
        let (lo, hi) = (
            self.speeds_hz.first().copied().unwrap_or(0.0),
            self.speeds_hz.last().copied().unwrap_or(0.0),
        );
        let design = match (c.design_model_stable, c.stable) {
            (true, false) => " The design model (the EROM) calls it stable.",
            (false, true) => " The design model (the EROM) calls it unstable.",
            _ => "",
        };
        if c.stable {
            let least = c
                .least_damped
                .map(|p| format!("; least damped: {}", self.pole_words(&p)))
                .unwrap_or_default();
            return format!("{name}: stable over {lo}-{hi} Hz on the whole rotor{least}.{design}");
        }
        let worst = self.worst_unstable(c);
        let what = worst
            .map(|p| format!(": {}", self.pole_words(&p)))
            .unwrap_or_default();
        let fix = worst.map(|p| self.remedy(c, &p)).unwrap_or_default();
        let undamped = worst
            .filter(|p| {
                let elastic = p.mode.is_some_and(|m| m > self.rigid_modes);
                elastic
                    && self.structural_damping_ratio == 0.0
                    && p.damping_ratio > -STRUCTURAL_DAMPING.1
            })
            .map(|p| {
                format!(
                    " The rotor file gives its elastic modes no damping ([erom] damping_ratio = 0): \
                     this mode needs more than {} of its own to be stable (assembled steel rotors \
                     have {} to {}); give the rotor's measured or estimated damping ratio.",
                    damping_text(-p.damping_ratio),
                    STRUCTURAL_DAMPING.0,
                    STRUCTURAL_DAMPING.1
                )
            })
            .unwrap_or_default();
        format!(
            "{name}: UNSTABLE on the whole rotor at {} Hz{what}.{design}{fix}{undamped}",
            speed_runs(&self.speeds_hz, &c.unstable_speeds_hz)
        )
    }

    /// `plane mode 6 (…) at 1486.8 Hz, ζ −0.1095 at 400 Hz`.
    fn pole_words(&self, p: &LoopPole) -> String {
        let mode = p
            .mode
            .map(|m| self.mode_words(m))
            .unwrap_or("a controller pole".into());
        format!(
            "{mode} at {:.1} Hz, damping ratio {} at {} Hz",
            p.frequency_hz,
            damping_text(p.damping_ratio),
            p.speed_hz
        )
    }

    /// The least damped growing pole of an unstable controller.
    fn worst_unstable(&self, c: &ControllerOnRotor) -> Option<LoopPole> {
        c.least_damped
            .filter(|p| p.growth_per_s > 0.0)
            .or(c.least_damped)
    }

    /// What would make it stable.
    fn remedy(&self, c: &ControllerOnRotor, p: &LoopPole) -> String {
        let left_out = p
            .mode
            .is_some_and(|m| m > self.rigid_modes + self.design_model_elastic_modes);
        let searched = self
            .remedies
            .iter()
            .find(|r| r.controller == c.controller)
            .map(|r| r.words())
            .filter(|w| !w.is_empty())
            .map_or(String::new(), |w| format!("{w}; or "));
        let untried_filter = self
            .remedies
            .iter()
            .find(|r| r.controller == c.controller)
            .map_or(Some("a notch or low-pass"), |r| r.untried_filter());
        let elastic = p.mode.is_some_and(|m| m > self.rigid_modes);
        let mut s = format!(" To stabilise it: {searched}");
        let mut untried = Vec::new();
        if let (true, Some(filter)) = (elastic, untried_filter) {
            untried.push(format!(
                "{filter} at {:.0} Hz in the controller",
                p.frequency_hz
            ));
        }
        if c.controller == LoopController::Lqg {
            untried.push("a slower Kalman filter (less loop-transfer recovery)".to_string());
            if let (true, Some(m)) = (left_out, p.mode) {
                untried.push(format!(
                    "that mode in the design model ([erom] modes = {})",
                    m - self.rigid_modes
                ));
            }
        }
        if untried.is_empty() {
            s += "a retuned law for that mode";
        } else {
            s += &untried.join(", or ");
        }
        s += " (not tried by the design)";
        s + "."
    }

    /// The spillover modes whose loop is least damped, one line each (worst speed).
    pub fn spillover_lines(&self) -> Vec<String> {
        self.spillover
            .iter()
            .filter(|s| !s.stable || (s.free_free_hz < self.cutoff_hz && !s.aliased))
            .filter_map(|s| Some((s, least(s)?)))
            .map(|(s, p)| {
                format!(
                    "  {:<16} {:<30} {:>9.1} Hz  damping ratio {:>9} at {} Hz{}",
                    s.controller.label_with(self.law),
                    self.mode_words(s.mode),
                    p.frequency_hz,
                    damping_text(p.damping_ratio),
                    p.speed_hz,
                    match (s.stable, s.marginal) {
                        (false, _) => "  UNSTABLE",
                        (true, true) => "  marginal: undamped and not acted on by the loop",
                        (true, false) => "",
                    }
                ) + match (s.aliased, s.above_cutoff) {
                    (true, _) => " (above the Nyquist frequency: seen aliased)",
                    (false, true) => " (above the converged range)",
                    _ => "",
                }
            })
            .collect()
    }
}

impl WholeRotor {
    /// True when `controller`'s loop as built is unstable at the analysed speed nearest
    /// `speed_hz` (PID + LQ, ideal, has no loop as built: false).
    pub fn unstable_near(&self, controller: LoopController, speed_hz: f64) -> bool {
        let c = match controller {
            LoopController::Pid => &self.pid,
            LoopController::Lqg => &self.lqg,
            LoopController::Lq => return false,
        };
        let nearest = self
            .speeds_hz
            .iter()
            .copied()
            .min_by(|a, b| (a - speed_hz).abs().total_cmp(&(b - speed_hz).abs()));
        nearest.is_some_and(|s| c.unstable_speeds_hz.contains(&s))
    }

    /// The verdict word of an API 617 separation check of `controller` at `speed_hz`: `pass`,
    /// `FAIL` or `-`, with `, loop unstable as built` when the response is of an unstable loop
    /// (not a response the machine can have).
    pub fn api617_word(
        &self,
        controller: LoopController,
        speed_hz: f64,
        pass: Option<bool>,
    ) -> String {
        let word = match pass {
            Some(true) => "pass",
            Some(false) => "FAIL",
            None => "-",
        };
        if self.unstable_near(controller, speed_hz) {
            format!("{word} (loop unstable as built)")
        } else {
            word.to_string()
        }
    }
}

fn least(s: &SpilloverMode) -> Option<LoopPole> {
    s.poles
        .iter()
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .copied()
}

fn ordinal(n: usize) -> &'static str {
    match (n % 10, n % 100) {
        (1, 11) | (2, 12) | (3, 13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    }
}

/// A damping ratio in words: four decimals, or three significant digits below 1e-3 (an undamped
/// mode the loop barely moves, e.g. −1.29e-5, is not printed as −0.0000).
fn damping_text(zeta: f64) -> String {
    if zeta != 0.0 && zeta.abs() < 1e-3 {
        format!("{zeta:.2e}")
    } else {
        format!("{zeta:.4}")
    }
}
