//! Report output: figures (SVG + PNG) and tables (CSV files, aligned terminal text).
//!
//! This module knows nothing about rotors. Analysis code describes a [`Figure`] — panels of
//! [`Series`], vertical reference lines and labelled [`Marker`]s — and calls
//! [`Figure::save`]; tabular results go through [`write_csv`], [`write_csv_rows`] and
//! [`format_table`].
//!
//! ```no_run
//! use ambrotor::report::{Figure, Panel, Series, Style, BLACK_INDEX};
//! let speed: Vec<f64> = (0..=100).map(|i| 300.0 * i as f64).collect();
//! let mode1: Vec<f64> = speed.iter().map(|n| 40.0 + 0.002 * n).collect();
//! let one_x: Vec<f64> = speed.iter().map(|n| n / 60.0).collect();
//! let fig = Figure::new("Campbell diagram").panel(
//!     Panel::new("Speed [rpm]", "Frequency [Hz]")
//!         .series(Series::new("1st bending, forward", speed.clone(), mode1))
//!         .series(Series::new("1×", speed, one_x).style(Style::Dashed).color(BLACK_INDEX))
//!         .marker(2727.0, 45.5, "2727 rpm"),
//! );
//! fig.save(std::path::Path::new("out/campbell")).unwrap(); // out/campbell.svg, .png
//! ```
//!
//! Files: `figure` (the data types and builders), `plot` (rendering, palette, `PlotError`),
//! `axis` (ranges and ticks), `aspect` (equal scale on x and y), `clip` (NaN splitting and clipping), `labels` (annotation placement), `number` (number
//! formats), `table` (CSV and terminal tables).

mod aspect;
pub mod atomic;
mod axis;
mod clip;
mod figure;
pub mod figures;
pub mod html;
mod labels;
mod legend;
pub mod number;
mod plot;
mod table;
#[cfg(test)]
mod tests;

pub use figure::{Figure, Marker, Panel, Scale, Series, Style};
pub use plot::{PlotError, BLACK_INDEX, PALETTE};
pub use table::{format_table, write_csv, write_csv_rows, Cell, TableError};
