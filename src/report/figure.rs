//! The figure description: plain data (`Figure` → `Panel` → `Series`) plus builder helpers.
//!
//! Nothing here draws; [`crate::report::plot`] renders a [`Figure`] to SVG and PNG. The types
//! know nothing about rotordynamics: analysis modules fill them with their own results
//! (a Bode plot is two panels sharing a log frequency axis, a Campbell diagram one panel with
//! a line per mode, a dashed 1× line and markers at the critical speeds).

/// Axis scale. On a [`Scale::Log`] axis non-positive values are skipped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    #[default]
    Linear,
    Log,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Solid line.
    #[default]
    Line,
    /// Dashed line, e.g. the 1× excitation line of a Campbell diagram.
    Dashed,
    /// Filled circles, no line.
    Points,
    /// Solid line with filled circles at the data points.
    LinePoints,
    /// Hollow squares, no line (a second point set beside [`Style::Points`]).
    Squares,
    /// Crosses (×), no line (a third point set).
    Crosses,
}

impl Style {
    /// Drawn as marks only, no line.
    pub fn is_marks(self) -> bool {
        matches!(self, Style::Points | Style::Squares | Style::Crosses)
    }
}

/// One data set. Non-finite points split a line into separate pieces.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry; an empty name gives no legend entry.
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub style: Style,
    /// Index into [`crate::report::PALETTE`] (taken modulo its length); `None` uses the
    /// series' position in its panel.
    pub color: Option<usize>,
}

/// A labelled point, e.g. a critical speed on a Campbell diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub x: f64,
    pub y: f64,
    pub label: String,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Axis label including the unit, e.g. `"Frequency [Hz]"`.
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    /// Fixed axis range; `None` fits the data (series and markers) with a little padding.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub series: Vec<Series>,
    /// Vertical reference lines at an x value, with a label (may be empty).
    pub vlines: Vec<(f64, String)>,
    pub markers: Vec<Marker>,
    /// Draw a legend of the named series.
    pub legend: bool,
    /// Put the legend below the axes (two columns), as a panel with labelled reference lines
    /// always does: for a legend too long to sit in a corner of the axes.
    pub legend_below: bool,
    /// One metre (one unit of plot coordinate) is as long on x as on y: an orbit's circle is
    /// drawn as a circle. The shorter range is widened about its centre to the panel's shape and
    /// the plotting area is narrowed to the exact aspect.
    pub equal_scale: bool,
}

/// A figure: a title above panels in a grid of `columns` (filled row by row; 1: stacked
/// vertically with a common width), saved as SVG + PNG.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    /// Panels per row (at least 1).
    pub columns: usize,
    /// Size in pixels (the SVG uses the same user units).
    pub width: u32,
    pub height: u32,
}

impl Series {
    /// A solid line with the automatic colour.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            style: Style::default(),
            color: None,
        }
    }

    pub fn style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    pub fn color(mut self, palette_index: usize) -> Self {
        self.color = Some(palette_index);
        self
    }
}

impl Panel {
    /// Linear axes, automatic ranges, legend on.
    pub fn new(x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_range: None,
            y_range: None,
            series: Vec::new(),
            vlines: Vec::new(),
            markers: Vec::new(),
            legend: true,
            legend_below: false,
            equal_scale: false,
        }
    }

    pub fn log_x(mut self) -> Self {
        self.x_scale = Scale::Log;
        self
    }

    pub fn log_y(mut self) -> Self {
        self.y_scale = Scale::Log;
        self
    }

    pub fn x_range(mut self, min: f64, max: f64) -> Self {
        self.x_range = Some((min, max));
        self
    }

    pub fn y_range(mut self, min: f64, max: f64) -> Self {
        self.y_range = Some((min, max));
        self
    }

    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    pub fn vline(mut self, x: f64, label: impl Into<String>) -> Self {
        self.vlines.push((x, label.into()));
        self
    }

    pub fn marker(mut self, x: f64, y: f64, label: impl Into<String>) -> Self {
        self.markers.push(Marker {
            x,
            y,
            label: label.into(),
        });
        self
    }

    pub fn legend(mut self, on: bool) -> Self {
        self.legend = on;
        self
    }

    /// The legend below the axes ([`Panel::legend_below`]).
    pub fn legend_below(mut self) -> Self {
        self.legend_below = true;
        self
    }

    /// Equal scale on x and y ([`Panel::equal_scale`]).
    pub fn equal_scale(mut self) -> Self {
        self.equal_scale = true;
        self
    }
}

impl Figure {
    /// Default size 1000 × 700 px, readable when scaled to the width of an A4 text column.
    pub const DEFAULT_SIZE: (u32, u32) = (1000, 700);

    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            panels: Vec::new(),
            columns: 1,
            width: Self::DEFAULT_SIZE.0,
            height: Self::DEFAULT_SIZE.1,
        }
    }

    pub fn panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Panels per row (`n` below 1 counts as 1).
    pub fn columns(mut self, n: usize) -> Self {
        self.columns = n.max(1);
        self
    }

    /// Rows of the panel grid.
    pub fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1))
    }

    /// Sets the height so that each cell of the grid is about square, widening the figure to
    /// at least 500 px a column (so its text stays readable): the shape for panels of
    /// [`Panel::equal_scale`] with equal ranges (orbits).
    pub fn square_cells(mut self) -> Self {
        let columns = self.columns.max(1) as u32;
        self.width = self.width.max(500 * columns);
        let cell = self.width / columns;
        let title = if self.title.is_empty() { 0 } else { 50 };
        self.height =
            (self.rows().max(1) as u32 * cell.saturating_sub(40) + title).clamp(150, 4000);
        self
    }

    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }
}
