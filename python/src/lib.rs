//! `ambrotor._native`: the Rust library behind the Python package. Each method is a thin call of
//! one library function (the `lib_*` functions below, so that a change of the library's API is
//! adapted here and nowhere else) whose result crosses to Python as a JSON document (f64 written
//! in shortest round-trip form, so the numbers arrive unchanged); `ambrotor/__init__.py` turns
//! them into result objects with numpy arrays.

use ambrotor::closedloop::{design, Design, SpeedPoint};
use ambrotor::control::LoopAsBuilt;
use ambrotor::erom::Erom;
use ambrotor::fe::{dof, Dof, FeModel};
use ambrotor::input::{self, RotorSpec};
use ambrotor::modal::{Campbell, ModalOptions, Modes};
use ambrotor::plant::{rotor_plant_multibody, PlantKind};
use faer::MatRef;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use serde_json::{json, Value};
use std::f64::consts::PI;

mod overrides;
mod sample;
mod study;

create_exception!(
    _native,
    AmbrotorError,
    PyException,
    "An error of ambrotor (the CLI's text)."
);
create_exception!(
    _native,
    RotorFileError,
    AmbrotorError,
    "An error in a rotor file: `file:line:column: `key`: reason`."
);

fn fail(e: impl std::fmt::Display) -> PyErr {
    AmbrotorError::new_err(e.to_string())
}

fn file_error(e: input::RotorFileError) -> PyErr {
    RotorFileError::new_err(e.to_string())
}

fn rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn cplx(v: &[faer::c64]) -> Value {
    json!({"re": v.iter().map(|c| c.re).collect::<Vec<_>>(), "im": v.iter().map(|c| c.im).collect::<Vec<_>>()})
}

// --- The library calls (the only place that names library functions). ---

fn lib_modes(model: &FeModel, speed_hz: f64, count: usize) -> Result<Modes, String> {
    let opts = ModalOptions { count, basis: None };
    Modes::compute(model, speed_hz, &opts).map_err(|e| e.to_string())
}

fn lib_campbell(model: &FeModel, speeds_hz: &[f64], count: usize) -> Result<Campbell, String> {
    let opts = ModalOptions { count, basis: None };
    Campbell::compute(model, speeds_hz, &opts, None).map_err(|e| e.to_string())
}

fn lib_erom(spec: &RotorSpec, model: &FeModel) -> Result<Erom, String> {
    Erom::identify(spec, model).map_err(|e| e.to_string())
}

fn lib_design(spec: &RotorSpec, model: &FeModel, speeds_hz: &[f64]) -> Result<Design, String> {
    design(spec, model, speeds_hz).map_err(|e| e.to_string())
}

/// The runs of one scenario, one per controller.
pub(crate) struct Runs {
    pub summaries: Vec<(String, ambrotor::sim::Summary)>,
    pub steps: usize,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub critical_speeds_hz: Vec<f64>,
    /// Set when the file has no `[[unbalance]]` and the run took the default (as the CLI does
    /// for every scenario but levitation): what was used.
    pub default_unbalance: Option<String>,
}

/// One time simulation per controller (the library's `Summary`, as `ambrotor simulate --json`);
/// `sample_rate_hz`: None for the file's (`[controller.chain] sample_rate_hz`, else 10 kHz).
pub(crate) fn simulate(
    spec: &RotorSpec,
    model: &FeModel,
    scenario: &str,
    speed_hz: Option<f64>,
    controllers: &[String],
    sample_rate_hz: Option<f64>,
) -> Result<Runs, String> {
    use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation};
    let scenario = match (scenario, speed_hz) {
        ("levitation", _) => Scenario::Levitation,
        ("runup", _) => Scenario::Runup,
        ("unbalance", Some(s)) if s.is_finite() && s >= 0.0 => Scenario::Unbalance { speed_hz: s },
        ("unbalance", _) => return Err("unbalance needs speed_hz ≥ 0".into()),
        (other, _) => {
            return Err(format!(
                "unknown scenario {other:?} (levitation, unbalance, runup)"
            ))
        }
    };
    let mut chain = SignalChain::from_spec(spec).map_err(|e| e.to_string())?;
    if let Some(f) = sample_rate_hz {
        chain = chain.with_sample_rate(f);
    }
    let sample_rate_hz = chain.sample_rate_hz;
    let kinds = controllers
        .iter()
        .map(|c| c.parse::<ControllerKind>().map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, String>>()?;
    // Only the controllers asked for are designed (a PID run designs no LQ or Kalman filter).
    let mut sim =
        Simulation::for_controllers(spec, model, chain, &kinds).map_err(|e| e.to_string())?;
    let default_unbalance = if scenario == Scenario::Levitation {
        None
    } else {
        sim.with_default_unbalance(spec, model)
            .map_err(|e| e.to_string())?
    };
    let opt = sim.options(scenario);
    let mut runs = Runs {
        summaries: Vec::new(),
        steps: 0,
        sample_rate_hz,
        duration_s: opt.duration_s,
        critical_speeds_hz: sim.design.critical_speeds_hz.clone(),
        default_unbalance,
    };
    for (c, &kind) in controllers.iter().zip(&kinds) {
        let mut ctrl = sim.controller(kind).map_err(|e| e.to_string())?;
        let r = sim
            .run(&mut ctrl, &opt, |_, _| {})
            .map_err(|e| e.to_string())?;
        runs.summaries
            .push((c.clone(), sim.summary(kind, &opt, &r)));
        runs.steps = r.steps;
    }
    Ok(runs)
}

