//! The current figures of a run: its peak per axis and where it needed more than the bias,
//! while the rotor was inside the AMB air gap.
//!
//! The AMB's force law ([`super::magnet`]: the pull of each magnet on its gap `g0 ∓ x`) describes
//! the machine only for `|x| < g0`. Once an AMB station's radial displacement reaches its air gap
//! ([`super::NonlinearRotor::outside_air_gap`]) the rotor is at the pole faces; the model keeps each gap at least `g0 / 1000` so that the run can
//! go on, but what the controller commands after that is not a current the machine would carry.
//! A run that leaves the gap therefore reports its current figures over the recorded samples
//! before it left ([`super::verdict::Summary::max_current_a`], [`BeyondBias`]).

use super::engine::{History, RunResult};
use super::scenario::Simulation;
use super::verdict::BeyondBias;

/// The largest |current command| of axis `axis` over the first `n` recorded samples, A.
pub fn peak_current(h: &History, axis: usize, n: usize, offset_a: f64) -> f64 {
    h.current_a.get(axis).map_or(0.0, |c| {
        c.iter()
            .take(n)
            .map(|i| (i - offset_a).abs())
            .fold(0.0, f64::max)
    })
}

/// Per AMB, where its control current beyond the static one exceeded the bias (either axis)
/// and its peak over the recorded samples; for a run that left the gap (`left`: the samples
/// recorded before, the speed it left at) only while the rotor was inside it (module doc).
pub(super) fn beyond_bias(
    sim: &Simulation,
    r: &RunResult,
    left: Option<(usize, Option<f64>)>,
) -> Vec<BeyondBias> {
    let h = &r.history;
    let (n, top_hz) = left.map_or((h.len(), f64::INFINITY), |(n, f)| {
        (n, f.unwrap_or(f64::INFINITY))
    });
    let peak = |k: usize| {
        let i_s = sim.static_current_a.get(k).copied().unwrap_or(0.0);
        peak_current(h, k, n, i_s)
    };
    sim.ambs
        .iter()
        .enumerate()
        .filter_map(|(a, name)| {
            let axes = [2 * a, 2 * a + 1].map(|k| {
                let range = r.beyond_bias_hz.get(k).copied().flatten();
                range
                    .filter(|r| r.0 < top_hz)
                    .map(|r| (r.0, r.1.min(top_hz)))
            });
            let (lo, hi) = axes
                .iter()
                .flatten()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                    (lo.min(r.0), hi.max(r.1))
                });
            let bias = sim.rotor.actuators.get(2 * a).and_then(|x| x.circuit);
            (lo <= hi).then(|| BeyondBias {
                amb: name.clone(),
                from_hz: lo,
                to_hz: hi,
                peak_a: peak(2 * a).max(peak(2 * a + 1)),
                bias_a: bias.map_or(f64::NAN, |c| c.1),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotor that reaches the gap at the fourth recorded sample, its current growing a
    /// hundredfold after: the peak over the three samples before is the one before.
    #[test]
    fn currents_after_the_rotor_left_the_gap_are_not_counted() {
        let h = History {
            time_s: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            speed_hz: vec![0.0; 5],
            sensor_m: vec![vec![0.0; 5], vec![0.0; 5]],
            current_a: vec![vec![0.1, -0.3, 0.2, 30.0, 50.0]],
            contact_n: Vec::new(),
            backup_m: Vec::new(),
        };
        assert_eq!(peak_current(&h, 0, 3, 0.0), 0.3);
        assert_eq!(peak_current(&h, 0, 5, 0.0), 50.0);
        assert_eq!(peak_current(&h, 0, 3, 0.2), 0.5);
    }
}
