//! Drawing one panel of a figure on its cell of the grid: the axes and grid, the labelled
//! reference lines, the series (lines, dashes, marks), the labelled markers, a note when no
//! data shows, and the legend (inside the axes in the emptiest corner, or below them).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{color, Drawn, Prepared, Sizes, FAMILY};
use crate::report::aspect::narrowing;
use crate::report::axis::{to_plot, AxisSpec};
use crate::report::clip::{clip_polyline, thin, Bounds};
use crate::report::figure::{Scale, Series, Style};
use crate::report::labels::{place_label, PixelBox};
use crate::report::legend::{legend_corner, set_legend, shown, At};

/// The chart of a panel: its axes in plot coordinates.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<AxisSpec, AxisSpec>>;

/// Where a panel draws: its area, sizes, data bounds, plotting box (pixels) and legend layout.
struct Cell<'a, 'p, DB: DrawingBackend> {
    area: &'a DrawingArea<DB, Shift>,
    p: &'p Prepared<'p>,
    sz: &'p Sizes,
    b: Bounds,
    margin_right: i32,
    /// The legend goes below the axes (in two columns of `row_h` px rows, `band` px high).
    below: bool,
    band: i32,
    row_h: i32,
    plot_box: PixelBox,
    gray: RGBColor,
    annotation: FontDesc<'static>,
}

/// Draws panel `p` on `area`: a y-label column `y_area` px wide, `margin_right` px to the right.
pub(super) fn draw_panel<'a, DB>(
    area: &'a DrawingArea<DB, Shift>,
    p: &Prepared,
    sz: &Sizes,
    y_area: i32,
    margin_right: i32,
) -> Drawn
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
{
    let panel = p.panel;
    let b = Bounds {
        x: p.x.range,
        y: p.y.range,
    };
    // With labelled reference lines along its top edge, a legend inside the axes would hide
    // them (or the data): it goes below the axes instead, in two columns (as one asked for).
    let below =
        panel.legend && (panel.legend_below || panel.vlines.iter().any(|v| !v.1.is_empty()));
    let named = panel
        .series
        .iter()
        .zip(&p.runs)
        .filter(|(s, pieces)| !s.name.is_empty() && shown(s, pieces, &b))
        .count();
    let row_h = (1.5 * sz.legend) as i32;
    let band = if below && named > 0 {
        named.div_ceil(2) as i32 * row_h + sz.margin
    } else {
        0
    };
    let mut chart = chart(area, p, sz, (y_area, margin_right), band)?;
    let (plot_x, plot_y) = chart.plotting_area().get_pixel_range();
    let cell = Cell {
        area,
        p,
        sz,
        b,
        margin_right,
        below,
        band,
        row_h,
        plot_box: (plot_x.start, plot_y.start, plot_x.end, plot_y.end),
        gray: RGBColor(0x55, 0x55, 0x55),
        annotation: (FAMILY, sz.legend).into_font(),
    };
    // Pixel boxes of the annotations drawn so far, for placing marker labels.
    let mut taken = cell.vlines(&mut chart)?;
    let mut legend_entries = 0;
    for (i, (s, pieces)) in panel.series.iter().zip(&p.runs).enumerate() {
        cell.series(&mut chart, (i, s, pieces), &mut legend_entries)?;
    }
    cell.markers(&mut chart, &mut taken)?;
    if !p.has_data {
        cell.no_data(&mut chart)?;
    }
    if legend_entries > 0 && !below {
        chart
            .configure_series_labels()
            .position(legend_corner(p.points(), &b))
            .label_font((FAMILY, sz.legend))
            .legend_area_size((4 * sz.legend as i32) as u32)
            .margin(sz.margin as u32 / 2 + 2)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()?;
    }
    Ok(())
}