fn lib_simulate(
    spec: &RotorSpec,
    model: &FeModel,
    scenario: &str,
    speed_hz: Option<f64>,
    controllers: &[String],
    sample_rate_hz: Option<f64>,
) -> Result<Value, String> {
    let runs = simulate(spec, model, scenario, speed_hz, controllers, sample_rate_hz)?;
    let mut doc = serde_json::Map::new();
    for (c, summary) in &runs.summaries {
        doc.insert(
            c.clone(),
            serde_json::to_value(summary).map_err(|e| e.to_string())?,
        );
    }
    if !runs.summaries.is_empty() {
        doc.insert("steps".into(), json!(runs.steps));
    }
    doc.insert("sample_rate_hz".into(), json!(runs.sample_rate_hz));
    doc.insert("duration_s".into(), json!(runs.duration_s));
    doc.insert("critical_speeds_hz".into(), json!(runs.critical_speeds_hz));
    if let Some(n) = runs.default_unbalance {
        doc.insert("note".into(), json!(n));
    }
    Ok(Value::Object(doc))
}

/// A rotor: the validated description, its loop made the loop as built (the file's DSP rate, or
/// the default rate the CLI uses, `control::DEFAULT_SAMPLE_RATE_HZ`), and its FE model.
#[pyclass(module = "ambrotor._native", frozen)]
struct NativeRotor {
    spec: RotorSpec,
    model: FeModel,
}

fn rotor(mut spec: RotorSpec) -> NativeRotor {
    LoopAsBuilt::apply(&mut spec, false);
    let model = FeModel::new(&spec);
    NativeRotor { spec, model }
}

/// Reads and validates an ambrotor rotor file.
#[pyfunction]
fn from_file(path: &str) -> PyResult<NativeRotor> {
    input::load(path).map(rotor).map_err(file_error)
}

/// Parses an ambrotor rotor file's text; `name` is the file name used in errors.
#[pyfunction]
#[pyo3(signature = (text, name = "<string>"))]
fn from_toml(text: &str, name: &str) -> PyResult<NativeRotor> {
    input::parse_rotor(text, name)
        .map(rotor)
        .map_err(file_error)
}

/// Reads a rotor file saved by ROSS 3.x.
#[pyfunction]
fn from_ross(path: &str) -> PyResult<NativeRotor> {
    input::load_ross(path).map(rotor).map_err(file_error)
}

fn speed_points(points: &[SpeedPoint]) -> Value {
    json!({
        "speeds_hz": points.iter().map(|p| p.speed_hz).collect::<Vec<_>>(),
        "max_real": points.iter().map(|p| p.max_real).collect::<Vec<_>>(),
        "stable": points.iter().map(|p| p.stable).collect::<Vec<_>>(),
    })
}

#[pymethods]
impl NativeRotor {
    /// The rotor file text of the mechanical rotor (materials, shaft, disks, bearings).
    fn to_toml(&self) -> String {
        input::rotor_toml(&self.spec)
    }

    fn info(&self) -> String {
        let mp = self.model.mass_properties();
        json!({
            "name": self.spec.name,
            "length_m": self.spec.length(),
            "mass_kg": mp.mass_kg,
            "cg_z_m": mp.cg_z_m,
            "diametral_inertia_cg_kg_m2": mp.diametral_inertia_kg_m2,
            "polar_inertia_kg_m2": mp.polar_inertia_kg_m2,
            "nodes_z_m": self.model.mesh.nodes,
            "elements": self.model.elements.len(),
            "dof": self.model.n_dof(),
            "sections": self.spec.sections,
            "materials": self.spec.materials,
            "disks": self.spec.disks,
            "bearings": self.spec.bearings,
            "ambs": self.spec.ambs,
            "sensors": self.spec.sensors,
            "options": self.spec.options,
        })
        .to_string()
    }

    fn modes(&self, py: Python<'_>, speed_hz: f64, count: usize) -> PyResult<String> {
        let m = py
            .allow_threads(|| lib_modes(&self.model, speed_hz, count))
            .map_err(fail)?;
        let modes: Vec<Value> = m
            .modes
            .iter()
            .map(|o| {
                json!({
                    "frequency_hz": o.frequency_hz, "damping_ratio": o.damping_ratio,
                    "eigenvalue": [o.eigenvalue.re, o.eigenvalue.im],
                    "whirl": o.whirl, "whirl_ratio": o.whirl_ratio, "rigid": o.rigid,
                    "modal_mass": o.modal_mass, "x": cplx(&o.x), "y": cplx(&o.y),
                })
            })
            .collect();
        Ok(json!({
            "speed_hz": m.speed_hz, "modes": modes, "rigid_body": m.rigid_body,
            "basis_size": m.basis_size, "isotropic": m.isotropic, "nodes_z_m": self.model.mesh.nodes,
        })
        .to_string())
    }

