//! Figures of the rotordynamic results: mode shapes (the paper's Fig. 2) and the Campbell diagram
//! with the 1× line and the critical speeds (Fig. 6).

use super::{Figure, Panel, Series, Style, BLACK_INDEX};
use crate::fe::FeModel;
use crate::modal::{Campbell, Modes, Whirl};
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
        let y: Vec<f64> = if r.kind == "translation" {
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
