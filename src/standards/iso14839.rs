//! ISO 14839-3 (vibration of rotating machinery with AMBs, evaluation of stability margin): the
//! peak of the sensitivity `|S(jω)|` measured at the controller input with the loop closed sorts
//! a bearing axis into zone A (`< 3`, 9.5 dB), B (`3 … 4`, 12 dB), C (`4 … 5`, 14 dB) or D
//! (`≥ 5`). The peak is found on a frequency grid and refined by golden-section search between
//! the grid neighbours of the largest sample.

use serde::Serialize;

/// An ISO 14839-3 zone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Zone {
    /// Newly commissioned machines: `|S|max < 3`.
    A,
    /// Unrestricted long-term operation: `3 ≤ |S|max < 4`.
    B,
    /// Restricted operation: `4 ≤ |S|max < 5`.
    C,
    /// Damage likely: `|S|max ≥ 5`.
    D,
}

impl Zone {
    /// Upper limits of zones A, B and C (absolute `|S|`).
    pub const LIMITS: [f64; 3] = [3.0, 4.0, 5.0];

    /// The zone of a sensitivity peak (absolute value; NaN falls in D).
    pub fn of_peak(peak: f64) -> Self {
        match peak {
            p if p < 3.0 => Self::A,
            p if p < 4.0 => Self::B,
            p if p < 5.0 => Self::C,
            _ => Self::D,
        }
    }

    /// The zone's letter.
    pub fn letter(self) -> char {
        match self {
            Self::A => 'A',
            Self::B => 'B',
            Self::C => 'C',
            Self::D => 'D',
        }
    }
}

/// The largest `|S|` and where it is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SensitivityPeak {
    /// `|S|max` (absolute).
    pub peak: f64,
    /// Its frequency, Hz.
    pub frequency_hz: f64,
}

impl SensitivityPeak {
    /// `20 log₁₀ |S|max`.
    pub fn peak_db(&self) -> f64 {
        20.0 * self.peak.log10()
    }

    pub fn zone(&self) -> Zone {
        Zone::of_peak(self.peak)
    }
}

/// The peak of `|S|` given on the grid `hz` (increasing, Hz) as `magnitude`, refined with
/// `eval(f)` = `|S|` at one frequency by golden-section search (on log f, 60 steps: the bracket
/// shrinks by 0.618⁶⁰ ≈ 3e-13). Non-finite samples are skipped; None if none is finite.
pub fn sensitivity_peak<E>(
    hz: &[f64],
    magnitude: &[f64],
    mut eval: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Option<SensitivityPeak>, E> {
    let best = magnitude
        .iter()
        .enumerate()
        .filter(|(_, m)| m.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i);
    let Some(i) = best else {
        return Ok(None);
    };
    let (mut peak, mut at) = (magnitude[i], hz[i]);
    if i == 0 || i + 1 == hz.len() {
        return Ok(Some(SensitivityPeak {
            peak,
            frequency_hz: at,
        }));
    }
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hz[i - 1].ln(), hz[i + 1].ln());
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let mut f1 = eval(x1.exp())?;
    let mut f2 = eval(x2.exp())?;
    for _ in 0..60 {
        // Maximise: keep the side of the larger value (NaN counts as smallest).
        let finite = |f: f64| if f.is_nan() { f64::NEG_INFINITY } else { f };
        if finite(f1) >= finite(f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = eval(x1.exp())?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = eval(x2.exp())?;
        }
    }
    for (f, x) in [(f1, x1), (f2, x2)] {
        if f.is_finite() && f > peak {
            (peak, at) = (f, x.exp());
        }
    }
    Ok(Some(SensitivityPeak {
        peak,
        frequency_hz: at,
    }))
}