    fn campbell(&self, py: Python<'_>, speeds_hz: Vec<f64>, count: usize) -> PyResult<String> {
        let c = py
            .allow_threads(|| lib_campbell(&self.model, &speeds_hz, count))
            .map_err(fail)?;
        serde_json::to_string(&c).map_err(fail)
    }

    fn erom(&self, py: Python<'_>) -> PyResult<String> {
        let e = py
            .allow_threads(|| lib_erom(&self.spec, &self.model))
            .map_err(fail)?;
        let summary = e.summary().map_err(fail)?;
        serde_json::to_string(&summary).map_err(fail)
    }

    #[pyo3(signature = (speed_hz, amb = true))]
    fn statespace(&self, py: Python<'_>, speed_hz: f64, amb: bool) -> PyResult<String> {
        let kind = if amb {
            PlantKind::Amb
        } else {
            PlantKind::Mechanical
        };
        let ss = py.allow_threads(|| {
            let e = lib_erom(&self.spec, &self.model)?;
            rotor_plant_multibody(&e, &self.spec, 2.0 * PI * speed_hz, kind)
                .map_err(|e| e.to_string())
        });
        let ss = ss.map_err(fail)?;
        Ok(json!({
            "speed_hz": speed_hz, "amb": amb,
            "a": rows(ss.a()), "b": rows(ss.b()), "c": rows(ss.c()), "d": rows(ss.d()),
            "states": ss.states(), "inputs": ss.inputs(), "outputs": ss.outputs(),
        })
        .to_string())
    }

    /// Receptance of the full FE model from a force at `input = (z, dir)` to the displacement at
    /// `output = (z, dir)` (directions "x" or "y"), at spin `speed_hz`.
    fn frf(
        &self,
        py: Python<'_>,
        input: (f64, String),
        output: (f64, String),
        frequencies_hz: Vec<f64>,
        speed_hz: f64,
    ) -> PyResult<String> {
        let at = |z: f64, d: &str| -> PyResult<usize> {
            let node = self.model.mesh.node_at(z).ok_or_else(|| {
                fail(format!(
                    "z = {z} m is not an FE node (stations of the rotor are)"
                ))
            })?;
            match d {
                "x" => Ok(dof(node, Dof::X)),
                "y" => Ok(dof(node, Dof::Y)),
                _ => Err(fail(format!("direction \"{d}\": expected \"x\" or \"y\""))),
            }
        };
        let (i, o) = (at(input.0, &input.1)?, at(output.0, &output.1)?);
        let w: Vec<f64> = frequencies_hz.iter().map(|f| 2.0 * PI * f).collect();
        let r = py
            .allow_threads(|| self.model.receptance(2.0 * PI * speed_hz, i, o, &w))
            .map_err(fail)?;
        let re: Vec<f64> = r.values.iter().map(|v| v.re).collect();
        let im: Vec<f64> = r.values.iter().map(|v| v.im).collect();
        Ok(
            json!({"frequency_hz": frequencies_hz, "re": re, "im": im, "speed_hz": speed_hz})
                .to_string(),
        )
    }

    #[pyo3(signature = (scenario, controllers, speed_hz = None, sample_rate_hz = None))]
    fn simulate(
        &self,
        py: Python<'_>,
        scenario: String,
        controllers: Vec<String>,
        speed_hz: Option<f64>,
        sample_rate_hz: Option<f64>,
    ) -> PyResult<String> {
        let v = py
            .allow_threads(|| {
                lib_simulate(
                    &self.spec,
                    &self.model,
                    &scenario,
                    speed_hz,
                    &controllers,
                    sample_rate_hz,
                )
            })
            .map_err(fail)?;
        Ok(v.to_string())
    }

    fn design(&self, py: Python<'_>, speeds_hz: Vec<f64>) -> PyResult<String> {
        let d = py
            .allow_threads(|| lib_design(&self.spec, &self.model, &speeds_hz))
            .map_err(fail)?;
        Ok(json!({
            "gains": d.gains, "gains_tuned": d.gains_tuned,
            "critical_speeds_hz": d.critical_speeds_hz, "rigid_modes_hz": d.rigid_modes_hz,
            "pid": speed_points(&d.campbell_pid), "lq": speed_points(&d.campbell_lq),
            "lqg": speed_points(&d.campbell_lqg), "reductions": d.reductions,
            "responses": d.responses, "sensitivity_pid": d.sensitivity_pid,
            "sensitivity_lq": d.sensitivity_lq, "weight_met": d.weight.met,
            "lq_weight_search": d.weight.search,
        })
        .to_string())
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeRotor>()?;
    m.add_function(wrap_pyfunction!(from_file, m)?)?;
    m.add_function(wrap_pyfunction!(from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(from_ross, m)?)?;
    study::register(m)?;
    m.add("AmbrotorError", m.py().get_type::<AmbrotorError>())?;
    m.add("RotorFileError", m.py().get_type::<RotorFileError>())?;
    Ok(())
}
