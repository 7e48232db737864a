//! Orbit figures: equal scale on x and y (a circle is drawn as a circle, to a pixel) and no
//! line drawn past a panel's frame, read back from the SVG the renderer writes.

use ambrotor::report::{Figure, Panel, Series};

/// The points of every `<polyline>` of `svg` stroked in `colour` (`#RRGGBB`).
fn polylines(svg: &str, colour: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline")
        .skip(1)
        .filter(|p| p.contains(&format!("stroke=\"{colour}\"")))
        .map(|p| &p[..p.find('>').unwrap_or(p.len())])
        .map(|p| {
            let pts = p.split("points=\"").nth(1).expect("points");
            pts[..pts.find('"').expect("end")]
                .split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').expect("x,y");
                    (x.parse().expect("x"), y.parse().expect("y"))
                })
                .collect()
        })
        .collect()
}

/// The frames of the panels: the black, unfilled, opaque rectangles (x0, y0, x1, y1).
fn frames(svg: &str) -> Vec<(f64, f64, f64, f64)> {
    let attr = |r: &str, k: &str| -> f64 {
        let v = r.split(&format!(" {k}=\"")).nth(1).expect("attr");
        v[..v.find('"').expect("end")].parse().expect("number")
    };
    svg.split("<rect")
        .skip(1)
        .map(|r| &r[..r.find('>').unwrap_or(r.len())])
        .filter(|r| r.contains("fill=\"none\" stroke=\"#000000\"") && r.contains("opacity=\"1\""))
        .map(|r| {
            let (x, y) = (attr(r, "x"), attr(r, "y"));
            (x, y, x + attr(r, "width"), y + attr(r, "height"))
        })
        .collect()
}

/// Width and height of the box around `line`, px.
fn extent(line: &[(f64, f64)]) -> (f64, f64) {
    let span = |k: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = line
            .iter()
            .map(k)
            .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        hi - lo
    };
    (span(|p| p.0), span(|p| p.1))
}

fn circle(c: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    (0..=n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            (c * a.cos(), c * a.sin())
        })
        .unzip()
}

#[test]
fn equal_scale_panels_draw_a_circle_as_a_circle_and_clip_at_the_frame() {
    let dir = std::env::temp_dir().join(format!("ambrotor_figure_orbit_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let c = 2.5e-4;
    let (cx, cy) = circle(c, 720);
    // A wide figure with the panels stacked (the shape that drew ellipses), a fixed range on
    // one panel and an automatic one on the other, and a line to a point far beyond the range.
    let orbit = |fixed: bool| {
        let mut p = Panel::new("x [m]", "y [m]")
            .equal_scale()
            .series(Series::new("circle", cx.clone(), cy.clone()).color(0))
            .series(Series::new("escape", vec![0.0, 40.0 * c], vec![0.0, 3.0 * c]).color(1));
        if fixed {
            p = p.x_range(-1.3 * c, 1.3 * c).y_range(-1.3 * c, 1.3 * c);
        }
        p
    };
    for (columns, stem) in [(1, "stacked"), (2, "side")] {
        let fig = Figure::new("orbits")
            .panel(orbit(true))
            .panel(orbit(true))
            .columns(columns);
        let [svg, _] = fig.save(&dir.join(stem)).expect("saved");
        let svg = std::fs::read_to_string(svg).expect("svg");
        let frames = frames(&svg);
        assert_eq!(frames.len(), 2, "{stem}");
        // (the legend's sample line has two points)
        let circles: Vec<_> = polylines(&svg, "#0072B2")
            .into_iter()
            .filter(|l| l.len() > 10)
            .collect();
        assert_eq!(circles.len(), 2, "{stem}");
        for line in &circles {
            let (w, h) = extent(line);
            // Pixel coordinates are integers: equal to 2 px over a diameter of a few hundred.
            assert!((w - h).abs() <= 2.0 && w > 100.0, "{stem}: {w} × {h} px");
        }
        // The escaping line ends at the frame it crosses.
        let escapes = polylines(&svg, "#D55E00");
        assert!(!escapes.is_empty(), "{stem}");
        for p in escapes.iter().flatten() {
            assert!(
                frames.iter().any(|f| p.0 >= f.0 - 1.0
                    && p.0 <= f.2 + 1.0
                    && p.1 >= f.1 - 1.0
                    && p.1 <= f.3 + 1.0),
                "{stem}: {p:?} outside {frames:?}"
            );
        }
    }
    // The automatic range: the square follows the data.
    let fig = Figure::new("orbit").panel(orbit(false).legend(false));
    let [svg, _] = fig.save(&dir.join("auto")).expect("saved");
    let svg = std::fs::read_to_string(svg).expect("svg");
    let (w, h) = extent(&polylines(&svg, "#0072B2")[0]);
    assert!((w - h).abs() <= 2.0, "{w} × {h}");
    let _ = std::fs::remove_dir_all(&dir);
}
