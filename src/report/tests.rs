//! End-to-end tests of [`Figure::save`]: real files are written and inspected.
//!
//! Set `AMBROTOR_KEEP_PLOTS=<dir>` to keep the pictures for looking at them.

use std::path::{Path, PathBuf};

use super::*;

/// Output directory: `$AMBROTOR_KEEP_PLOTS` if set, else a temporary directory (kept alive by
/// the returned guard).
fn out_dir() -> (Option<tempfile::TempDir>, PathBuf) {
    match std::env::var_os("AMBROTOR_KEEP_PLOTS") {
        Some(dir) => {
            std::fs::create_dir_all(&dir).unwrap();
            (None, PathBuf::from(dir))
        }
        None => {
            let tmp = tempfile::tempdir().unwrap();
            let path = tmp.path().to_path_buf();
            (Some(tmp), path)
        }
    }
}

/// Width and height from the IHDR chunk, after checking the PNG signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.len() > 24, "{path:?} too short");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{path:?} is not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// The SVG text after basic well-formedness checks: one root element, balanced tags.
fn read_svg(path: &Path) -> String {
    let svg = std::fs::read_to_string(path).unwrap();
    let body = svg.trim();
    assert!(
        body.starts_with("<svg") || body.starts_with("<?xml"),
        "{path:?}"
    );
    assert!(body.ends_with("</svg>"), "{path:?}");
    assert_eq!(svg.matches('<').count(), svg.matches('>').count());
    let opened = svg.matches("<text").count();
    assert_eq!(opened, svg.matches("</text>").count());
    assert!(!svg.contains("NaN"), "NaN in {path:?}");
    // Every coordinate attribute holds finite numbers.
    for attr in [
        " x=\"",
        " y=\"",
        " r=\"",
        " points=\"",
        " width=\"",
        " height=\"",
    ] {
        for value in svg.split(attr).skip(1) {
            let value = &value[..value.find('"').unwrap()];
            for number in value.split([' ', ',']).filter(|n| !n.is_empty()) {
                let n: f64 = number
                    .parse()
                    .unwrap_or_else(|_| panic!("{attr}{value} in {path:?}"));
                assert!(n.is_finite(), "{attr}{value} in {path:?}");
            }
        }
    }
    svg
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}

/// Compliance of a single-degree-of-freedom oscillator: magnitude and phase in degrees.
fn sdof(f: &[f64], fn_hz: f64, zeta: f64, k: f64) -> (Vec<f64>, Vec<f64>) {
    f.iter()
        .map(|&fi| {
            let r = fi / fn_hz;
            let (re, im) = (1.0 - r * r, 2.0 * zeta * r);
            (
                (re * re + im * im).sqrt().recip() / k,
                -im.atan2(re).to_degrees(),
            )
        })
        .unzip()
}

fn bode_figure() -> Figure {
    let f = logspace(0.0, 3.5, 400);
    let (mag, phase) = sdof(&f, 120.0, 0.03, 2e7);
    let (mag2, phase2) = sdof(&f, 420.0, 0.08, 5e7);
    Figure::new("Compliance at bearing A")
        .panel(
            Panel::new("", "|G| [m/N]")
                .log_x()
                .log_y()
                .series(Series::new("x → x", f.clone(), mag))
                .series(Series::new("y → y", f.clone(), mag2).style(Style::Dashed)),
        )
        .panel(
            Panel::new("Frequency [Hz]", "Phase [deg]")
                .log_x()
                .y_range(-200.0, 20.0)
                .legend(false)
                .series(Series::new("x → x", f.clone(), phase))
                .series(Series::new("y → y", f, phase2).style(Style::Dashed)),
        )
}

