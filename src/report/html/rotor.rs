//! The rotor drawn to scale as SVG: shaft sections, disks, AMBs, sensors and EROM stations.
//!
//! The axis `z` runs left to right (the bottom end of a vertical rotor on the left), diameters
//! vertically, both with one scale (m per pixel), so the drawing has the rotor's proportions.
//! A disk is given by mass and inertias only; it is drawn as the annulus with those values on
//! the local shaft: outer diameter `d_o = √(8 J_p / m − d_i²)` and width
//! `w = 4 m / (ρ π (d_o² − d_i²))` with the density of the shaft section under it (exact for a
//! disk given by its geometry in the same material, [`crate::input::Disk::from_geometry`]).

use super::escape;
use crate::input::RotorSpec;
use std::fmt::Write as _;

/// Width of the drawing in SVG user units (pixels).
const WIDTH: f64 = 1000.0;
const MARGIN: f64 = 40.0;

/// Outer diameter and width of a disk drawn as an annulus on a shaft of diameter `di` in a
/// material of density `rho` (see the module documentation); `None` when the inertias do not
/// describe an annulus (point mass, or `8 J_p / m ≤ d_i²`).
pub fn disk_extent(mass: f64, polar: f64, di: f64, rho: f64) -> Option<(f64, f64)> {
    let do2 = 8.0 * polar / mass - di * di;
    if !(mass > 0.0 && do2 > di * di && rho > 0.0) {
        return None;
    }
    let od = do2.sqrt();
    Some((
        od,
        4.0 * mass / (rho * std::f64::consts::PI * (do2 - di * di)),
    ))
}

/// A disk as drawn: its z, outer diameter and width (m), and its name.
type DrawnDisk<'a> = (f64, f64, f64, &'a str);

/// The drawing's frame: the rotor's length, the scale (px per m), the axis height and the
/// drawing's height (px).
struct Frame {
    length: f64,
    scale: f64,
    cy: f64,
    height: f64,
}

impl Frame {
    /// The x pixel of axial position `z`.
    fn x(&self, z: f64) -> f64 {
        MARGIN + z * self.scale
    }
}

/// The SVG markup of the rotor of `spec`, with the EROM stations `stations` (z, name).
pub fn rotor_svg(spec: &RotorSpec, stations: &[(f64, String)]) -> String {
    let length = spec.length().max(1e-9);
    let scale = (WIDTH - 2.0 * MARGIN) / length;
    let disks = drawn_disks(spec);
    let dmax = spec
        .sections
        .iter()
        .map(|s| s.outer_diameter)
        .chain(disks.iter().map(|d| d.1))
        .fold(0.0, f64::max);
    // Space for the AMB stators (1.4 × the largest diameter) and the labels above and below.
    let body = 1.6 * dmax * scale;
    let height = (body + 150.0).round();
    let f = Frame {
        length,
        scale,
        cy: 75.0 + body / 2.0,
        height,
    };
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{height}\" \
         viewBox=\"0 0 {WIDTH} {height}\" font-family=\"sans-serif\" font-size=\"13\">\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
    );
    shaft_and_disks(&mut s, spec, &f, &disks);
    // Largest diameter drawn at z (shaft or disk): the AMB stators and sensors sit just outside.
    let local = |z: f64| {
        let shaft = section_at(spec, z).map_or(0.0, |s| s.outer_diameter);
        disks
            .iter()
            .filter(|d| (d.0 - z).abs() <= 0.5 * d.2 + 1e-9)
            .map(|d| d.1)
            .fold(shaft, f64::max)
    };
    ambs_and_sensors(&mut s, spec, &f, &local);
    stations_and_scale_bar(&mut s, &f, stations);
    s.push_str("</svg>");
    s
}

/// The shaft section under `z`.
fn section_at(spec: &RotorSpec, z: f64) -> Option<&crate::input::ShaftSection> {
    spec.sections
        .iter()
        .find(|s| z >= s.z_start - 1e-12 && z <= s.z_end() + 1e-12)
}

/// The disks as drawn ([`disk_extent`] on the local shaft; a point mass 1.5 × the shaft wide).
fn drawn_disks(spec: &RotorSpec) -> Vec<DrawnDisk<'_>> {
    spec.disks
        .iter()
        .map(|d| {
            let s = section_at(spec, d.z);
            let di = s.map_or(0.0, |s| s.outer_diameter);
            let rho = s
                .and_then(|s| spec.materials.get(s.material))
                .map_or(0.0, |m| m.density);
            let (od, w) = disk_extent(d.mass, d.polar_inertia, di, rho).unwrap_or((di * 1.5, 0.01));
            (d.z, od, w, d.name.as_str())
        })
        .collect()
}

