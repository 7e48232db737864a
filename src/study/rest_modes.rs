//! The closed-loop modes at rest with PID alone as a table lists them: the design's closed-loop
//! Campbell diagram at its first speed, each x/y pair once (the two axes of an axisymmetric
//! rotor at rest give one frequency twice: equal to 1e-6 relative), up to [`REST_MODES_MAX_HZ`].

use crate::closedloop::analysis::ClosedLoopMode;
use crate::closedloop::Design;

/// The highest closed-loop frequency listed, Hz: the table shows the modes a run-up and the
/// design's responses meet, not the high elastic ones of the spillover table.
pub const REST_MODES_MAX_HZ: f64 = 1000.0;

/// The closed-loop modes at rest with PID alone (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct RestModes {
    /// The speed of the design's first closed-loop Campbell point, Hz.
    pub speed_hz: f64,
    pub modes: Vec<ClosedLoopMode>,
}

impl RestModes {
    /// The modes of `design` at its first closed-loop Campbell speed (None when it has none).
    pub fn of(design: &Design) -> Option<Self> {
        let at_rest = design.analyses.campbell_pid.first()?;
        Some(Self {
            speed_hz: at_rest.speed_hz,
            modes: distinct_pairs(&at_rest.modes),
        })
    }
}

/// `modes` (sorted by frequency) with each frequency within 1e-6 relative of the one kept before
/// it dropped, and those above [`REST_MODES_MAX_HZ`].
pub fn distinct_pairs(modes: &[ClosedLoopMode]) -> Vec<ClosedLoopMode> {
    let mut out: Vec<ClosedLoopMode> = Vec::new();
    let mut last = f64::NAN;
    for m in modes {
        if (m.frequency_hz - last).abs() <= 1e-6 * last.abs() || m.frequency_hz > REST_MODES_MAX_HZ
        {
            continue;
        }
        last = m.frequency_hz;
        out.push(*m);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(f: f64, z: f64) -> ClosedLoopMode {
        ClosedLoopMode {
            frequency_hz: f,
            damping_ratio: z,
        }
    }

    /// An x/y pair is listed once, two modes 1e-5 apart both, and nothing above 1000 Hz.
    #[test]
    fn pairs_are_listed_once() {
        let modes = [
            mode(40.0, 0.3),
            mode(40.0 * (1.0 + 1e-7), 0.3),
            mode(158.8, 0.01),
            mode(158.8 * (1.0 + 1e-5), 0.01),
            mode(1200.0, 0.001),
        ];
        let f: Vec<f64> = distinct_pairs(&modes)
            .iter()
            .map(|m| m.frequency_hz)
            .collect();
        assert_eq!(f, [40.0, 158.8, 158.8 * (1.0 + 1e-5)]);
    }
}
