//! Figures of the rotordynamic results: mode shapes (the paper's Fig. 2) and the Campbell diagram
//! with the 1× line and the critical speeds (Fig. 6), the closed-loop figures of the design, the
//! run-up diagram. They draw results ([`crate::study`]'s plain data), never a model.

use super::{Figure, Panel, Series, Style, BLACK_INDEX};
use crate::study::{CampbellCurves, ModeShapes, StationKind};

/// Mode shapes along the rotor, the stations (AMBs, sensors, disks, bearings) marked; several
/// at one z share one line.
pub fn mode_shapes(shapes: &ModeShapes) -> Figure {
    let z = &shapes.z_m;
    let mut panel = Panel::new("z [m]", "translation (normalised)");
    for l in &shapes.lines {
        let style = if l.rigid_body_motion {
            Style::Dashed
        } else {
            Style::Line
        };
        panel = panel
            .series(Series::new(l.label.clone(), z.clone(), l.translation.clone()).style(style));
    }
    let mut marks: Vec<(f64, String)> = Vec::new();
    for st in &shapes.stations {
        let label = match st.kind {
            StationKind::Amb => format!("AMB {}", st.name),
            StationKind::Sensor => format!("sensor {}", st.name),
            StationKind::Disk => format!("disk {}", st.name),
            StationKind::Bearing => format!("bearing {}", st.name),
        };
        match marks.iter_mut().find(|m| (m.0 - st.z_m).abs() < 1e-9) {
            Some(m) => m.1 = format!("{} / {label}", m.1),
            None => marks.push((st.z_m, label)),
        }
    }
    for (z, label) in marks {
        panel = panel.vline(z, label);
    }
    Figure::new(format!(
        "Mode shapes of {} at {} Hz",
        shapes.rotor, shapes.speed_hz
    ))
    .panel(panel.legend(true))
}

/// The Campbell diagram: branches (one colour per mode family, forward solid, backward
/// dashed), the 1× line and the critical speeds marked; points of negative damping (the mode
/// grows: unstable) are crossed and named in the title.
pub fn campbell(c: &CampbellCurves, rotor: &str) -> Figure {
    let s = &c.speeds_hz;
    let panel = Panel::new("spin speed [Hz]", "natural frequency [Hz]");
    let (mut panel, (ux, uy), unstable) = campbell_branches(c, panel);
    panel = panel.series(
        Series::new("1× spin", s.clone(), s.clone())
            .style(Style::Line)
            .color(BLACK_INDEX),
    );
    if !ux.is_empty() {
        panel = panel.series(
            Series::new("UNSTABLE (damping ratio < 0)", ux, uy)
                .style(Style::Crosses)
                .color(BLACK_INDEX),
        );
    }
    for cs in &c.critical_speeds {
        panel = panel.marker(
            cs.speed_hz,
            cs.speed_hz,
            format!("{:.0} Hz ({})", cs.speed_hz, cs.branch),
        );
    }
    // Up to 1.25× the top speed (or the lowest elastic branch): the region where 1× crossings
    // can be; higher branches are clipped (they are in the CSV and JSON).
    let lowest = c
        .branches
        .iter()
        .filter(|b| !b.rigid)
        .filter_map(|b| b.frequency_hz.iter().copied().find(|v| v.is_finite()))
        .fold(f64::INFINITY, f64::min);
    let top = s[s.len() - 1];
    let fmax = if lowest.is_finite() {
        top.max(lowest)
    } else {
        top
    };
    let title = if unstable.is_empty() {
        format!("Campbell diagram of {rotor}")
    } else {
        format!(
            "Campbell diagram of {rotor}: UNSTABLE on {}",
            unstable.join(", ")
        )
    };
    Figure::new(title).panel(
        panel
            .x_range(s[0], s[s.len() - 1])
            .y_range(0.0, 1.25 * fmax)
            .legend(true),
    )
}

