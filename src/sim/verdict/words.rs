//! The verdict of a run in words (`super::Summary::verdict`): how the motion ended, the
//! levitation, the touchdowns and the protection of the backup bearings, the static point, the
//! loop at speed, the linear range, and the critical speeds passed or why not.

use super::{Summary, PROTECTION_FRACTION};
use crate::sim::contact::Whirl;
use crate::sim::scenario::Simulation;

/// The verdict of a run in words.
pub(super) fn verdict(sim: &Simulation, s: &Summary) -> String {
    let mut parts = Vec::new();
    if let Some(t) = s.diverged_at_s {
        parts.push(format!(
            "the motion ran away (non-finite state) at t = {t:.4} s"
        ));
    } else if let Some(l) = &s.left_gap {
        parts.push(format!(
            "the rotor left the air gap of {} ({:.3} mm, its station at {:.1} µm) at {:.1} Hz \
             (its currents are counted until then: past the gap the force law is not the \
             machine's)",
            l.amb,
            1e3 * l.air_gap_m,
            1e6 * l.displacement_m,
            l.speed_hz
        ));
    }
    if let Some(l) = &s.levitation {
        parts.push(match l.lift_off_s {
            // A rotor that never rose from 10 % to 90 % of its travel has no rise time (NaN).
            Some(t) if l.rise_time_s.is_nan() => format!(
                "lifted off at {t:.3} s but did not rise from 10 % to 90 % of its travel (no \
                 rise time), overshoot {:.1} %",
                l.overshoot_percent
            ),
            Some(t) => format!(
                "lifted off at {t:.3} s, rise time {:.1} ms, overshoot {:.1} %",
                1e3 * l.rise_time_s,
                l.overshoot_percent
            ),
            _ => "did not lift off its backup bearings".into(),
        });
    }
    touchdown_words(sim, s, &mut parts);
    if let Some(p) = &s.static_point {
        parts.extend(p.words());
    }
    if let Some(l) = s.loop_at_speed.as_ref().filter(|l| !l.stable) {
        parts.push(l.words());
    }
    for b in &s.current_beyond_bias {
        parts.push(format!(
            "{} needed more than its bias current at {} (peak {:.3} A of control current \
             against its {:.3} A bias: one coil off, the force law beyond its linear range)",
            b.amb,
            b.speeds(),
            b.peak_a,
            b.bias_a
        ));
    }
    if s.current_saturated {
        parts.push("a current command reached the amplifier's limit".into());
    }
    if !s.passed_critical_speeds_hz.is_empty() {
        parts.push(format!("passed {:.1?} Hz", s.passed_critical_speeds_hz));
    }
    for c in &s.critical_speeds {
        if let Some(why) = &c.not_passed {
            let whirl = c.whirl.map_or(String::new(), |w| format!(" ({w})"));
            parts.push(format!("did not pass {:.1} Hz{whirl}: {why}", c.speed_hz));
        }
    }
    if parts.is_empty() {
        parts.push("no touchdown, inside the linear range".into());
    }
    parts.join("; ")
}

/// Whether the machine held the rotor as intended (`Summary::held`); None for a drop.
pub(super) fn held(s: &Summary) -> Option<bool> {
    if s.drop.is_some() {
        return None;
    }
    let lifted = s
        .levitation
        .as_ref()
        .is_none_or(|l| l.lift_off_s.is_some() && l.rise_time_s.is_finite());
    let at_rest = s
        .static_point
        .as_ref()
        .is_none_or(|p| p.spectral_radius < 1.0);
    let at_speed = s.loop_at_speed.as_ref().is_none_or(|l| l.stable);
    let crossings = s.critical_speeds.iter().all(|c| !c.traversed || c.passed);
    Some(
        s.diverged_at_s.is_none()
            && s.left_gap.is_none()
            && !s.touchdown
            && lifted
            && at_rest
            && at_speed
            && crossings
            && s.current_beyond_bias.is_empty()
            && !s.current_saturated,
    )
}

/// The touchdowns, the protection and the backup bearings' load of a run, in words.
fn touchdown_words(sim: &Simulation, s: &Summary, parts: &mut Vec<String>) {
    for t in &s.touchdowns {
        let whirl = match (t.whirl, t.whirl_frequency_hz) {
            (Whirl::Bouncing, _) | (_, None) => "bouncing".to_string(),
            (w, Some(f)) => format!(
                "{} whirl at {f:.1} Hz",
                if w == Whirl::Forward {
                    "forward"
                } else {
                    "backward"
                }
            ),
        };
        parts.push(format!(
            "touched down on {} at {:.1} Hz (t = {:.3} s): {:.0} N peak, {:.1} ms, {} impact(s), {whirl}",
            t.station,
            t.speed_hz,
            t.time_s,
            t.peak_force_n,
            1e3 * t.duration_s,
            t.impacts
        ));
    }
    if s.touchdown {
        let worst = s
            .backup_bearings
            .iter()
            .zip(&s.max_penetration_m)
            .max_by(|a, b| a.1.total_cmp(b.1));
        if let Some((name, p)) = worst {
            let c = sim
                .rotor
                .backups
                .iter()
                .find(|b| &b.name == name)
                .map_or(f64::INFINITY, |b| b.clearance);
            let g = sim.air_gap_m();
            let margin = if g.is_finite() { g - c } else { c };
            parts.push(if *p <= PROTECTION_FRACTION * margin {
                format!(
                    "stayed inside the backup clearance (largest penetration {:.1} µm into {name}: the bearing's elastic deflection, within half the {:.0} µm between its clearance and the AMB air gap)",
                    1e6 * p,
                    1e6 * margin
                )
            } else {
                format!(
                    "went {:.1} µm into {name}, more than half the {:.0} µm between its {:.0} µm clearance and the AMB air gap: the backup bearing no longer keeps the rotor off the pole faces",
                    1e6 * p,
                    1e6 * margin,
                    1e6 * c
                )
            });
        }
    }
    let touched = |name: &str| s.touchdowns.iter().any(|t| t.station == name);
    for load in s.backup_load.iter().filter(|l| touched(&l.bearing)) {
        parts.push(load.words());
    }
}