fn campbell_figure() -> Figure {
    let speed: Vec<f64> = (0..=60).map(|i| 500.0 * i as f64).collect();
    let mode = |f0: f64, slope: f64| speed.iter().map(|n| f0 + slope * n).collect::<Vec<_>>();
    let one_x: Vec<f64> = speed.iter().map(|n| n / 60.0).collect();
    let modes = [
        ("1st bending, backward", 95.0, -0.0008),
        ("1st bending, forward", 95.0, 0.0012),
        ("2nd bending, backward", 310.0, -0.0015),
        ("2nd bending, forward", 310.0, 0.0025),
    ];
    let mut panel = Panel::new("Rotor speed [rpm]", "Whirl frequency [Hz]").y_range(0.0, 450.0);
    for (name, f0, slope) in modes {
        panel = panel.series(Series::new(name, speed.clone(), mode(f0, slope)));
        // Crossing with the 1× line: f0 + slope·n = n / 60.
        let n = f0 / (1.0 / 60.0 - slope);
        panel = panel.marker(n, n / 60.0, format!("{n:.0} rpm"));
    }
    panel = panel
        .series(
            Series::new("1× (synchronous)", speed.clone(), one_x)
                .style(Style::Dashed)
                .color(BLACK_INDEX),
        )
        .vline(18000.0, "max. continuous speed")
        .vline(21000.0, "trip speed");
    Figure::new("Campbell diagram").panel(panel)
}

#[test]
fn two_panel_figure_writes_valid_svg_and_png() {
    let (_guard, dir) = out_dir();
    let mut fig = bode_figure();
    let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|t| (-t).exp() * (12.0 * t).sin()).collect();
    fig.panels[1] = Panel::new("Time [s]", "Displacement [µm]")
        .series(Series::new("rotor <A> & sensor", t.clone(), y).style(Style::LinePoints))
        .vline(0.5, "fault")
        .vline(1.5, "recovery")
        .marker(0.13, 0.8, "peak");
    let [svg, png] = fig.save(&dir.join("two_panels")).unwrap();
    assert_eq!(svg, dir.join("two_panels.svg"));
    assert_eq!(png_size(&png), (1000, 700));
    let text = read_svg(&svg);
    for needle in [
        "Compliance at bearing A",
        "|G| [m/N]",
        "Time [s]",
        "Displacement [µm]",
        "x → x",
        "y → y",
        "rotor &lt;A&gt; &amp; sensor",
        "fault",
        "recovery",
        "peak",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
}