/// The branches of a Campbell diagram on `panel` (one colour per mode family, forward solid,
/// backward dashed); returns the panel, the points of negative damping and the branches that
/// have one.
fn campbell_branches(
    c: &CampbellCurves,
    mut panel: Panel,
) -> (Panel, (Vec<f64>, Vec<f64>), Vec<&str>) {
    let s = &c.speeds_hz;
    let mut families: Vec<&str> = Vec::new();
    let (mut ux, mut uy) = (Vec::new(), Vec::new());
    let mut unstable: Vec<&str> = Vec::new();
    for b in &c.branches {
        let family = b.label.trim_end_matches(['F', 'B']);
        let i = families
            .iter()
            .position(|f| *f == family)
            .unwrap_or_else(|| {
                families.push(family);
                families.len() - 1
            });
        let (style, whirl) = if b.forward {
            (Style::Line, "forward")
        } else {
            (Style::Dashed, "backward")
        };
        let kind = if b.rigid { "rigid" } else { "elastic" };
        panel = panel.series(
            Series::new(
                format!("{} {whirl} ({kind})", b.label),
                s.clone(),
                b.frequency_hz.clone(),
            )
            .style(style)
            .color(i % BLACK_INDEX),
        );
        let mut any = false;
        for ((x, f), z) in s.iter().zip(&b.frequency_hz).zip(&b.damping_ratio) {
            if *z < 0.0 && f.is_finite() {
                ux.push(*x);
                uy.push(*f);
                any = true;
            }
        }
        if any {
            unstable.push(&b.label);
        }
    }
    (panel, (ux, uy), unstable)
}

/// Frequency responses of one input-output pair (log-log): one curve per `(label, magnitude,
/// style)` over `hz`.
pub fn frequency_response(
    title: &str,
    y_label: &str,
    hz: &[f64],
    curves: &[(&str, &[f64], Style)],
) -> Figure {
    let mut panel = Panel::new("frequency [Hz]", y_label).log_x().log_y();
    for (i, (label, mag, style)) in curves.iter().enumerate() {
        panel = panel.series(
            Series::new(*label, hz.to_vec(), mag.to_vec())
                .style(*style)
                .color(i),
        );
    }
    Figure::new(title).panel(panel.legend(true))
}

/// One controller's closed-loop modes over spin speed.
pub struct ControllerModes<'a> {
    pub label: &'a str,
    /// `(spin speed, natural frequency)` points, Hz.
    pub points: Vec<(f64, f64)>,
    /// Smallest damping ratio per spin speed.
    pub smallest_damping: Vec<f64>,
}

/// Closed-loop natural frequencies over spin speed, one point set per controller, with the 1×
/// line (up to `f_max_hz`), and the smallest damping ratio per speed below.
pub struct ClosedLoopCampbell<'a> {
    pub speeds_hz: &'a [f64],
    pub controllers: Vec<ControllerModes<'a>>,
    pub f_max_hz: f64,
}

/// The closed-loop Campbell diagram: one mark per controller (filled circles, hollow squares,
/// crosses, so that coinciding modes stay visible), the 1× line; below, the smallest damping
/// ratio per speed with the stability limit ζ = 0, and UNSTABLE in the title when a controller
/// crosses it.
pub fn closed_loop_campbell(title: &str, c: &ClosedLoopCampbell) -> Figure {
    let s = c.speeds_hz.to_vec();
    let mut panel = Panel::new("spin speed [Hz]", "closed-loop natural frequency [Hz]");
    let mut damp = Panel::new("spin speed [Hz]", "smallest damping ratio");
    let marks = [Style::Points, Style::Squares, Style::Crosses];
    let mut unstable = Vec::new();
    for (i, m) in c.controllers.iter().enumerate() {
        let (x, y): (Vec<f64>, Vec<f64>) = m
            .points
            .iter()
            .copied()
            .filter(|p| p.1 < c.f_max_hz)
            .unzip();
        panel = panel.series(
            Series::new(m.label, x, y)
                .style(marks[i % marks.len()])
                .color(i),
        );
        damp = damp.series(Series::new(m.label, s.clone(), m.smallest_damping.clone()).color(i));
        if m.smallest_damping.iter().any(|z| *z < 0.0) {
            unstable.push(m.label);
        }
    }
    panel = panel
        .series(Series::new("1×", s.clone(), s.clone()).color(BLACK_INDEX))
        .y_range(0.0, c.f_max_hz);
    if let (Some(a), Some(b)) = (s.first(), s.last()) {
        damp = damp.series(
            Series::new("stability limit ζ = 0", vec![*a, *b], vec![0.0, 0.0])
                .style(Style::Dashed)
                .color(BLACK_INDEX),
        );
    }
    let title = if unstable.is_empty() {
        title.to_string()
    } else {
        format!("{title}: UNSTABLE with {}", unstable.join(", "))
    };
    Figure::new(title)
        .panel(panel.legend(true))
        .panel(damp.legend(true))
        .size(1000, 900)
}

