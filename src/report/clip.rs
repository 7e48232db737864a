//! Turning raw series data into drawable geometry: points that cannot be shown (NaN, ±inf,
//! non-positive on a log axis) split a line into pieces, and pieces are clipped to the axes
//! box so that nothing is drawn outside it and no huge coordinate reaches the backend.

use super::axis::to_plot;
use super::figure::Scale;

/// The visible rectangle in plot coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bounds {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Bounds {
    pub(crate) fn contains(&self, (x, y): (f64, f64)) -> bool {
        (self.x.0..=self.x.1).contains(&x) && (self.y.0..=self.y.1).contains(&y)
    }
}

/// Maximal runs of consecutive showable points, in plot coordinates.
pub(crate) fn runs(x: &[f64], y: &[f64], scales: (Scale, Scale)) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        match (to_plot(scales.0, xi), to_plot(scales.1, yi)) {
            (Some(px), Some(py)) => current.push((px, py)),
            _ if !current.is_empty() => out.push(std::mem::take(&mut current)),
            _ => {}
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// The polylines of `run` that lie inside `bounds` (a run that leaves the box and comes back
/// becomes several polylines). Single points give nothing: they are not a line.
pub(crate) fn clip_polyline(run: &[(f64, f64)], bounds: &Bounds) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for pair in run.windows(2) {
        match clip_segment(pair[0], pair[1], bounds) {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    flush(&mut current, &mut out);
                    current.push(a);
                }
                current.push(b);
            }
            None => flush(&mut current, &mut out),
        }
    }
    flush(&mut current, &mut out);
    out
}

/// `piece` without the points that land on the same pixel as the point kept before them
/// (`pixel` maps a point to its pixel); the first and last points are kept. Lossless at the
/// drawing's resolution: a history sampled far finer than the figure's pixels draws the same
/// line from a fraction of its points, so the SVG stays small.
pub(crate) fn thin<P: PartialEq>(
    piece: Vec<(f64, f64)>,
    pixel: impl Fn((f64, f64)) -> P,
) -> Vec<(f64, f64)> {
    let n = piece.len();
    let mut out = Vec::with_capacity(n.min(4096));
    let mut last: Option<P> = None;
    for (k, q) in piece.into_iter().enumerate() {
        let p = pixel(q);
        if k + 1 == n || last.as_ref() != Some(&p) {
            out.push(q);
            last = Some(p);
        }
    }
    out
}

fn flush(current: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>) {
    if current.len() >= 2 {
        out.push(std::mem::take(current));
    } else {
        current.clear();
    }
}

/// Liang–Barsky clipping of the segment `p`–`q`; an end point inside the box is returned
/// unchanged (bit for bit), so consecutive clipped segments join up.
fn clip_segment(p: (f64, f64), q: (f64, f64), b: &Bounds) -> Option<((f64, f64), (f64, f64))> {
    let d = (q.0 - p.0, q.1 - p.1);
    if !(d.0.is_finite() && d.1.is_finite()) {
        return None; // only for coordinates near ±f64::MAX
    }
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (denominator, numerator) in [
        (-d.0, p.0 - b.x.0),
        (d.0, b.x.1 - p.0),
        (-d.1, p.1 - b.y.0),
        (d.1, b.y.1 - p.1),
    ] {
        if denominator == 0.0 {
            if numerator < 0.0 {
                return None;
            }
        } else {
            let t = numerator / denominator;
            if denominator < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * d.0, p.1 + t * d.1)
        }
    };
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: Bounds = Bounds {
        x: (0.0, 1.0),
        y: (0.0, 1.0),
    };

    #[test]
    fn nan_inf_and_log_invalid_points_split_runs() {
        let x = [1.0, 2.0, f64::NAN, 4.0, 5.0, 6.0, 7.0];
        let y = [1.0, 2.0, 3.0, f64::INFINITY, 5.0, 0.0, 7.0];
        assert_eq!(runs(&x, &y, (Scale::Linear, Scale::Linear)).len(), 2);
        let r = runs(&x, &y, (Scale::Log, Scale::Log));
        assert_eq!(r.len(), 3);
        assert_eq!(r[2], vec![(7f64.log10(), 7f64.log10())]);
        assert!(runs(&[], &[], (Scale::Linear, Scale::Log)).is_empty());
    }

    #[test]
    fn polyline_is_cut_where_it_leaves_the_box() {
        let run = [(0.1, 0.5), (0.5, 0.5), (0.5, 2.0), (0.9, 0.5), (0.9, 0.6)];
        let pieces = clip_polyline(&run, &UNIT);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.1, 0.5), (0.5, 0.5), (0.5, 1.0)]);
        assert_eq!(pieces[1].last(), Some(&(0.9, 0.6)));
        assert!(pieces.iter().flatten().all(|&p| UNIT.contains(p)));
    }

    #[test]
    fn thinning_drops_only_points_on_the_pixel_already_drawn() {
        let to_px = |(x, y): (f64, f64)| ((10.0 * x).round() as i32, (10.0 * y).round() as i32);
        let piece = vec![
            (0.0, 0.0),
            (0.01, 0.0),
            (0.02, 0.0),
            (0.5, 0.5),
            (0.51, 0.5),
        ];
        assert_eq!(
            thin(piece, to_px),
            vec![(0.0, 0.0), (0.5, 0.5), (0.51, 0.5)]
        );
    }

    #[test]
    fn segment_crossing_the_box_is_clipped_on_both_sides() {
        let pieces = clip_polyline(&[(-1.0, 0.5), (2.0, 0.5)], &UNIT);
        assert_eq!(pieces, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
        assert!(clip_polyline(&[(-1.0, 2.0), (2.0, 2.0)], &UNIT).is_empty());
        assert!(clip_polyline(&[(0.5, 0.5)], &UNIT).is_empty());
    }
}