/// The chart of panel `p` on `area` (its mesh, axis labels and frame drawn), `band` px left
/// free below it for the legend; an equal-scale panel narrowed to its exact aspect.
fn chart<'a, DB>(
    area: &'a DrawingArea<DB, Shift>,
    p: &Prepared,
    sz: &Sizes,
    (y_area, margin_right): (i32, i32),
    band: i32,
) -> Result<Chart<'a, DB>, Box<dyn std::error::Error>>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
{
    let panel = p.panel;
    let build = |(cut_x, cut_y): (i32, i32)| {
        ChartBuilder::on(area)
            .margin_top(sz.margin + cut_y / 2)
            .margin_bottom(sz.margin / 2 + band + cut_y - cut_y / 2)
            .margin_left(sz.margin + cut_x / 2)
            .margin_right(margin_right + cut_x - cut_x / 2)
            .x_label_area_size(sz.x_label_area(!panel.x_label.is_empty()))
            .y_label_area_size(y_area)
            .build_cartesian_2d(p.x.clone(), p.y.clone())
    };
    let mut chart = build((0, 0))?;
    let (bx, by) = (p.x.range, p.y.range);
    if panel.equal_scale {
        let (px, py) = chart.plotting_area().get_pixel_range();
        let spans = (bx.1 - bx.0, by.1 - by.0);
        chart = build(narrowing((px.end - px.start, py.end - py.start), spans))?;
    }
    let mut mesh = chart.configure_mesh();
    mesh.label_style((FAMILY, sz.tick))
        .axis_desc_style((FAMILY, sz.label))
        .bold_line_style(BLACK.mix(0.18))
        .light_line_style(BLACK.mix(0.06))
        .axis_style(BLACK)
        .set_all_tick_mark_size(sz.tick_len);
    if !panel.x_label.is_empty() {
        mesh.x_desc(&panel.x_label);
    }
    if !panel.y_label.is_empty() {
        mesh.y_desc(&panel.y_label);
    }
    mesh.draw()?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(bx.0, by.0), (bx.1, by.1)],
        BLACK,
    )))?;
    Ok(chart)
}

impl<'a, DB> Cell<'a, '_, DB>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
{
    fn scales(&self) -> (Scale, Scale) {
        (self.p.panel.x_scale, self.p.panel.y_scale)
    }

    fn text_size(
        &self,
        text: &str,
        style: &TextStyle,
    ) -> Result<(i32, i32), DrawingAreaErrorKind<DB::ErrorType>> {
        self.area
            .estimate_text_size(text, style)
            .map(|(w, h)| (w as i32, h as i32))
    }

    /// The dashed reference lines with their labels read upwards from the top; returns the
    /// labels' pixel boxes.
    fn vlines(
        &self,
        chart: &mut Chart<'a, DB>,
    ) -> Result<Vec<PixelBox>, Box<dyn std::error::Error>> {
        let (sz, b) = (self.sz, &self.b);
        let mut taken = Vec::new();
        for (x, label) in &self.p.panel.vlines {
            let Some(px) = to_plot(self.scales().0, *x).filter(|px| (b.x.0..=b.x.1).contains(px))
            else {
                continue;
            };
            let style = self.gray.stroke_width(sz.line.div_ceil(2) + 1);
            let line = [(px, b.y.0), (px, b.y.1)];
            chart.draw_series(DashedLineSeries::new(line, 4 * sz.line, 3 * sz.line, style))?;
            // Read upwards, just left of the line, starting at the top.
            let text = TextStyle::from(self.annotation.clone().transform(FontTransform::Rotate270))
                .color(&self.gray)
                .pos(Pos::new(HPos::Right, VPos::Bottom));
            let offset = (-(sz.line as i32) - 2, sz.margin / 2);
            let (w, h) = self.text_size(label, &text)?;
            let (x_px, _) = chart.backend_coord(&(px, b.y.1));
            let x1 = x_px + offset.0;
            let top = self.plot_box.1 + offset.1;
            taken.push((x1 - h, top, x1, top + w));
            chart.draw_series(std::iter::once(
                EmptyElement::at((px, b.y.1)) + Text::new(label.clone(), offset, text),
            ))?;
        }
        Ok(taken)
    }

    /// Series `i` (`s`, its runs `pieces`): its line or marks, and its legend entry (counted in
    /// `entries`) when it has a name and shows.
    fn series(
        &self,
        chart: &mut Chart<'a, DB>,
        (i, s, pieces): (usize, &Series, &[Vec<(f64, f64)>]),
        entries: &mut i32,
    ) -> Drawn {
        let (sz, b) = (self.sz, &self.b);
        let col = color(s.color.unwrap_or(i));
        let line = col.stroke_width(sz.line);
        if !s.style.is_marks() {
            for piece in pieces.iter().flat_map(|r| clip_polyline(r, b)) {
                let piece = thin(piece, |q| chart.backend_coord(&q));
                if s.style == Style::Dashed {
                    chart.draw_series(DashedLineSeries::new(
                        piece,
                        5 * sz.line,
                        4 * sz.line,
                        line,
                    ))?;
                } else {
                    chart.draw_series(LineSeries::new(piece, line))?;
                }
            }
        }
        let inside = || pieces.iter().flatten().filter(|&&q| b.contains(q));
        let (r, w) = (sz.point as i32 + 1, sz.line.div_ceil(2));
        match s.style {
            Style::Points | Style::LinePoints => {
                chart.draw_series(inside().map(|&q| Circle::new(q, sz.point, col.filled())))?;
            }
            Style::Squares => {
                chart.draw_series(inside().map(|&q| {
                    EmptyElement::at(q) + Rectangle::new([(-r, -r), (r, r)], col.stroke_width(w))
                }))?;
            }
            Style::Crosses => {
                chart.draw_series(inside().map(|&q| {
                    EmptyElement::at(q)
                        + PathElement::new(vec![(-r, -r), (r, r)], col.stroke_width(w))
                        + PathElement::new(vec![(-r, r), (r, -r)], col.stroke_width(w))
                }))?;
            }
            Style::Line | Style::Dashed => {}
        }
        // The legend lists only what the axes show.
        if self.p.panel.legend && !s.name.is_empty() && shown(s, pieces, b) {
            self.legend_entry(chart, s, line, *entries)?;
            *entries += 1;
        }
        Ok(())
    }