/// Sensitivity functions `|S|` (one curve per `(axis, values)` over `hz`) with the ISO 14839-3
/// zone limits 3, 4, 5.
pub fn sensitivity(
    title: &str,
    y_label: &str,
    hz: &[f64],
    curves: &[(String, Vec<f64>)],
) -> Figure {
    let mut sp = Panel::new("frequency [Hz]", y_label).log_x();
    for (i, (name, c)) in curves.iter().enumerate() {
        sp = sp.series(Series::new(name.clone(), hz.to_vec(), c.clone()).color(i));
    }
    let (lo, hi) = (
        hz.first().copied().unwrap_or(1.0),
        hz.last().copied().unwrap_or(1.0),
    );
    // The zone limits, each its own colour, and the legend's room above them.
    for (k, (v, name)) in [(3.0, "A/B"), (4.0, "B/C"), (5.0, "C/D")]
        .into_iter()
        .enumerate()
    {
        sp = sp.series(
            Series::new(
                format!("ISO zone limit {name}: |S| = {v}"),
                vec![lo, hi],
                vec![v, v],
            )
            .style(Style::Dashed)
            .color(curves.len() + k),
        );
    }
    let top = curves
        .iter()
        .flat_map(|(_, c)| c.iter().copied())
        .filter(|v| v.is_finite())
        .fold(5.0, f64::max);
    Figure::new(title).panel(sp.y_range(0.0, 1.6 * top).legend(true))
}

/// Bode diagram of a frequency response `h` over `hz`: gain in dB (`gain_label`) and phase.
pub fn bode(title: &str, gain_label: &str, hz: &[f64], h: &[faer::c64]) -> Figure {
    let mag: Vec<f64> = h.iter().map(|v| 20.0 * v.norm().log10()).collect();
    let ph: Vec<f64> = h.iter().map(|v| v.arg().to_degrees()).collect();
    Figure::new(title)
        .panel(
            Panel::new("", gain_label)
                .log_x()
                .series(Series::new("|C|", hz.to_vec(), mag)),
        )
        .panel(
            Panel::new("frequency [Hz]", "phase [deg]")
                .log_x()
                .series(Series::new("arg C", hz.to_vec(), ph)),
        )
        .size(1000, 800)
}

/// The run-up diagram: at each sensor the amplitude envelope (µm) against spin speed, one curve
/// per controller; on each curve its controller's critical speeds inside the run's range (the
/// closed-loop crossings with 1× on the loop as built: forward filled circles, backward hollow
/// squares, a crossing of unknown whirl a cross), and the rotor-only crossings as lines for a
/// rotor on supports.
pub fn runup(r: &crate::study::RunupStudy, rotor: &str) -> Figure {
    let mut fig = Figure::new(format!(
        "{rotor}: run-up {:.0} → {:.0} Hz at {:.0} Hz/s",
        r.start_hz, r.end_hz, r.rate_hz_per_s
    ));
    for k in 0..r.sensors.len() {
        fig = fig.panel(runup_panel(r, k));
    }
    let h = 450 * r.sensors.len().max(1) as u32 + 100;
    fig.size(1000, h)
}

