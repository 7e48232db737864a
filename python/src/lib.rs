//! `ambrotor._native`: the Rust library behind the Python package. A rotor is one
//! [`ambrotor::study::Study`] (`Sync`: shared by the Python threads, each result computed once
//! per set of inputs and kept, so a second `design()` over the same speeds costs nothing); each
//! method asks the study (or the library function the CLI's command calls) and hands its result
//! to Python as Python objects: numbers, lists and dicts built from the library's types
//! (`pythonize` for the serde records, no JSON text in between). `ambrotor/__init__.py` turns
//! them into result objects with numpy arrays. Errors are raised as the exception classes of
//! [`errors`].

use ambrotor::closedloop::SpeedPoint;
use ambrotor::control::ControllerKind;
use ambrotor::fe::{dof, Dof};
use ambrotor::input::{self, RotorSpec};
use ambrotor::modal::ModalOptions;
use ambrotor::plant::PlantKind;
use ambrotor::sim::Scenario;
use ambrotor::study::{SimulationRequest, SimulationStudy, Study};
use errors::{file_error, input_error, study_error};
use faer::MatRef;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pythonize::pythonize;
use std::f64::consts::PI;

mod errors;
mod overrides;
mod sample;
mod study;

/// A serde record of the library as the Python object of the same shape.
fn py_of<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    pythonize(py, v).map_err(|e| errors::raise(errors::Kind::Numerics, "Conversion", e.to_string()))
}

fn rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Real and imaginary parts of complex values.
fn parts(v: &[faer::c64]) -> (Vec<f64>, Vec<f64>) {
    (
        v.iter().map(|c| c.re).collect(),
        v.iter().map(|c| c.im).collect(),
    )
}

/// The controllers named `pid`, `lq`, `lqg` (any case; [`ControllerKind`]'s `FromStr`); another
/// name raises the input error `UnknownController`.
pub(crate) fn controller_kinds(names: &[String]) -> PyResult<Vec<ControllerKind>> {
    names
        .iter()
        .map(|c| c.parse::<ControllerKind>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| input_error(e, "UnknownController"))
}

/// The scenario `"levitation"`, `"unbalance"` (at `speed_hz`) or `"runup"`; another name
/// raises the input error `Scenario`.
fn scenario_of(scenario: &str, speed_hz: Option<f64>) -> PyResult<Scenario> {
    match (scenario, speed_hz) {
        ("levitation", _) => Ok(Scenario::Levitation),
        ("runup", _) => Ok(Scenario::Runup),
        ("unbalance", Some(s)) if s.is_finite() && s >= 0.0 => {
            Ok(Scenario::Unbalance { speed_hz: s })
        }
        ("unbalance", _) => Err(input_error("unbalance needs speed_hz ≥ 0", "Scenario")),
        (other, _) => Err(input_error(
            format!("unknown scenario {other:?} (levitation, unbalance, runup)"),
            "Scenario",
        )),
    }
}

/// The study's time simulation of `scenario` under each controller of `kinds`
/// ([`Study::simulate`], the run `ambrotor simulate` makes: the same request gives the same
/// result); `sample_rate_hz`: None for the loop as built's (`[controller.chain]
/// sample_rate_hz`, else 10 kHz).
pub(crate) fn simulate(
    study: &Study,
    scenario: &str,
    speed_hz: Option<f64>,
    kinds: &[ControllerKind],
    sample_rate_hz: Option<f64>,
) -> PyResult<SimulationStudy> {
    if kinds.is_empty() {
        return Err(input_error(
            "simulate: at least one controller",
            "UnknownController",
        ));
    }
    let req = SimulationRequest {
        sample_rate_hz,
        ..SimulationRequest::new(scenario_of(scenario, speed_hz)?, kinds.to_vec())
    };
    study.simulate(&req, |_, _, _| {}).map_err(study_error)
}

/// A rotor: the study of the validated description, its loop made the loop as built (the
/// file's DSP rate, or the default rate the CLI uses, `control::DEFAULT_SAMPLE_RATE_HZ`).
#[pyclass(module = "ambrotor._native", frozen)]
struct NativeRotor {
    study: Study,
}

fn rotor(spec: RotorSpec) -> NativeRotor {
    NativeRotor {
        study: Study::as_built(spec, false),
    }
}

/// Reads and validates an ambrotor rotor file.
#[pyfunction]
fn from_file(path: &str) -> PyResult<NativeRotor> {
    ambrotor::control::load_rotor(path)
        .map(rotor)
        .map_err(file_error)
}

/// Parses an ambrotor rotor file's text; `name` is the file name used in errors.
#[pyfunction]
#[pyo3(signature = (text, name = "<string>"))]
fn from_toml(text: &str, name: &str) -> PyResult<NativeRotor> {
    ambrotor::control::parse_rotor(text, name)
        .map(rotor)
        .map_err(file_error)
}

/// Reads a rotor file saved by ROSS 3.x.
#[pyfunction]
fn from_ross(path: &str) -> PyResult<NativeRotor> {
    input::load_ross(path).map(rotor).map_err(file_error)
}

