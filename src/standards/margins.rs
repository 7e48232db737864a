//! Gain and phase margins of a SISO loop transfer `L(jω)` (negative feedback, the closed loop
//! `1/(1 + L)`), sampled on a frequency grid and refined at every crossing:
//!
//! ```text
//! gain crossover ω_g:  |L(jω_g)| = 1,            phase margin  PM = 180° + ∠L(jω_g)  in (−180°, 180°]
//! phase crossover ω_p: ∠L(jω_p) = −180° (Im L = 0, Re L < 0),  gain margin  GM = −20 log₁₀ |L(jω_p)| dB
//! ```
//!
//! A positive GM is how far the gain may rise, a negative one how far it may fall (an AMB plant
//! is open-loop unstable: its loop has a lower gain margin too). Of several crossings the
//! reported margin is the one of smallest magnitude, the first on a tie. Crossings are
//! bracketed by sign changes of `ln|L|` (gain) and of `Im L` with `Re L < 0` (phase) between
//! grid neighbours and refined by bisection on log f (60 halvings: the bracket shrinks to
//! 1e-18 of a grid step), so a crossing between grid points is found if the grid resolves it.

use faer::c64;
use serde::Serialize;

/// The margins of one loop; `None` when the loop never crosses on the grid.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StabilityMargins {
    /// dB (signed, see the module doc).
    pub gain_margin_db: Option<f64>,
    /// Phase crossover frequency of that gain margin, Hz.
    pub gain_margin_hz: Option<f64>,
    /// Degrees.
    pub phase_margin_deg: Option<f64>,
    /// Gain crossover frequency of that phase margin, Hz.
    pub phase_margin_hz: Option<f64>,
    /// Every gain crossover `(Hz, PM deg)`.
    pub gain_crossovers: Vec<(f64, f64)>,
    /// Every phase crossover `(Hz, GM dB)`.
    pub phase_crossovers: Vec<(f64, f64)>,
}

fn wrap_deg(x: f64) -> f64 {
    let y = (x + 180.0).rem_euclid(360.0) - 180.0;
    if y == -180.0 {
        180.0
    } else {
        y
    }
}

/// Bisection on log f of a sign change of `g` between `lo` and `hi` Hz.
fn bisect<E>(
    mut lo: f64,
    mut hi: f64,
    g_lo: f64,
    mut g: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, E> {
    let positive = g_lo > 0.0;
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        let v = g(mid)?;
        if (v > 0.0) == positive {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((lo * hi).sqrt())
}

/// The margins of `L` given on the increasing grid `hz` (Hz) as `values`; `eval(f)` evaluates
/// `L` at one frequency for the refinement. Grid points where `L` is not finite break brackets.
pub fn stability_margins<E>(
    hz: &[f64],
    values: &[c64],
    mut eval: impl FnMut(f64) -> Result<c64, E>,
) -> Result<StabilityMargins, E> {
    let mut out = StabilityMargins::default();
    for i in 1..hz.len().min(values.len()) {
        let (l0, l1) = (values[i - 1], values[i]);
        if !(l0.is_finite() && l1.is_finite()) {
            continue;
        }
        let (g0, g1) = (l0.norm().ln(), l1.norm().ln());
        if g0 == 0.0 || (g0 > 0.0) != (g1 > 0.0) {
            let f = if g0 == 0.0 {
                hz[i - 1]
            } else {
                bisect(hz[i - 1], hz[i], g0, |f| eval(f).map(|l| l.norm().ln()))?
            };
            let l = eval(f)?;
            out.gain_crossovers
                .push((f, wrap_deg(180.0 + l.arg().to_degrees())));
        }
        let crosses = l0.im == 0.0 || (l0.im > 0.0) != (l1.im > 0.0);
        if crosses && (l0.re < 0.0 || l1.re < 0.0) {
            let f = if l0.im == 0.0 {
                hz[i - 1]
            } else {
                bisect(hz[i - 1], hz[i], l0.im, |f| eval(f).map(|l| l.im))?
            };
            let l = eval(f)?;
            if l.re < 0.0 {
                out.phase_crossovers.push((f, -20.0 * l.norm().log10()));
            }
        }
    }
    let smallest = |v: &[(f64, f64)]| {
        v.iter()
            .copied()
            .reduce(|a, b| if b.1.abs() < a.1.abs() { b } else { a })
    };
    if let Some((f, pm)) = smallest(&out.gain_crossovers) {
        out.phase_margin_deg = Some(pm);
        out.phase_margin_hz = Some(f);
    }
    if let Some((f, gm)) = smallest(&out.phase_crossovers) {
        out.gain_margin_db = Some(gm);
        out.gain_margin_hz = Some(f);
    }
    Ok(out)
}
