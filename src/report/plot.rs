//! Rendering a [`Figure`] to SVG and PNG with plotters.
//!
//! Both files come from the same drawing code, run once per backend. Text uses the bundled
//! DejaVu Sans (`assets/DejaVuSans.ttf`), registered with plotters' `ab_glyph` font table on
//! first use, so no system font or fontconfig is needed. Layout: title on top, panels stacked
//! below with one common y-label column so that their plotting areas line up.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};

use super::aspect::widen_to_aspect;
use super::atomic::{write_atomic, write_atomic_with};
use super::axis::{plot_range, to_plot, AxisSpec, Ticks};
use super::clip::runs;
use super::figure::{Figure, Panel};

/// Colour-blind-friendly palette (Okabe & Ito 2008, without the yellow that vanishes on
/// white): blue, vermillion, bluish green, reddish purple, orange, sky blue, black.
/// [`super::Series::color`] indexes it, modulo its length.
pub const PALETTE: [(u8, u8, u8); 7] = [
    (0x00, 0x72, 0xB2),
    (0xD5, 0x5E, 0x00),
    (0x00, 0x9E, 0x73),
    (0xCC, 0x79, 0xA7),
    (0xE6, 0x9F, 0x00),
    (0x56, 0xB4, 0xE9),
    (0x00, 0x00, 0x00),
];

/// Palette index of black, e.g. for the 1× line of a Campbell diagram.
pub const BLACK_INDEX: usize = 6;

/// Why a figure could not be written; every variant names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot plot {path}: {reason}")]
    InvalidFigure { path: PathBuf, reason: String },
    #[error("cannot write {path}: {message}")]
    Render { path: PathBuf, message: String },
    #[error("cannot plot {path}: the bundled font assets/DejaVuSans.ttf failed to load")]
    Font { path: PathBuf },
}

const FAMILY: &str = "sans-serif";
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the bundled font once per process; `false` if it could not be parsed.
fn font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// `stem` with `.ext` appended (not replacing an extension: `bode.v2` → `bode.v2.svg`).
fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.as_os_str().to_owned();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

impl Figure {
    /// Writes `stem.svg` and `stem.png` (the parent directory must exist) and returns their
    /// paths in that order. The figure must have a panel and be at least 200 × 150 px; series
    /// need as many x as y values; fixed ranges must be increasing (and positive on log axes).
    pub fn save(&self, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
        self.save_with_svg(stem).map(|(paths, _)| paths)
    }

    /// As [`Figure::save`], also returning the SVG text written (for a page that inlines the
    /// figure without reading the file back).
    pub fn save_with_svg(&self, stem: &Path) -> Result<([PathBuf; 2], String), PlotError> {
        let (svg_text, prepared) = self.drawn_svg(stem)?;
        let dims = (self.width, self.height);
        let svg = with_suffix(stem, "svg");
        let png = with_suffix(stem, "png");
        // Drawn in memory (SVG) or under a unique temporary name (PNG) and renamed in place:
        // a stopped run leaves no half-written file (`atomic.rs`).
        let failed = |path: &Path| {
            let path = path.to_path_buf();
            move |e: Box<dyn Error>| PlotError::Render {
                path,
                message: e.to_string(),
            }
        };
        // The PNG is drawn at SUPERSAMPLE × the size and averaged down: plotters' bitmap lines
        // are not antialiased, so a thick sloped line drawn at 1× looks stair-stepped.
        let big = (dims.0 * SUPERSAMPLE, dims.1 * SUPERSAMPLE);
        let mut buf = vec![0u8; (big.0 * big.1 * 3) as usize];
        render(
            &BitMapBackend::with_buffer(&mut buf, big).into_drawing_area(),
            self,
            &prepared,
            &Sizes::scaled(self, f64::from(SUPERSAMPLE)),
        )
        .map_err(failed(&png))?;
        let small = downsample(&buf, big, SUPERSAMPLE);
        write_atomic(&svg, svg_text.as_bytes()).map_err(|e| failed(&svg)(Box::new(e)))?;
        write_atomic_with(&png, |tmp| write_png(tmp, dims, &small)).map_err(failed(&png))?;
        Ok(([svg, png], svg_text))
    }

    /// The SVG text of the figure, drawn in memory (no file; `stem` names it in errors), with
    /// the figure's checks of [`Figure::save`].
    pub fn svg(&self, stem: &Path) -> Result<String, PlotError> {
        Ok(self.drawn_svg(stem)?.0)
    }

