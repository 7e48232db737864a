//! Axis arithmetic for the renderer: plot coordinates, automatic ranges, tick positions and
//! tick labels.
//!
//! Everything is computed in *plot coordinates*: the value itself on a linear axis, `log10` of
//! it on a log axis. The chart is then always linear in plot coordinates, so NaN handling,
//! clipping and tick placement are the same code for both scales.

use std::ops::Range;

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};

use super::figure::Scale;
use super::number::format_significant;

/// Plot coordinate of `v`, or `None` if it cannot be shown (non-finite, or ≤ 0 on a log axis).
pub(crate) fn to_plot(scale: Scale, v: f64) -> Option<f64> {
    match scale {
        _ if !v.is_finite() => None,
        Scale::Linear => Some(v),
        Scale::Log if v > 0.0 => Some(v.log10()),
        Scale::Log => None,
    }
}

/// Plot-coordinate range of an axis: the fixed range if given (validated), otherwise the span
/// of `data` (already in plot coordinates) padded by `pad` of its width on each side. An empty
/// `data` gives a unit default; a zero-width span is widened.
pub(crate) fn plot_range(
    scale: Scale,
    fixed: Option<(f64, f64)>,
    data: impl Iterator<Item = f64>,
    pad: f64,
) -> Result<(f64, f64), String> {
    if let Some((a, b)) = fixed {
        return match (to_plot(scale, a), to_plot(scale, b)) {
            (Some(lo), Some(hi)) if lo < hi => Ok((lo, hi)),
            _ => Err(format!(
                "range ({a}, {b}) must be finite, increasing{}",
                if scale == Scale::Log {
                    " and positive on a log axis"
                } else {
                    ""
                }
            )),
        };
    }
    let (lo, hi) = data.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        // No data: 0..1 on a linear axis, 1..10 on a log one.
        return Ok((0.0, 1.0));
    }
    // Keep the padded span finite even for data near ±f64::MAX.
    let limit = f64::MAX / 4.0;
    let (lo, hi) = (lo.clamp(-limit, limit), hi.clamp(-limit, limit));
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
        let half = match scale {
            Scale::Log => 0.5,
            Scale::Linear if lo != 0.0 => 0.1 * lo.abs(),
            Scale::Linear => 1.0,
        };
        return Ok((lo - half, hi + half));
    }
    let margin = pad * (hi - lo);
    Ok((lo - margin, hi + margin))
}

/// Tick marks of one axis in plot coordinates: labelled major ticks (with grid lines) and
/// unlabelled minor grid lines.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ticks {
    pub major: Vec<(f64, String)>,
    pub minor: Vec<f64>,
}

impl Ticks {
    /// Ticks for the plot range `(lo, hi)` with about `target` labelled ticks (at least 2).
    pub(crate) fn new(scale: Scale, (lo, hi): (f64, f64), target: usize) -> Self {
        let target = target.max(2);
        match scale {
            Scale::Linear => linear_ticks(lo, hi, target),
            Scale::Log => log_ticks(lo, hi, target),
        }
    }

    /// Label of the major tick nearest to `v` (plotters asks only for the ticks we gave it).
    pub(crate) fn label(&self, v: f64) -> String {
        self.major
            .iter()
            .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
            .map(|(_, s)| s.clone())
            .unwrap_or_default()
    }
}

/// A plotters coordinate, linear in plot coordinates, that draws exactly our ticks (major
/// ticks get grid lines and labels, minor ones light grid lines).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AxisSpec {
    pub range: (f64, f64),
    pub ticks: Ticks,
}

impl Ranged for AxisSpec {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.range.0) / (self.range.1 - self.range.0);
        // `as` saturates, so even an unclipped huge value cannot overflow.
        limit.0 + (f64::from(limit.1 - limit.0) * t).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.ticks.minor.clone()
        } else {
            self.ticks.major.iter().map(|t| t.0).collect()
        }
    }

    fn range(&self) -> Range<f64> {
        self.range.0..self.range.1
    }
}

