//! Results of a study in the form the front ends format: real mode shapes along the rotor with
//! its stations, and the Campbell diagram's branches as curves. Plain data, `Serialize`; the
//! figures of [`crate::report::figures`] draw them without knowing the FE model.

use crate::fe::FeModel;
use crate::modal::{Campbell, Modes, Whirl};
use faer::c64;
use serde::Serialize;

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

/// What sits at a station of the rotor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StationKind {
    Amb,
    Sensor,
    Disk,
    Bearing,
}

/// A named station along the rotor.
#[derive(Clone, Debug, Serialize)]
pub struct StationMark {
    pub z_m: f64,
    pub kind: StationKind,
    pub name: String,
}

/// One real shape along the rotor (translation, normalised to a largest value of 1).
#[derive(Clone, Debug, Serialize)]
pub struct ShapeLine {
    pub label: String,
    /// 0 for a rigid-body motion of a free rotor.
    pub frequency_hz: f64,
    pub rigid_body_motion: bool,
    pub translation: Vec<f64>,
}

/// Mode shapes at one speed: each distinct mode once (a forward/backward pair of equal
/// frequency is one line), the rigid-body motions of a free rotor, and the stations.
#[derive(Clone, Debug, Serialize)]
pub struct ModeShapes {
    pub rotor: String,
    pub speed_hz: f64,
    pub z_m: Vec<f64>,
    pub lines: Vec<ShapeLine>,
    pub stations: Vec<StationMark>,
}

impl ModeShapes {
    pub fn new(model: &FeModel, modes: &Modes) -> ModeShapes {
        let z = model.mesh.nodes.clone();
        let mp = model.mass_properties();
        let mut lines = Vec::new();
        for r in &modes.rigid_body {
            let y: Vec<f64> = if r.kind == crate::modal::RigidBodyKind::Translation {
                vec![1.0; z.len()]
            } else {
                let span = z
                    .iter()
                    .map(|v| (v - mp.cg_z_m).abs())
                    .fold(0.0, f64::max)
                    .max(1e-300);
                z.iter().map(|v| (v - mp.cg_z_m) / span).collect()
            };
            lines.push(ShapeLine {
                label: format!("rigid body: {}, 0 Hz", r.kind),
                frequency_hz: 0.0,
                rigid_body_motion: true,
                translation: y,
            });
        }
        let mut last: Option<f64> = None;
        for (i, m) in modes.modes.iter().enumerate() {
            if last.is_some_and(|f| (m.frequency_hz - f).abs() <= 1e-6 * f.abs().max(1e-9)) {
                continue;
            }
            last = Some(m.frequency_hz);
            let (xr, yr) = real_shape(&m.x, &m.y);
            // A circular mode has equal x and y amplitudes: draw the larger.
            let sum = |v: &[f64]| v.iter().map(|a| a.abs()).sum::<f64>();
            let shape = if sum(&xr) >= sum(&yr) { xr } else { yr };
            let kind = if m.rigid { "rigid" } else { "elastic" };
            let whirl = if modes.speed_hz == 0.0 {
                String::new()
            } else {
                format!(", {}", m.whirl)
            };
            lines.push(ShapeLine {
                label: format!("mode {}: {:.1} Hz ({kind}{whirl})", i + 1, m.frequency_hz),
                frequency_hz: m.frequency_hz,
                rigid_body_motion: false,
                translation: shape,
            });
        }
        let mut stations: Vec<StationMark> = Vec::new();
        let mut add = |z_m: f64, kind, name: &str| {
            stations.push(StationMark {
                z_m,
                kind,
                name: name.to_string(),
            })
        };
        for (_, a) in &model.ambs {
            add(a.z, StationKind::Amb, &a.name);
        }
        for (_, s) in &model.sensors {
            add(s.z, StationKind::Sensor, &s.name);
        }
        for (_, d) in &model.disks {
            add(d.z, StationKind::Disk, &d.name);
        }
        for b in &model.bearings {
            add(b.bearing.z, StationKind::Bearing, &b.bearing.name);
        }
        ModeShapes {
            rotor: model.name.clone(),
            speed_hz: modes.speed_hz,
            z_m: z,
            lines,
            stations,
        }
    }
}

/// One branch of a Campbell diagram as a curve over the speeds.
#[derive(Clone, Debug, Serialize)]
pub struct BranchCurve {
    pub label: String,
    pub forward: bool,
    pub rigid: bool,
    pub frequency_hz: Vec<f64>,
    pub damping_ratio: Vec<f64>,
}

/// A 1× crossing.
#[derive(Clone, Debug, Serialize)]
pub struct CriticalMark {
    pub speed_hz: f64,
    pub branch: String,
}

/// A Campbell diagram as curves.
#[derive(Clone, Debug, Serialize)]
pub struct CampbellCurves {
    pub speeds_hz: Vec<f64>,
    pub branches: Vec<BranchCurve>,
    pub critical_speeds: Vec<CriticalMark>,
}

impl From<&Campbell> for CampbellCurves {
    fn from(c: &Campbell) -> Self {
        CampbellCurves {
            speeds_hz: c.speeds_hz.clone(),
            branches: c
                .branches
                .iter()
                .map(|b| BranchCurve {
                    label: b.label.clone(),
                    forward: b.whirl == Whirl::Forward,
                    rigid: b.rigid,
                    frequency_hz: b.frequency_hz.clone(),
                    damping_ratio: b.damping_ratio.clone(),
                })
                .collect(),
            critical_speeds: c
                .critical_speeds
                .iter()
                .map(|s| CriticalMark {
                    speed_hz: s.speed_hz,
                    branch: s.branch.clone(),
                })
                .collect(),
        }
    }
}
