//! Readings of one branch of the Campbell diagram ([`Branch`]): its end frequencies and its
//! least damping over the speeds.

use super::Branch;

impl Branch {
    /// The first and last finite frequency of the branch, Hz (NaN where it has none).
    pub fn end_frequencies(&self) -> (f64, f64) {
        let v = &self.frequency_hz;
        let first = v.iter().copied().find(|v| v.is_finite());
        let last = v.iter().rev().copied().find(|v| v.is_finite());
        (first.unwrap_or(f64::NAN), last.unwrap_or(f64::NAN))
    }

    /// The smallest finite damping ratio `min_s ζ(s)` over the speeds (None where the branch
    /// has no finite value).
    pub fn smallest_damping(&self) -> Option<f64> {
        let zeta = self
            .damping_ratio
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::INFINITY, f64::min);
        zeta.is_finite().then_some(zeta)
    }

    /// True when the branch's damping ratio is negative at some speed (the mode grows there).
    pub fn is_unstable(&self) -> bool {
        self.damping_ratio.iter().any(|v| *v < 0.0)
    }
}