fn speed_points<'py>(py: Python<'py>, points: &[SpeedPoint]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "speeds_hz",
        points.iter().map(|p| p.speed_hz).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "max_real",
        points.iter().map(|p| p.max_real).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "stable",
        points.iter().map(|p| p.stable).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

fn modal_options(count: usize) -> ModalOptions {
    ModalOptions { count, basis: None }
}

#[pymethods]
impl NativeRotor {
    /// The rotor file text of the mechanical rotor (materials, shaft, disks, bearings).
    fn to_toml(&self) -> String {
        input::rotor_toml(&self.study.spec)
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (spec, model) = (&self.study.spec, self.study.model());
        let mp = model.mass_properties();
        let d = PyDict::new(py);
        d.set_item("name", &spec.name)?;
        d.set_item("length_m", spec.length())?;
        d.set_item("mass_kg", mp.mass_kg)?;
        d.set_item("cg_z_m", mp.cg_z_m)?;
        d.set_item("diametral_inertia_cg_kg_m2", mp.diametral_inertia_kg_m2)?;
        d.set_item("polar_inertia_kg_m2", mp.polar_inertia_kg_m2)?;
        d.set_item("nodes_z_m", &model.mesh.nodes)?;
        d.set_item("elements", model.elements.len())?;
        d.set_item("dof", model.n_dof())?;
        d.set_item("sections", py_of(py, &spec.sections)?)?;
        d.set_item("materials", py_of(py, &spec.materials)?)?;
        d.set_item("disks", py_of(py, &spec.disks)?)?;
        d.set_item("bearings", py_of(py, &spec.bearings)?)?;
        d.set_item("ambs", py_of(py, &spec.ambs)?)?;
        d.set_item("sensors", py_of(py, &spec.sensors)?)?;
        d.set_item("options", py_of(py, &spec.options)?)?;
        Ok(d)
    }

    /// How many times the study computed each stage (`fe_model`, `modes`, `campbell`, `erom`,
    /// `synthesis`, `design`), and this process's Campbell diagrams, PID tunings, syntheses and
    /// the synthesis's searches (`process_campbell`, `process_design`, `process_synthesis`,
    /// `process_weight_search`, `process_recovery_search`, every caller counted).
    fn computations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.study.computations();
        let p = ambrotor::computations::counts();
        let d = PyDict::new(py);
        for (k, v) in [
            ("fe_model", c.fe_model),
            ("modes", c.modes),
            ("campbell", c.campbell),
            ("erom", c.erom),
            ("synthesis", c.synthesis),
            ("design", c.design),
            ("process_campbell", p.campbell),
            ("process_design", p.design),
            ("process_synthesis", p.synthesis),
            ("process_weight_search", p.weight_search),
            ("process_recovery_search", p.recovery_search),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    fn modes<'py>(
        &self,
        py: Python<'py>,
        speed_hz: f64,
        count: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = py
            .allow_threads(|| self.study.modes(speed_hz, &modal_options(count)))
            .map_err(study_error)?;
        let modes = m
            .modes
            .iter()
            .map(|o| {
                let d = PyDict::new(py);
                d.set_item("frequency_hz", o.frequency_hz)?;
                d.set_item("damping_ratio", o.damping_ratio)?;
                d.set_item("eigenvalue", (o.eigenvalue.re, o.eigenvalue.im))?;
                d.set_item("whirl", py_of(py, &o.whirl)?)?;
                d.set_item("whirl_ratio", o.whirl_ratio)?;
                d.set_item("rigid", o.rigid)?;
                d.set_item("modal_mass", o.modal_mass)?;
                d.set_item("x", parts(&o.x))?;
                d.set_item("y", parts(&o.y))?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let d = PyDict::new(py);
        d.set_item("speed_hz", m.speed_hz)?;
        d.set_item("modes", modes)?;
        d.set_item("rigid_body", py_of(py, &m.rigid_body)?)?;
        d.set_item("basis_size", m.basis_size)?;
        d.set_item("isotropic", m.isotropic)?;
        d.set_item("nodes_z_m", &self.study.model().mesh.nodes)?;
        Ok(d)
    }

    fn campbell<'py>(
        &self,
        py: Python<'py>,
        speeds_hz: Vec<f64>,
        count: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let c = py
            .allow_threads(|| self.study.campbell(&speeds_hz, &modal_options(count), None))
            .map_err(study_error)?;
        py_of(py, &*c)
    }

    fn erom<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let summary = py
            .allow_threads(|| self.study.erom_summary())
            .map_err(study_error)?;
        py_of(py, &summary)
    }

