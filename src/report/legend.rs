//! Legends of the plots: plotters' own inside the axes (in the corner that hides the fewest
//! data points), or one drawn below the axes; one sample per series style for both.

use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::element::{DashedPathElement, IntoDynElement};
use plotters::prelude::*;

use super::clip::{clip_polyline, Bounds};
use super::figure::{Series, Style};
use super::plot::Drawn;

/// Does any of the series show inside the axes (a point inside, or a line piece crossing them)?
pub(super) fn shown(s: &Series, pieces: &[Vec<(f64, f64)>], b: &Bounds) -> bool {
    pieces.iter().flatten().any(|&q| b.contains(q))
        || (!s.style.is_marks() && pieces.iter().any(|r| !clip_polyline(r, b).is_empty()))
}

/// Where a legend sample goes: plotters' own legend inside the axes, or a point of the panel's
/// drawing area (the legend below the axes).
pub(super) trait LegendSink<'a, DB: DrawingBackend + 'a> {
    fn take<E, F>(self, sample: F) -> Drawn
    where
        E: IntoDynElement<'a, DB, (i32, i32)> + 'a,
        F: Fn((i32, i32)) -> E + 'a;
}

impl<'a, DB: DrawingBackend + 'a> LegendSink<'a, DB> for &mut SeriesAnno<'a, DB> {
    fn take<E, F>(self, sample: F) -> Drawn
    where
        E: IntoDynElement<'a, DB, (i32, i32)> + 'a,
        F: Fn((i32, i32)) -> E + 'a,
    {
        self.legend(sample);
        Ok(())
    }
}

/// A legend sample drawn at a pixel of a drawing area.
pub(super) struct At<'b, DB: DrawingBackend>(pub &'b DrawingArea<DB, Shift>, pub (i32, i32));

impl<'a, 'b, DB> LegendSink<'a, DB> for At<'b, DB>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
{
    fn take<E, F>(self, sample: F) -> Drawn
    where
        E: IntoDynElement<'a, DB, (i32, i32)> + 'a,
        F: Fn((i32, i32)) -> E + 'a,
    {
        self.0.draw(&sample(self.1).into_dyn())?;
        Ok(())
    }
}

/// The legend sample for a series of the given style: a `len` px line, dashed line, dot,
/// square, cross, or line with a dot.
pub(super) fn set_legend<'a, DB: DrawingBackend + 'a>(
    sink: impl LegendSink<'a, DB>,
    style: Style,
    line: ShapeStyle,
    radius: u32,
    len: i32,
) -> Drawn {
    let dot = line.color.filled();
    let r = radius as i32 + 1;
    let thin = line.color.stroke_width(2);
    match style {
        Style::Line => sink.take(move |(x, y)| PathElement::new(vec![(x, y), (x + len, y)], line)),
        Style::Dashed => sink.take(move |(x, y)| {
            let dash = (len / 4).max(2) as u32;
            DashedPathElement::new(vec![(x, y), (x + len, y)], dash, dash / 2 + 1, line)
        }),
        Style::Points => sink.take(move |(x, y)| Circle::new((x + len / 2, y), radius, dot)),
        Style::Squares => sink.take(move |(x, y)| {
            let c = (x + len / 2, y);
            Rectangle::new([(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)], thin)
        }),
        Style::Crosses => sink.take(move |(x, y)| {
            EmptyElement::at((x + len / 2, y))
                + PathElement::new(vec![(-r, -r), (r, r)], thin)
                + PathElement::new(vec![(-r, r), (r, -r)], thin)
        }),
        Style::LinePoints => sink.take(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (len, 0)], line)
                + Circle::new((len / 2, 0), radius, dot)
        }),
    }
}

/// The corner whose 40 % × 40 % region of the axes box holds the fewest data points (upper
/// right wins ties), so that the legend hides as little data as possible.
pub(super) fn legend_corner(
    points: impl Iterator<Item = (f64, f64)>,
    b: &Bounds,
) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    // Is the axis fraction `f` in the high (or low) 40 % band?
    let in_band = |f: f64, high: bool| {
        if high {
            (0.6..=1.0).contains(&f)
        } else {
            (0.0..=0.4).contains(&f)
        }
    };
    let mut counts = [0usize; 4];
    for (x, y) in points {
        let fx = (x - b.x.0) / (b.x.1 - b.x.0);
        let fy = (y - b.y.0) / (b.y.1 - b.y.0);
        for (count, &(_, right, top)) in counts.iter_mut().zip(&corners) {
            *count += usize::from(in_band(fx, right) && in_band(fy, top));
        }
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    corners[best].0.clone()
}