    /// The legend entry `k` of series `s` drawn with `line`: below the axes (two columns) or
    /// in plotters' legend inside them.
    fn legend_entry(
        &self,
        chart: &mut Chart<'a, DB>,
        s: &Series,
        line: ShapeStyle,
        k: i32,
    ) -> Drawn {
        let sz = self.sz;
        let (r, len) = (sz.point, 3 * sz.legend as i32);
        if self.below {
            let (w, h) = self.area.dim_in_pixel();
            let col_w = (w as i32 - self.plot_box.0 - self.margin_right) / 2;
            let (row, col) = (k / 2, k % 2);
            let x = self.plot_box.0 + col * col_w;
            let y = h as i32 - self.band + row * self.row_h + self.row_h / 2;
            set_legend(At(self.area, (x, y)), s.style, line, r, len)?;
            let text =
                TextStyle::from(self.annotation.clone()).pos(Pos::new(HPos::Left, VPos::Center));
            self.area
                .draw_text(&s.name, &text, (x + len + sz.margin / 2, y))?;
        } else {
            let anno = chart.draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())?;
            set_legend(anno.label(s.name.as_str()), s.style, line, r, len)?;
        }
        Ok(())
    }

    /// The labelled markers inside the axes, each label placed clear of `taken` (and added).
    fn markers(&self, chart: &mut Chart<'a, DB>, taken: &mut Vec<PixelBox>) -> Drawn {
        let (sz, scales) = (self.sz, self.scales());
        let visible: Vec<_> = (self.p.panel.markers.iter())
            .filter_map(|m| {
                let q = (to_plot(scales.0, m.x)?, to_plot(scales.1, m.y)?);
                self.b.contains(q).then_some((q, &m.label))
            })
            .collect();
        let r = sz.marker as i32;
        for (q, _) in &visible {
            let (x, y) = chart.backend_coord(q);
            taken.push((x - r, y - r, x + r, y + r));
        }
        for (q, label) in visible {
            let text =
                TextStyle::from(self.annotation.clone()).pos(Pos::new(HPos::Left, VPos::Top));
            let at = chart.backend_coord(&q);
            let (w, h) = self.text_size(label, &text)?;
            let corner = place_label(at, (w, h), r, &self.plot_box, taken);
            let (dx, dy) = (corner.0 - at.0, corner.1 - at.1);
            // A translucent backing keeps the label readable over grid and lines.
            let backing = [(dx - 2, dy - 1), (dx + w + 2, dy + h + 1)];
            chart.draw_series(std::iter::once(
                EmptyElement::at(q)
                    + Circle::new((0, 0), sz.marker, BLACK.stroke_width(sz.line))
                    + Rectangle::new(backing, WHITE.mix(0.8).filled())
                    + Text::new(label.clone(), (dx, dy), text),
            ))?;
        }
        Ok(())
    }

    /// A note in the middle of axes that show no data.
    fn no_data(&self, chart: &mut Chart<'a, DB>) -> Drawn {
        let (b, scales) = (&self.b, self.scales());
        let some_log = scales.0 == Scale::Log || scales.1 == Scale::Log;
        let note = if some_log {
            "no finite (positive on log axes) data"
        } else {
            "no finite data"
        };
        let style = TextStyle::from((FAMILY, self.sz.note).into_font())
            .color(&self.gray)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let centre = ((b.x.0 + b.x.1) / 2.0, (b.y.0 + b.y.1) / 2.0);
        chart.draw_series(std::iter::once(Text::new(note, centre, style)))?;
        Ok(())
    }
}