    #[pyo3(signature = (speed_hz, amb = true))]
    fn statespace<'py>(
        &self,
        py: Python<'py>,
        speed_hz: f64,
        amb: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = if amb {
            PlantKind::Amb
        } else {
            PlantKind::Mechanical
        };
        // The radial plant `ambrotor statespace` prints (`Study::plant`, linearised from the
        // multibody equations of the identified EROM).
        let m = py
            .allow_threads(|| self.study.plant(speed_hz, kind, false))
            .map_err(study_error)?;
        let ss = &m.plant;
        let d = PyDict::new(py);
        d.set_item("speed_hz", speed_hz)?;
        d.set_item("amb", amb)?;
        for (k, m) in [("a", ss.a()), ("b", ss.b()), ("c", ss.c()), ("d", ss.d())] {
            d.set_item(k, rows(m))?;
        }
        d.set_item("states", ss.states())?;
        d.set_item("inputs", ss.inputs())?;
        d.set_item("outputs", ss.outputs())?;
        Ok(d)
    }

    /// Receptance of the full FE model from a force at `input = (z, dir)` to the displacement at
    /// `output = (z, dir)` (directions "x" or "y"), at spin `speed_hz`: (re, im) lists.
    fn frf(
        &self,
        py: Python<'_>,
        input: (f64, String),
        output: (f64, String),
        frequencies_hz: Vec<f64>,
        speed_hz: f64,
    ) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let model = self.study.model();
        let at = |z: f64, d: &str| -> PyResult<usize> {
            let node = model.mesh.node_at(z).ok_or_else(|| {
                input_error(
                    format!("z = {z} m is not an FE node (stations of the rotor are)"),
                    "Station",
                )
            })?;
            match d {
                "x" => Ok(dof(node, Dof::X)),
                "y" => Ok(dof(node, Dof::Y)),
                _ => Err(input_error(
                    format!("direction \"{d}\": expected \"x\" or \"y\""),
                    "Direction",
                )),
            }
        };
        let (i, o) = (at(input.0, &input.1)?, at(output.0, &output.1)?);
        let w: Vec<f64> = frequencies_hz.iter().map(|f| 2.0 * PI * f).collect();
        let r = py
            .allow_threads(|| model.receptance(2.0 * PI * speed_hz, i, o, &w))
            .map_err(|e| {
                let v = errors::variant(&format!("{e:?}"));
                errors::raise(errors::Kind::Numerics, &v, e.to_string())
            })?;
        Ok(parts(&r.values))
    }

    #[pyo3(signature = (scenario, controllers, speed_hz = None, sample_rate_hz = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        scenario: String,
        controllers: Vec<String>,
        speed_hz: Option<f64>,
        sample_rate_hz: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kinds = controller_kinds(&controllers)?;
        let r = py
            .allow_threads(|| simulate(&self.study, &scenario, speed_hz, &kinds, sample_rate_hz))?;
        // The document `ambrotor simulate --json` prints, and the default unbalance's note.
        let d = py_of(py, &r)?.downcast_into::<PyDict>()?;
        if let Some(n) = &r.default_unbalance {
            d.set_item("note", n)?;
        }
        Ok(d)
    }

    /// The study's design over `speeds_hz` (computed once per speed grid and kept).
    fn design<'py>(&self, py: Python<'py>, speeds_hz: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        let (d, summary) = py
            .allow_threads(|| {
                let d = self.study.design(&speeds_hz)?;
                Ok((d, self.study.design_summary(&speeds_hz)?))
            })
            .map_err(study_error)?;
        let out = PyDict::new(py);
        out.set_item("gains", &d.synthesis.gains)?;
        out.set_item("gains_tuned", d.synthesis.gains_tuned)?;
        out.set_item("lq_target_speeds_hz", &d.synthesis.critical_speeds_hz)?;
        out.set_item("rigid_modes_hz", &d.analyses.rigid_modes_hz)?;
        out.set_item("pid", speed_points(py, &d.analyses.campbell_pid)?)?;
        out.set_item("lq", speed_points(py, &d.analyses.campbell_lq)?)?;
        out.set_item("lqg", speed_points(py, &d.analyses.campbell_lqg)?)?;
        out.set_item("reductions", py_of(py, &d.analyses.reductions)?)?;
        out.set_item("responses", py_of(py, &d.analyses.responses)?)?;
        out.set_item("sensitivity_pid", &d.analyses.sensitivity_pid)?;
        out.set_item("sensitivity_lq", &d.analyses.sensitivity_lq)?;
        out.set_item("weight_met", d.synthesis.weight.met)?;
        out.set_item("lq_weight_search", py_of(py, &d.synthesis.weight.search)?)?;
        out.set_item("summary", py_of(py, &summary)?)?;
        Ok(out)
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeRotor>()?;
    m.add_function(wrap_pyfunction!(from_file, m)?)?;
    m.add_function(wrap_pyfunction!(from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(from_ross, m)?)?;
    study::register(m)?;
    let py = m.py();
    m.add("AmbrotorError", py.get_type::<errors::AmbrotorError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("RotorFileError", py.get_type::<errors::RotorFileError>())?;
    m.add("DesignError", py.get_type::<errors::DesignError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add("NumericsError", py.get_type::<errors::NumericsError>())?;
    Ok(())
}