impl ValueFormatter<f64> for AxisSpec {
    fn format_ext(&self, v: &f64) -> String {
        self.ticks.label(*v)
    }
}

/// The smallest "nice" step (1, 2 or 5 × 10^k) that gives at most 1.5 × `target` intervals
/// over `span`, and the number of minor divisions per step.
fn nice_step(span: f64, target: usize) -> (f64, usize) {
    let max_intervals = 1.5 * target as f64;
    let mag = 10f64.powf((span / max_intervals).log10().floor());
    [(1.0, 5), (2.0, 4), (5.0, 5), (10.0, 5), (20.0, 4)]
        .into_iter()
        .map(|(m, minor)| (m * mag, minor))
        .find(|&(step, _)| span / step <= max_intervals * (1.0 + 1e-9))
        .unwrap_or((20.0 * mag, 4))
}

/// Multiples of `step` inside `[lo, hi]`, computed as `k · step` so they do not drift.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last.min(first + 1000))
        .map(|k| k as f64 * step)
        .collect()
}

/// The next finer nice step below `step` (`1 → 0.5`, `2 → 1`, `5 → 2` × 10^k) and its minor
/// divisions.
fn finer(step: f64) -> (f64, usize) {
    let mag = 10f64.powf(step.log10().floor());
    match (step / mag).round() as i64 {
        1 => (0.5 * mag, 5),
        2 => (mag, 5),
        _ => (2.0 * mag, 4),
    }
}

/// Linear ticks over `[lo, hi]`: the nice step for about `target` of them ([`nice_step`]),
/// made finer until at least two multiples of it fall inside (a span a little wider than one
/// coarse step may hold only one, e.g. `[-0.3, 0.4]` with step 0.5: a lone "0" tells no scale).
fn linear_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    let (mut step, mut minor_div) = nice_step(hi - lo, target);
    while multiples(lo, hi, step).len() < 2 && step > 0.0 && (hi - lo) / step < 1e3 {
        (step, minor_div) = finer(step);
    }
    let major: Vec<f64> = multiples(lo, hi, step);
    let minor = multiples(lo, hi, step / minor_div as f64)
        .into_iter()
        .filter(|m| major.iter().all(|t| (t - m).abs() > 1e-6 * step))
        .collect();
    let max_abs = lo.abs().max(hi.abs());
    let step_exp = step.log10().floor();
    // Digits needed to tell neighbouring ticks apart, after the point or in the mantissa.
    let scientific = !(1e-3..1e6).contains(&max_abs);
    let digits = if scientific {
        max_abs.log10().floor() - step_exp
    } else {
        -step_exp
    }
    .max(0.0) as usize;
    let format = |v: f64| {
        if v.abs() < 1e-9 * step {
            "0".to_string()
        } else if scientific {
            format!("{v:.digits$e}")
        } else {
            format!("{v:.digits$}")
        }
    };
    Ticks {
        major: major.into_iter().map(|v| (v, format(v))).collect(),
        minor,
    }
}

