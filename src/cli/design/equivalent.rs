//! The rotor on its AMBs' equivalent bearings in `ambrotor design`: the model of the paper's
//! Fig. 4-5 (`closedloop::equivalent`), twice: with the loop's rigid frequencies and light
//! damping (the EROM's modal damping ratio: the paper's §4 model, before any controller), and
//! with the loop's own rigid damping (which shows why the closed loop has no 35 Hz peak). Their
//! coefficients as table rows and JSON, their responses drawn beside the closed loop's.

use ambrotor::closedloop::equivalent::{peaks_hz, EquivalentBearings};
use ambrotor::closedloop::{Design, ResponseKind};
use ambrotor::erom::LinearErom;
use ambrotor::report::{format_table, Cell};
use ambrotor::study::Study;
use serde_json::{json, Map, Value};

/// The fitted bearings and, per reference speed, `(speed_hz, |H| in m/N)`.
type Fitted = (EquivalentBearings, Vec<(f64, Vec<f64>)>);

/// One set of fitted bearings and, per reference response speed, `|H|` (m/N) over that
/// response's frequency grid.
pub struct EquivalentSet {
    /// JSON key and legend label.
    pub key: &'static str,
    pub label: String,
    pub fit: Result<Fitted, String>,
}

/// The z of the signal `f_<AMB>_x` or `<sensor>_x` of the rotor file.
fn station(study: &Study, signal: &str) -> Option<f64> {
    let name = signal.strip_suffix("_x")?;
    match name.strip_prefix("f_") {
        Some(amb) => study.spec.ambs.iter().find(|a| a.name == amb).map(|a| a.z),
        None => study
            .spec
            .sensors
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.z),
    }
}

fn fit(
    study: &Study,
    d: &Design,
    lin: &LinearErom,
    damping_ratio: Option<f64>,
) -> Result<Fitted, String> {
    let b = EquivalentBearings::of_design(d, lin, &study.spec, damping_ratio)
        .map_err(|e| e.to_string())?;
    let mut curves = Vec::new();
    for r in d
        .responses
        .iter()
        .filter(|r| r.kind == ResponseKind::Reference)
    {
        let (Some(zi), Some(zo)) = (station(study, &r.input), station(study, &r.output)) else {
            continue;
        };
        let h = b
            .response(lin, &study.spec, r.speed_hz, zi, zo, &r.frequency_hz)
            .map_err(|e| e.to_string())?;
        curves.push((r.speed_hz, h));
    }
    Ok((b, curves))
}

/// Both sets (empty when the rotor has no EROM).
pub fn equivalent(study: &Study, d: &Design) -> Vec<EquivalentSet> {
    let Ok(erom) = study.erom() else {
        return Vec::new();
    };
    let lin = LinearErom::new(erom);
    let light = study.spec.erom.damping_ratio.max(1e-3);
    vec![
        EquivalentSet {
            key: "light_damping",
            label: format!("rotor on springs, ζ {light} (Fig. 4-5 model)"),
            fit: fit(study, d, &lin, Some(light)),
        },
        EquivalentSet {
            key: "loop_damping",
            label: "rotor on spring-dampers, the loop's ζ".into(),
            fit: fit(study, d, &lin, None),
        },
    ]
}

/// The curve of a set at a speed.
pub fn curve(set: &EquivalentSet, speed_hz: f64) -> Option<&[f64]> {
    let (_, curves) = set.fit.as_ref().ok()?;
    curves
        .iter()
        .find(|c| c.0 == speed_hz)
        .map(|c| c.1.as_slice())
}

fn peaks(d: &Design, speed: f64, h: &[f64]) -> Vec<f64> {
    d.responses
        .iter()
        .find(|r| r.speed_hz == speed)
        .map(|r| peaks_hz(&r.frequency_hz, h))
        .unwrap_or_default()
}

/// The table of the coefficients and the response peaks.
pub fn text(sets: &[EquivalentSet], d: &Design) -> String {
    let mut t = String::new();
    for set in sets {
        let (b, curves) = match &set.fit {
            Ok(v) => v,
            Err(why) => {
                t += &format!("\n{}: none ({why})\n", set.label);
                continue;
            }
        };
        t += &format!(
            "\n{} (supports at the AMBs against their sensors, fitted to the rigid poles {}; pole error {:.1e}):\n",
            set.label,
            b.rigid_modes
                .iter()
                .map(|m| format!("{:.2} Hz ζ {:.3}", m.frequency_hz, m.damping_ratio))
                .collect::<Vec<_>>()
                .join(", "),
            b.pole_error
        );
        let rows: Vec<Vec<Cell>> = (0..b.names.len())
            .map(|j| {
                vec![
                    Cell::Text(b.names[j].clone()),
                    Cell::Float(b.stiffness_n_m[j]),
                    Cell::Float(b.damping_n_s_m[j]),
                ]
            })
            .collect();
        t += &format_table(&["AMB", "stiffness [N/m]", "damping [N s/m]"], &rows);
        for (speed, h) in curves {
            let p: Vec<String> = peaks(d, *speed, h)
                .iter()
                .map(|f| format!("{f:.1}"))
                .collect();
            t += &format!("response peaks at {speed} Hz spin: {} Hz\n", p.join(", "));
        }
    }
    t
}

/// `equivalent_bearings` of the design JSON: per set its coefficients and response peaks.
pub fn to_json(sets: &[EquivalentSet], d: &Design) -> Value {
    let mut out = Map::new();
    for set in sets {
        let v = match &set.fit {
            Err(why) => json!({ "error": why }),
            Ok((b, curves)) => {
                let responses: Vec<Value> = curves
                    .iter()
                    .map(|(speed, h)| json!({ "speed_hz": speed, "peaks_hz": peaks(d, *speed, h) }))
                    .collect();
                let mut v = serde_json::to_value(b).unwrap_or(Value::Null);
                if let Some(m) = v.as_object_mut() {
                    m.insert("responses".into(), Value::Array(responses));
                }
                v
            }
        };
        out.insert(set.key.into(), v);
    }
    Value::Object(out)
}