/// The centre line, the shaft sections and the disks.
fn shaft_and_disks(s: &mut String, spec: &RotorSpec, f: &Frame, disks: &[DrawnDisk]) {
    let cy = f.cy;
    let _ = write!(
        s,
        "<line x1=\"{:.1}\" y1=\"{cy:.1}\" x2=\"{:.1}\" y2=\"{cy:.1}\" stroke=\"#999\" \
         stroke-dasharray=\"8 3 2 3\"/>",
        f.x(0.0) - 10.0,
        f.x(f.length) + 10.0
    );
    for sec in &spec.sections {
        let h = sec.outer_diameter * f.scale;
        let _ = write!(
            s,
            "<rect class=\"shaft\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" \
             fill=\"#b8c4d0\" stroke=\"#334\" stroke-width=\"1\"/>",
            f.x(sec.z_start),
            cy - h / 2.0,
            sec.length * f.scale,
            h
        );
    }
    for (z, od, w, name) in disks {
        let h = od * f.scale;
        let _ = write!(
            s,
            "<rect class=\"disk\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" \
             fill=\"#7f8fa6\" stroke=\"#223\" stroke-width=\"1\"><title>{}</title></rect>",
            f.x(z - w / 2.0),
            cy - h / 2.0,
            (w * f.scale).max(1.0),
            h,
            escape(name)
        );
    }
}

/// The AMB stators and the sensors, just outside the largest diameter `local(z)` at each.
fn ambs_and_sensors(s: &mut String, spec: &RotorSpec, f: &Frame, local: &dyn Fn(f64) -> f64) {
    let cy = f.cy;
    for a in &spec.ambs {
        // Stator poles above and below the rotor, 30 px wide, with the AMB's name.
        let gap = 0.5 * local(a.z) * f.scale + 6.0;
        for sign in [-1.0, 1.0] {
            let y0 = if sign < 0.0 {
                cy - gap - 18.0
            } else {
                cy + gap
            };
            let _ = write!(
                s,
                "<rect class=\"amb\" x=\"{:.2}\" y=\"{y0:.2}\" width=\"30\" height=\"18\" \
                 fill=\"#d55e00\" fill-opacity=\"0.8\" stroke=\"#622\"/>",
                f.x(a.z) - 15.0
            );
        }
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#a33\">AMB {}</text>",
            f.x(a.z),
            cy - gap - 24.0,
            escape(&a.name)
        );
    }
    for se in &spec.sensors {
        let y0 = cy + 0.5 * local(se.z) * f.scale + 8.0;
        let _ = write!(
            s,
            "<path class=\"sensor\" d=\"M {0:.1} {1:.1} l -7 12 l 14 0 z\" fill=\"#009e73\"/>\
             <text x=\"{0:.1}\" y=\"{2:.1}\" text-anchor=\"middle\" fill=\"#064\">sensor {3}</text>",
            f.x(se.z),
            y0,
            y0 + 26.0,
            escape(&se.name)
        );
    }
}

/// The EROM stations (dashed, named on top) and the scale bar.
fn stations_and_scale_bar(s: &mut String, f: &Frame, stations: &[(f64, String)]) {
    for (z, name) in stations {
        let _ = write!(
            s,
            "<line class=\"station\" x1=\"{0:.1}\" y1=\"28\" x2=\"{0:.1}\" y2=\"{1:.1}\" \
             stroke=\"#0072b2\" stroke-dasharray=\"3 3\"/>\
             <text x=\"{0:.1}\" y=\"20\" text-anchor=\"middle\" fill=\"#0072b2\">{2}</text>",
            f.x(*z),
            f.height - 40.0,
            escape(name)
        );
    }
    // Scale bar: 100 mm (or a tenth of the length if shorter).
    let bar = if f.length >= 0.2 {
        0.1
    } else {
        f.length / 10.0
    };
    let _ = write!(
        s,
        "<line x1=\"{0:.1}\" y1=\"{1:.1}\" x2=\"{2:.1}\" y2=\"{1:.1}\" stroke=\"black\" \
         stroke-width=\"3\"/><text x=\"{2:.1}\" y=\"{3:.1}\" dx=\"6\">{4} mm (z from the left end)</text>",
        f.x(0.0),
        f.height - 12.0,
        f.x(bar),
        f.height - 8.0,
        bar * 1000.0
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::Disk;

    /// A disk made from its geometry is drawn with that geometry (to 1e-12).
    #[test]
    fn disk_extent_inverts_from_geometry() {
        let d = Disk::from_geometry("d", 0.1, 0.03, 0.065, 0.0224, 7850.0);
        let (od, w) = disk_extent(d.mass, d.polar_inertia, 0.0224, 7850.0).unwrap();
        assert!((od / 0.065 - 1.0).abs() < 1e-12 && (w / 0.03 - 1.0).abs() < 1e-12);
        assert!(disk_extent(1.0, 0.0, 0.02, 7850.0).is_none());
    }
}
