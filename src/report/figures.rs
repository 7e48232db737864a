//! Figures of the rotordynamic results: mode shapes (the paper's Fig. 2) and the Campbell diagram
//! with the 1× line and the critical speeds (Fig. 6).

use super::{Figure, Panel, Series, Style, BLACK_INDEX};
use crate::fe::FeModel;
use crate::modal::{Campbell, Modes, RigidBodyKind, Whirl};
use faer::c64;

/// A complex shape turned real: rotated so that its largest translation is real and positive.
pub fn real_shape(x: &[c64], y: &[c64]) -> (Vec<f64>, Vec<f64>) {
    let k = (0..x.len()).max_by(|&a, &b| {
        (x[a].norm_sqr() + y[a].norm_sqr()).total_cmp(&(x[b].norm_sqr() + y[b].norm_sqr()))
    });
    let Some(k) = k else {
        return (vec![], vec![]);
    };
    let pivot = if x[k].norm() >= y[k].norm() {
        x[k]
    } else {
        y[k]
    };
    let rot = if pivot.norm() > 0.0 {
        pivot.conj() / pivot.norm()
    } else {
        c64::new(1.0, 0.0)
    };
    (
        x.iter().map(|v| (v * rot).re).collect(),
        y.iter().map(|v| (v * rot).re).collect(),
    )
}

/// Mode shapes along the rotor: translation of each distinct mode (a forward/backward pair of
/// equal frequency is drawn once), and the rigid-body motions of a free rotor.
pub fn mode_shapes(model: &FeModel, modes: &Modes) -> Figure {
    let z = model.mesh.nodes.clone();
    let mp = model.mass_properties();
    let mut panel = Panel::new("z [m]", "translation (normalised)");
    for r in &modes.rigid_body {
        let y: Vec<f64> = if r.kind == RigidBodyKind::Translation {
            vec![1.0; z.len()]
        } else {
            let span = z
                .iter()
                .map(|v| (v - mp.cg_z).abs())
                .fold(0.0, f64::max)
                .max(1e-300);
            z.iter().map(|v| (v - mp.cg_z) / span).collect()
        };
        panel = panel.series(
            Series::new(format!("rigid body: {}, 0 Hz", r.kind), z.clone(), y).style(Style::Dashed),
        );
    }
    let mut last: Option<f64> = None;
    for (i, m) in modes.modes.iter().enumerate() {
        if last.is_some_and(|f| (m.frequency_hz - f).abs() <= 1e-6 * f.abs().max(1e-9)) {
            continue;
        }
        last = Some(m.frequency_hz);
        let (xr, yr) = real_shape(&m.x, &m.y);
        // A circular mode has equal x and y amplitudes: draw the larger (x after the rotation).
        let shape =
            if xr.iter().map(|v| v.abs()).sum::<f64>() >= yr.iter().map(|v| v.abs()).sum::<f64>() {
                xr
            } else {
                yr
            };
        let kind = if m.rigid { "rigid" } else { "elastic" };
        let whirl = if modes.speed_hz == 0.0 {
            String::new()
        } else {
            format!(", {}", m.whirl)
        };
        panel = panel.series(Series::new(
            format!("mode {}: {:.1} Hz ({kind}{whirl})", i + 1, m.frequency_hz),
            z.clone(),
            shape,
        ));
    }
    // Stations marked: AMBs, sensors, disks, bearings; several at one z share one line.
    let mut marks: Vec<(f64, String)> = Vec::new();
    let named = model
        .ambs
        .iter()
        .map(|(_, a)| (a.z, format!("AMB {}", a.name)))
        .chain(
            model
                .sensors
                .iter()
                .map(|(_, s)| (s.z, format!("sensor {}", s.name))),
        )
        .chain(model.disks.iter().map(|(_, d)| (d.z, d.name.clone())))
        .chain(
            model
                .bearings
                .iter()
                .map(|b| (b.bearing.z, format!("bearing {}", b.bearing.name))),
        );
    for (z, label) in named {
        match marks.iter_mut().find(|m| (m.0 - z).abs() < 1e-9) {
            Some(m) => m.1 = format!("{} / {label}", m.1),
            None => marks.push((z, label)),
        }
    }
    for (z, label) in marks {
        panel = panel.vline(z, label);
    }
    Figure::new(format!(
        "Mode shapes of {} at {} Hz",
        model.name, modes.speed_hz
    ))
    .panel(panel.legend(true))
}

/// The Campbell diagram: branches (forward solid, backward dashed), the 1× line and the critical
/// speeds marked.
pub fn campbell(c: &Campbell, rotor: &str) -> Figure {
    let s = &c.speeds_hz;
    let mut panel = Panel::new("spin speed [Hz]", "natural frequency [Hz]");
    // One colour per mode family (the label without its F/B suffix): forward solid, backward
    // dashed in the same colour.
    let mut families: Vec<&str> = Vec::new();
    for b in c.branches.iter() {
        let family = b.label.trim_end_matches(['F', 'B']);
        let i = families
            .iter()
            .position(|f| *f == family)
            .unwrap_or_else(|| {
                families.push(family);
                families.len() - 1
            });
        let style = if b.whirl == Whirl::Forward {
            Style::Line
        } else {
            Style::Dashed
        };
        let kind = if b.rigid { "rigid" } else { "elastic" };
        panel = panel.series(
            Series::new(
                format!("{} {} ({kind})", b.label, b.whirl),
                s.clone(),
                b.frequency_hz.clone(),
            )
            .style(style)
            .color(i % BLACK_INDEX),
        );
    }
    panel = panel.series(
        Series::new("1× spin", s.clone(), s.clone())
            .style(Style::Line)
            .color(BLACK_INDEX),
    );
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
    Figure::new(format!("Campbell diagram of {rotor}")).panel(
        panel
            .x_range(s[0], s[s.len() - 1])
            .y_range(0.0, 1.25 * fmax)
            .legend(true),
    )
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

/// The closed-loop Campbell diagram (Fig. 8).
pub fn closed_loop_campbell(title: &str, c: &ClosedLoopCampbell) -> Figure {
    let s = c.speeds_hz.to_vec();
    let mut panel = Panel::new("spin speed [Hz]", "closed-loop natural frequency [Hz]");
    let mut damp = Panel::new("spin speed [Hz]", "smallest damping ratio");
    for (i, m) in c.controllers.iter().enumerate() {
        let (x, y): (Vec<f64>, Vec<f64>) = m
            .points
            .iter()
            .copied()
            .filter(|p| p.1 < c.f_max_hz)
            .unzip();
        panel = panel.series(Series::new(m.label, x, y).style(Style::Points).color(i));
        damp = damp.series(Series::new(m.label, s.clone(), m.smallest_damping.clone()).color(i));
    }
    panel = panel
        .series(Series::new("1×", s.clone(), s.clone()).color(BLACK_INDEX))
        .y_range(0.0, c.f_max_hz);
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
    for (v, name) in [(3.0, "A/B"), (4.0, "B/C"), (5.0, "C/D")] {
        sp = sp.series(
            Series::new(format!("zone {name}"), vec![lo, hi], vec![v, v])
                .style(Style::Dashed)
                .color(BLACK_INDEX),
        );
    }
    Figure::new(title).panel(sp.legend(true))
}

/// Bode diagram of a frequency response `h` over `hz`: gain in dB (`gain_label`) and phase.
pub fn bode(title: &str, gain_label: &str, hz: &[f64], h: &[c64]) -> Figure {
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