/// The run-up panel of sensor `k` ([`runup`]).
fn runup_panel(r: &crate::study::RunupStudy, k: usize) -> Panel {
    let x_label = if k + 1 == r.sensors.len() {
        "spin speed [Hz]"
    } else {
        ""
    };
    let mut p = Panel::new(x_label, format!("amplitude at {} [µm]", r.sensors[k]));
    // Log amplitude: PID + LQ's micrometres beside a run that left the air gap, which is
    // drawn up to it (the rest is in the CSV).
    let values = || {
        r.runs
            .iter()
            .flat_map(|run| run.envelope_m[k].iter().copied())
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    let top = values().fold(0.0, f64::max);
    let shown = top.min(r.air_gap_m);
    let range = (shown > 0.0).then(|| {
        let lo = values().fold(f64::INFINITY, f64::min).max(1e-3 * shown);
        (1e6 * 0.8 * lo, 1e6 * 1.5 * shown)
    });
    for (i, run) in r.runs.iter().enumerate() {
        let label = run.summary.controller.label_with(&r.law_label);
        let y: Vec<f64> = run.envelope_m[k].iter().map(|v| 1e6 * v).collect();
        p = p.series(
            Series::new(label.as_str(), run.envelope_speed_hz.clone(), y.clone())
                .style(if i == 0 { Style::Line } else { Style::Dashed })
                .color(i),
        );
        for s in crossing_marks(r, run, (&y, range), &label) {
            p = p.series(s.color(i));
        }
    }
    for c in r.rotor_only_in_range() {
        p = p.vline(c, format!("rotor-only critical speed {c:.0} Hz"));
    }
    if let Some((lo, hi)) = range {
        p = p.log_y().y_range(lo, hi);
    }
    if top > r.air_gap_m {
        let (a, b) = (r.start_hz, r.end_hz);
        let gap = 1e6 * r.air_gap_m;
        p = p.series(
            Series::new(
                "AMB air gap (the rotor left it)",
                vec![a, b],
                vec![gap, gap],
            )
            .style(Style::Dashed)
            .color(BLACK_INDEX),
        );
    }
    p.legend(true).legend_below()
}

/// The marks of `run`'s critical speeds in the run's range on its envelope `y` (µm, at the
/// run's bin centres; read by linear interpolation, held inside the axis range `range` of a
/// log axis so that a crossing where the envelope is zero or beyond the gap still shows):
/// one series per whirl (forward, backward, unknown), named after controller `label`.
fn crossing_marks(
    r: &crate::study::RunupStudy,
    run: &crate::study::RunupRun,
    (y, range): (&[f64], Option<(f64, f64)>),
    label: &str,
) -> Vec<Series> {
    use crate::modal::Whirl;
    let x = &run.envelope_speed_hz;
    let at = |c: f64| {
        let v = interpolate(x, y, c);
        match range {
            Some((lo, _)) if v.is_nan() || v < lo => lo,
            Some((_, hi)) if v > hi => hi,
            _ => v,
        }
    };
    let kinds = [
        (Some(Whirl::Forward), "forward", Style::Points),
        (Some(Whirl::Backward), "backward", Style::Squares),
        (None, "rotor-only", Style::Crosses),
    ];
    let mut out = Vec::new();
    for (whirl, name, style) in kinds {
        let xs: Vec<f64> = r
            .crossings_in_range(run)
            .filter(|c| c.whirl == whirl)
            .map(|c| c.speed_hz)
            .collect();
        if xs.is_empty() {
            continue;
        }
        let ys = xs.iter().map(|&c| at(c)).collect();
        let what = if whirl.is_some() {
            format!("{label}: {name} crossing with 1×")
        } else {
            format!("{label}: {name} critical speed")
        };
        out.push(Series::new(what, xs, ys).style(style));
    }
    out
}

/// `y(x)` at `c` by linear interpolation over increasing `x` (the end values beyond them; NaN
/// when empty).
fn interpolate(x: &[f64], y: &[f64], c: f64) -> f64 {
    let k = x.partition_point(|v| *v < c);
    match (k.checked_sub(1), x.get(k)) {
        (None, Some(_)) => y[0],
        (Some(j), None) => y[j],
        (Some(j), Some(&b)) => {
            let a = x[j];
            let t = if b > a { (c - a) / (b - a) } else { 0.0 };
            y[j] + t * (y[k] - y[j])
        }
        (None, None) => f64::NAN,
    }
}