fn log_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    let decades: Vec<i32> = ((lo - 1e-9).ceil() as i32..=(hi + 1e-9).floor() as i32).collect();
    let inside = |v: &f64| *v >= lo - 1e-9 && *v <= hi + 1e-9;
    let sub_decade = |mantissas: &[f64]| -> Vec<f64> {
        (lo.floor() as i32..=hi.ceil() as i32)
            .flat_map(|k| mantissas.iter().map(move |m| (m * 10f64.powi(k)).log10()))
            .filter(inside)
            .collect()
    };
    if decades.len() >= 2 {
        // Label every n-th decade, n = 1, 2, 3, …, giving at most 1.5 × `target` labels.
        let max_labels = (1.5 * target as f64) as usize;
        let every = decades.len().div_ceil(max_labels.max(2)) as i32;
        let (major, skipped): (Vec<i32>, Vec<i32>) =
            decades.iter().partition(|&&k| k.rem_euclid(every) == 0);
        let minor = if every == 1 {
            sub_decade(&[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
        } else {
            skipped.into_iter().map(f64::from).collect()
        };
        return Ticks {
            major: major
                .into_iter()
                .map(|k| (f64::from(k), decade_label(k)))
                .collect(),
            minor,
        };
    }
    let one_two_five = sub_decade(&[1.0, 2.0, 5.0]);
    if one_two_five.len() >= 2 {
        return Ticks {
            major: one_two_five
                .iter()
                .map(|&v| (v, format_significant(10f64.powf(v), 3)))
                .collect(),
            minor: sub_decade(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
                .into_iter()
                .filter(|v| !one_two_five.contains(v))
                .collect(),
        };
    }
    // Less than about half a decade: linear ticks in value space.
    let linear = linear_ticks(10f64.powf(lo), 10f64.powf(hi), target);
    Ticks {
        major: linear
            .major
            .into_iter()
            .filter(|(v, _)| *v > 0.0)
            .map(|(v, s)| (v.log10(), s))
            .collect(),
        minor: Vec::new(),
    }
}

/// `10^k` as a label: plain digits from 0.001 to 10000, `10⁵`-style beyond.
fn decade_label(k: i32) -> String {
    if (-3..=4).contains(&k) {
        return format!("{:.*}", (-k).max(0) as usize, 10f64.powi(k));
    }
    const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let exponent: String = k
        .to_string()
        .chars()
        .map(|c| match c.to_digit(10) {
            Some(d) => SUPERSCRIPT[d as usize],
            None => '⁻',
        })
        .collect();
    format!("10{exponent}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axis_skips_non_positive_and_non_finite() {
        assert_eq!(to_plot(Scale::Log, 100.0), Some(2.0));
        assert_eq!(to_plot(Scale::Log, 0.0), None);
        assert_eq!(to_plot(Scale::Log, -1.0), None);
        assert_eq!(to_plot(Scale::Linear, f64::NAN), None);
        assert_eq!(to_plot(Scale::Linear, -1.0), Some(-1.0));
    }

    #[test]
    fn auto_range_is_padded_and_degenerate_range_widened() {
        let r = plot_range(Scale::Linear, None, [0.0, 10.0].into_iter(), 0.05).unwrap();
        assert_eq!(r, (-0.5, 10.5));
        let r = plot_range(Scale::Linear, None, [3.0, 3.0].into_iter(), 0.05).unwrap();
        assert!(r.0 < 3.0 && r.1 > 3.0, "{r:?}");
        let r = plot_range(Scale::Linear, None, [0.0].into_iter(), 0.05).unwrap();
        assert_eq!(r, (-1.0, 1.0));
        let r = plot_range(Scale::Linear, None, [-1e308, f64::MAX].into_iter(), 0.05).unwrap();
        assert!((r.1 - r.0).is_finite(), "{r:?}");
        assert_eq!(
            plot_range(Scale::Log, None, std::iter::empty(), 0.05),
            Ok((0.0, 1.0))
        );
    }

    #[test]
    fn fixed_range_is_validated() {
        assert_eq!(
            plot_range(Scale::Log, Some((1.0, 1000.0)), std::iter::empty(), 0.05),
            Ok((0.0, 3.0))
        );
        assert!(plot_range(Scale::Log, Some((0.0, 10.0)), std::iter::empty(), 0.0).is_err());
        assert!(plot_range(Scale::Linear, Some((2.0, 1.0)), std::iter::empty(), 0.0).is_err());
        assert!(plot_range(
            Scale::Linear,
            Some((0.0, f64::NAN)),
            std::iter::empty(),
            0.0
        )
        .is_err());
    }

    fn labels(t: &Ticks) -> Vec<&str> {
        t.major.iter().map(|(_, s)| s.as_str()).collect()
    }

    #[test]
    fn linear_ticks_are_round_numbers() {
        let t = Ticks::new(Scale::Linear, (-0.3, 10.4), 5);
        assert_eq!(labels(&t), ["0", "2", "4", "6", "8", "10"]);
        assert!(t.minor.contains(&1.0) && !t.minor.contains(&2.0));
        let t = Ticks::new(Scale::Linear, (0.0, 0.011), 4);
        assert_eq!(
            labels(&t),
            ["0", "0.002", "0.004", "0.006", "0.008", "0.010"]
        );
        let t = Ticks::new(Scale::Linear, (-200.0, 20.0), 4);
        assert_eq!(labels(&t), ["-200", "-150", "-100", "-50", "0"]);
        let t = Ticks::new(Scale::Linear, (2.7, 3.3), 2);
        assert_eq!(labels(&t), ["2.8", "3.0", "3.2"]);
        let t = Ticks::new(Scale::Linear, (0.0, 3e7), 2);
        assert_eq!(labels(&t), ["0", "1e7", "2e7", "3e7"]);
    }

    /// A span a little wider than one coarse step held a lone "0" tick (step 0.5 over
    /// [-0.3, 0.4]); the step is refined until two ticks at least are inside, whatever the range.
    #[test]
    fn linear_ticks_are_never_fewer_than_two() {
        let t = Ticks::new(Scale::Linear, (-0.3, 0.4), 2);
        assert_eq!(labels(&t), ["-0.2", "0", "0.2", "0.4"]);
        for k in -12..12 {
            for (a, b) in [
                (-0.3, 0.4),
                (0.12, 0.26),
                (-1.0, 0.45),
                (0.9, 2.3),
                (-0.05, 0.1),
            ] {
                for target in 2..8 {
                    let m = 10f64.powi(k);
                    let t = Ticks::new(Scale::Linear, (a * m, b * m), target);
                    assert!(
                        t.major.len() >= 2,
                        "{:?} target {target}: {t:?}",
                        (a * m, b * m)
                    );
                    let l = labels(&t);
                    assert!(l.windows(2).all(|w| w[0] != w[1]), "{l:?}");
                }
            }
        }
    }

    /// A range of zero width is widened symmetrically about its value: ±10 % of it, ±1 at 0.
    #[test]
    fn a_zero_width_range_gets_a_symmetric_span() {
        for v in [0.0, 2.5e-7, -3.0, 1e5] {
            let (lo, hi) = plot_range(Scale::Linear, None, [v, v, v].into_iter(), 0.05).unwrap();
            assert!(lo < v && v < hi, "{v}: {lo} {hi}");
            assert!(
                (v - lo - (hi - v)).abs() <= 1e-12 * (hi - lo),
                "{v}: {lo} {hi}"
            );
            let t = Ticks::new(Scale::Linear, (lo, hi), 2);
            assert!(t.major.len() >= 2, "{v}: {t:?}");
        }
    }

    #[test]
    fn log_ticks_at_decades_or_finer_for_narrow_ranges() {
        let t = Ticks::new(Scale::Log, (-0.1, 3.2), 8);
        assert_eq!(labels(&t), ["1", "10", "100", "1000"]);
        // 2..9 × 10^k for k = 0, 1, 2, plus 0.8 and 0.9 above 10^-0.1 (2000 is above 10^3.2).
        assert_eq!(t.minor.len(), 8 * 3 + 2);
        let t = Ticks::new(Scale::Log, (-9.0, -5.0), 8);
        assert_eq!(labels(&t), ["10⁻⁹", "10⁻⁸", "10⁻⁷", "10⁻⁶", "10⁻⁵"]);
        let t = Ticks::new(Scale::Log, (0.0, 12.0), 4);
        assert_eq!(labels(&t), ["1", "1000", "10⁶", "10⁹", "10¹²"]);
        let t = Ticks::new(Scale::Log, (0.1, 0.9), 5);
        assert_eq!(labels(&t), ["2", "5"]);
        let t = Ticks::new(Scale::Log, (2.0, 2.1), 4);
        assert!(t.major.len() >= 2, "{t:?}");
        assert!(t.major.iter().all(|(v, _)| (2.0..=2.1).contains(v)));
    }
}