#[test]
fn bode_and_campbell_figures_render_at_requested_size() {
    let (_guard, dir) = out_dir();
    // Small figures scale fonts and lines down with the size.
    let [_, png] = bode_figure()
        .size(640, 420)
        .save(&dir.join("bode_small"))
        .unwrap();
    assert_eq!(png_size(&png), (640, 420));
    let [svg, png] = bode_figure().save(&dir.join("bode")).unwrap();
    let text = read_svg(&svg);
    // Decade ticks on the log axes, superscript exponents on the magnitude axis.
    for needle in [
        "\n1000\n",
        "\n10\n",
        "\n10⁻⁸\n",
        "Phase [deg]",
        "Frequency [Hz]",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
    assert_eq!(png_size(&png), (1000, 700));
    let [svg, png] = campbell_figure()
        .size(1200, 800)
        .save(&dir.join("campbell"))
        .unwrap();
    let text = read_svg(&svg);
    for needle in [
        "1× (synchronous)",
        "trip speed",
        "2nd bending, forward",
        " rpm",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
    assert_eq!(png_size(&png), (1200, 800));
}

#[test]
fn bad_data_is_skipped_not_fatal() {
    let (_guard, dir) = out_dir();
    let x: Vec<f64> = (0..50).map(|i| i as f64 - 10.0).collect();
    let gappy: Vec<f64> = x
        .iter()
        .map(|&v| match v as i32 % 7 {
            0 => f64::NAN,
            3 => f64::INFINITY,
            _ => v.sin() + 2.0,
        })
        .collect();
    let fig = Figure::new("Bad data")
        .panel(
            Panel::new("x", "y")
                .log_x()
                .log_y()
                .series(
                    Series::new("gaps and zeros", x.clone(), gappy.clone())
                        .style(Style::LinePoints),
                )
                .series(Series::new("negative", x.clone(), vec![-1.0; x.len()]))
                .series(Series::new("empty", vec![], vec![]))
                .vline(-3.0, "invisible on log x")
                .marker(0.0, 1.0, "invisible marker")
                .marker(f64::NAN, 1.0, "nan marker"),
        )
        .panel(
            Panel::new("x", "y")
                .series(Series::new(
                    "x all missing",
                    vec![f64::NAN; 3],
                    vec![1.0, 2.0, 3.0],
                ))
                .series(Series::new("empty", vec![], vec![])),
        )
        .panel(Panel::new("x", "constant").series(Series::new(
            "flat",
            x.clone(),
            vec![3.0; x.len()],
        )))
        .panel(Panel::new("x", "huge").series(Series::new(
            "huge",
            vec![0.0, 1.0, 2.0],
            vec![1e308, -1e308, f64::MAX],
        )));
    let [svg, png] = fig.save(&dir.join("bad_data")).unwrap();
    let text = read_svg(&svg);
    assert!(text.contains("no finite data"), "empty panel has no note");
    assert!(
        !text.contains("invisible"),
        "off-axis annotations must be skipped"
    );
    assert_eq!(png_size(&png), (1000, 700));
}

#[test]
fn caller_errors_are_reported_with_the_path() {
    let (_guard, dir) = out_dir();
    let stem = dir.join("broken");
    let cases = [
        Figure::new("no panels"),
        Figure::new("tiny").panel(Panel::new("x", "y")).size(10, 10),
        Figure::new("ragged").panel(Panel::new("x", "y").series(Series::new(
            "s",
            vec![1.0, 2.0],
            vec![1.0],
        ))),
        Figure::new("log range").panel(Panel::new("x", "y").log_y().y_range(0.0, 1.0)),
    ];
    for fig in cases {
        let err = fig.save(&stem).unwrap_err();
        assert!(matches!(err, PlotError::InvalidFigure { .. }), "{err}");
        assert!(err.to_string().contains("broken"), "{err}");
    }
    let err = Figure::new("t")
        .panel(Panel::new("x", "y"))
        .save(&dir.join("missing/dir/f"))
        .unwrap_err();
    assert!(matches!(err, PlotError::Render { .. }), "{err}");
    assert!(err.to_string().contains("f.svg"), "{err}");
    assert!(!stem.with_extension("svg").exists());
}

/// A Campbell diagram with a negative damping ratio says UNSTABLE in its title and crosses the
/// unstable points; a stable one does not.
#[test]
fn campbell_flags_negative_damping() {
    use crate::report::figures;
    use crate::study::{BranchCurve, CampbellCurves};
    let branch = |z: f64| BranchCurve {
        label: "1F".into(),
        forward: true,
        rigid: false,
        frequency_hz: vec![100.0, 110.0, 120.0],
        damping_ratio: vec![0.01, z, z],
    };
    let curves = |z: f64| CampbellCurves {
        speeds_hz: vec![0.0, 100.0, 200.0],
        branches: vec![branch(z)],
        critical_speeds: vec![],
    };
    let bad = figures::campbell(&curves(-0.035), "r");
    assert!(bad.title.contains("UNSTABLE on 1F"), "{}", bad.title);
    let crosses = bad.panels[0]
        .series
        .iter()
        .find(|s| s.style == Style::Crosses)
        .unwrap();
    assert_eq!(crosses.x, [100.0, 200.0]);
    let good = figures::campbell(&curves(0.01), "r");
    assert!(!good.title.contains("UNSTABLE"));
    assert!(good.panels[0]
        .series
        .iter()
        .all(|s| s.style != Style::Crosses));
}

/// The closed-loop Campbell diagram draws each controller with its own mark, and the
/// sensitivity plot each ISO zone limit in its own colour with its value in the legend.
#[test]
fn controllers_and_zones_are_told_apart() {
    use crate::report::figures::{self, ClosedLoopCampbell, ControllerModes};
    let m = |label| ControllerModes {
        label,
        points: vec![(0.0, 35.0)],
        smallest_damping: vec![0.1],
    };
    let fig = figures::closed_loop_campbell(
        "t",
        &ClosedLoopCampbell {
            speeds_hz: &[0.0],
            controllers: vec![m("PID"), m("PID + LQ"), m("PID + LQG")],
            f_max_hz: 100.0,
        },
    );
    let styles: Vec<Style> = fig.panels[0].series[..3].iter().map(|s| s.style).collect();
    assert_eq!(styles, [Style::Points, Style::Squares, Style::Crosses]);
    let s = figures::sensitivity("s", "|S|", &[1.0, 10.0], &[("B2_x".into(), vec![1.0, 2.0])]);
    let zones: Vec<_> = s.panels[0].series[1..].iter().collect();
    assert_eq!(zones.len(), 3);
    assert!(zones[0].name.contains("|S| = 3") && zones[2].name.contains("|S| = 5"));
    let colours: Vec<_> = zones.iter().map(|z| z.color).collect();
    assert!(colours[0] != colours[1] && colours[1] != colours[2] && colours[0] != colours[2]);
}
