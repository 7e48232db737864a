//! Readings of one closed-loop point ([`SpeedPoint`]) that the Campbell figures plot: its least
//! damped mode and its (speed, frequency) pairs.

use super::SpeedPoint;

impl SpeedPoint {
    /// The smallest damping ratio `min_k ζ_k` of the oscillating modes at this speed (+∞ when
    /// there is none).
    pub fn smallest_damping(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| m.damping_ratio)
            .fold(f64::INFINITY, f64::min)
    }

    /// Every `(speed, mode frequency)` pair at this speed, Hz.
    pub fn frequencies(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.modes.iter().map(|m| (self.speed_hz, m.frequency_hz))
    }
}