    fn drawn_svg(&self, stem: &Path) -> Result<(String, Vec<Prepared<'_>>), PlotError> {
        let invalid = |reason: String| PlotError::InvalidFigure {
            path: stem.to_path_buf(),
            reason,
        };
        if self.width < 200 || self.height < 150 {
            return Err(invalid(format!(
                "size {}×{} px is below the minimum 200×150",
                self.width, self.height
            )));
        }
        if self.panels.is_empty() {
            return Err(invalid("the figure has no panels".into()));
        }
        if !font_registered() {
            return Err(PlotError::Font {
                path: stem.to_path_buf(),
            });
        }
        let sizes = Sizes::new(self);
        let prepared = self
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| Prepared::new(p, &sizes).map_err(|e| invalid(format!("panel {i}: {e}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let mut svg_text = String::new();
        render(
            &SVGBackend::with_string(&mut svg_text, (self.width, self.height)).into_drawing_area(),
            self,
            &prepared,
            &sizes,
        )
        .map_err(|e| PlotError::Render {
            path: with_suffix(stem, "svg"),
            message: e.to_string(),
        })?;
        Ok((svg_text, prepared))
    }
}

/// Supersampling factor of the PNG (see [`Figure::save`]).
const SUPERSAMPLE: u32 = 2;

/// Averages `k × k` blocks of an RGB buffer of `dims` pixels.
fn downsample(buf: &[u8], dims: (u32, u32), k: u32) -> Vec<u8> {
    let (w, h) = (dims.0 / k, dims.1 / k);
    let mut out = vec![0u8; (w * h * 3) as usize];
    let n = k * k;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    for dx in 0..k {
                        let i = (((y * k + dy) * dims.0 + x * k + dx) * 3 + c) as usize;
                        sum += u32::from(buf[i]);
                    }
                }
                out[((y * w + x) * 3 + c) as usize] = ((sum + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Writes an RGB buffer as PNG through plotters' bitmap backend.
fn write_png(path: &Path, dims: (u32, u32), rgb: &[u8]) -> Result<(), Box<dyn Error>> {
    let mut b = BitMapBackend::new(path, dims);
    b.blit_bitmap((0, 0), dims, rgb)?;
    b.present()?;
    Ok(())
}

/// Pixel sizes scaled with the figure: at 1000 × 700 px the tick labels are 17 px high,
/// i.e. about 9 pt when the figure is printed 16 cm wide.
struct Sizes {
    title: f64,
    label: f64,
    tick: f64,
    legend: f64,
    note: f64,
    line: u32,
    point: u32,
    marker: u32,
    tick_len: i32,
    margin: i32,
    /// Height and width of one cell of the panel grid.
    panel_height: f64,
    width: f64,
}

impl Sizes {
    fn new(fig: &Figure) -> Self {
        Self::scaled(fig, 1.0)
    }

    /// The sizes of `fig` drawn `k` times larger (pixel counts × k, same layout).
    fn scaled(fig: &Figure, k: f64) -> Self {
        let s = k
            * (f64::from(fig.width) / 1000.0)
                .min(f64::from(fig.height) / 700.0)
                .clamp(0.4, 4.0);
        let px = |v: f64| (v * s).round().max(1.0);
        let title = if fig.title.is_empty() { 0.0 } else { px(26.0) };
        Sizes {
            title,
            label: px(20.0),
            tick: px(17.0),
            legend: px(16.0),
            note: px(18.0),
            line: px(2.0) as u32,
            point: px(3.5) as u32,
            marker: px(7.0) as u32,
            tick_len: px(6.0) as i32,
            margin: px(12.0) as i32,
            panel_height: (k * f64::from(fig.height) - 1.8 * title) / fig.rows().max(1) as f64,
            width: k * f64::from(fig.width) / fig.columns.max(1) as f64,
        }
    }

    /// Height of the area below a plot: tick labels plus, if present, the axis label.
    fn x_label_area(&self, has_label: bool) -> i32 {
        let desc = if has_label { 1.2 * self.label } else { 0.0 };
        (1.1 * self.tick + desc) as i32 + 2 * self.tick_len
    }
}

/// A panel with its plot-coordinate bounds and ticks resolved.
struct Prepared<'a> {
    panel: &'a Panel,
    x: AxisSpec,
    y: AxisSpec,
    /// Per series, its runs of showable points in plot coordinates.
    runs: Vec<Vec<Vec<(f64, f64)>>>,
    has_data: bool,
}

impl Prepared<'_> {
    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.runs.iter().flatten().flatten().copied()
    }
}

impl<'a> Prepared<'a> {
    fn new(panel: &'a Panel, sizes: &Sizes) -> Result<Self, String> {
        if let Some(s) = panel.series.iter().find(|s| s.x.len() != s.y.len()) {
            return Err(format!(
                "series '{}' has {} x values but {} y values",
                s.name,
                s.x.len(),
                s.y.len()
            ));
        }
        let scales = (panel.x_scale, panel.y_scale);
        let series_runs: Vec<_> = panel
            .series
            .iter()
            .map(|s| runs(&s.x, &s.y, scales))
            .collect();
        let marks: Vec<(f64, f64)> = panel
            .markers
            .iter()
            .filter_map(|m| Some((to_plot(scales.0, m.x)?, to_plot(scales.1, m.y)?)))
            .collect();
        let points = || series_runs.iter().flatten().flatten().chain(&marks);
        let vline_x = panel.vlines.iter().filter_map(|v| to_plot(scales.0, v.0));
        let x = plot_range(
            scales.0,
            panel.x_range,
            points().map(|p| p.0).chain(vline_x),
            0.02,
        )
        .map_err(|e| format!("x {e}"))?;
        // With a fixed x range, fit y to what is visible.
        let y_data = points().filter(|p| (x.0..=x.1).contains(&p.0));
        let y = plot_range(scales.1, panel.y_range, y_data.map(|p| p.1), 0.05)
            .map_err(|e| format!("y {e}"))?;
        let plot_width = sizes.width * 0.8;
        let plot_height = sizes.panel_height - f64::from(sizes.x_label_area(true));
        let (x, y) = if panel.equal_scale {
            widen_to_aspect(x, y, plot_width / plot_height)
        } else {
            (x, y)
        };
        Ok(Self {
            panel,
            x: AxisSpec {
                range: x,
                ticks: Ticks::new(scales.0, x, (plot_width / 110.0) as usize),
            },
            y: AxisSpec {
                range: y,
                ticks: Ticks::new(scales.1, y, (plot_height / 55.0) as usize),
            },
            has_data: series_runs.iter().flatten().next().is_some(),
            runs: series_runs,
        })
    }
}

pub(super) type Drawn = Result<(), Box<dyn Error>>;

fn render<DB>(root: &DrawingArea<DB, Shift>, fig: &Figure, panels: &[Prepared], sz: &Sizes) -> Drawn
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        let (top, body) = root.split_vertically((1.8 * sz.title) as i32);
        let (w, h) = top.dim_in_pixel();
        let style = TextStyle::from((FAMILY, sz.title).into_font())
            .pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(
            &fig.title,
            &style,
            (w as i32 / 2, h as i32 / 2 + sz.margin / 2),
        )?;
        body
    };
    // One y-label column width for all panels, so that the plotting areas line up.
    let tick_font = TextStyle::from((FAMILY, sz.tick).into_font());
    let text_width = |s: &str| {
        root.estimate_text_size(s, &tick_font)
            .map(|(w, _)| w as i32)
    };
    let mut y_tick_width = 0;
    let mut right_overhang = 0;
    for p in panels {
        for (_, label) in &p.y.ticks.major {
            y_tick_width = y_tick_width.max(text_width(label)?);
        }
        if let Some((_, label)) = p.x.ticks.major.last() {
            right_overhang = right_overhang.max(text_width(label)? / 2);
        }
    }
    let any_y_label = panels.iter().any(|p| !p.panel.y_label.is_empty());
    let y_area = y_tick_width
        + 3 * sz.tick_len
        + if any_y_label {
            (1.5 * sz.label) as i32
        } else {
            0
        };
    let margin_right = (right_overhang + sz.tick_len).max(2 * sz.margin);
    let grid = (fig.rows().max(1), fig.columns.max(1));
    for (area, p) in body.split_evenly(grid).iter().zip(panels) {
        draw_panel(area, p, sz, y_area, margin_right)?;
    }
    root.present()?;
    Ok(())
}

mod draw;
use draw::draw_panel;

fn color(index: usize) -> RGBColor {
    let (r, g, b) = PALETTE[index % PALETTE.len()];
    RGBColor(r, g, b)
}
