//! The rotor file as written: serde structures that keep the position of every value, so that
//! validation (`validate.rs`) can point at the line of a bad one. Unknown keys are refused.

use serde::Deserialize;
use toml::Spanned;

pub(crate) type S<T> = Spanned<T>;
/// A matrix as rows of numbers, every value with its position.
pub(crate) type RawMatrix = S<Vec<S<Vec<S<f64>>>>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFile {
    pub rotor: Option<RawRotor>,
    pub model: Option<RawModel>,
    #[serde(default)]
    pub material: Vec<S<RawMaterial>>,
    #[serde(default)]
    pub shaft: Vec<S<RawShaft>>,
    #[serde(default)]
    pub disk: Vec<S<RawDisk>>,
    #[serde(default)]
    pub bearing: Vec<S<RawBearing>>,
    #[serde(default)]
    pub amb: Vec<S<RawAmb>>,
    #[serde(default)]
    pub sensor: Vec<S<RawSensor>>,
    pub erom: Option<S<RawErom>>,
    pub controller: Option<RawController>,
    pub thrust: Option<S<RawThrust>>,
    pub operating: Option<S<super::operating::RawOperating>>,
    #[serde(default)]
    pub backup_bearing: Vec<S<super::sim::RawBackupBearing>>,
    #[serde(default)]
    pub unbalance: Vec<S<super::sim::RawUnbalance>>,
    pub runup: Option<S<super::sim::RawRunup>>,
    #[serde(default)]
    pub impeller: Vec<S<super::impeller::RawImpeller>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawThrust {
    pub current_gain: S<f64>,
    pub negative_stiffness: S<f64>,
    pub kp: S<f64>,
    pub kd: S<f64>,
    pub mass: Option<S<f64>>,
    pub derivative_filter_hz: Option<S<f64>>,
    pub air_gap: Option<S<f64>>,
    pub bias_current: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawController {
    pub pid: Option<RawPid>,
    pub filter: Option<RawFilter>,
    pub lq: Option<RawLq>,
    pub design: Option<RawDesign>,
    // The radial law, its chain and per-AMB overrides: validated in `controller.rs`.
    pub kind: Option<S<String>>,
    pub kp: Option<S<f64>>,
    pub ki: Option<S<f64>>,
    pub kd: Option<S<f64>>,
    pub derivative_filter_hz: Option<S<f64>>,
    pub numerator: Option<S<Vec<S<f64>>>>,
    pub denominator: Option<S<Vec<S<f64>>>>,
    pub gain: Option<S<f64>>,
    pub a: Option<RawMatrix>,
    pub b: Option<S<Vec<S<f64>>>>,
    pub c: Option<S<Vec<S<f64>>>>,
    pub d: Option<S<f64>>,
    pub chain: Option<super::controller::RawChain>,
    pub unbalance_rejection: Option<super::rejection::RawRejection>,
    pub notch_filter: Option<Vec<S<super::notch_filter::RawNotchFilter>>>,
    pub low_pass: Option<S<super::low_pass::RawLowPass>>,
    pub amb: Option<std::collections::BTreeMap<String, S<RawController>>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDesign {
    pub peak_band: Option<S<Vec<S<f64>>>>,
    pub target_reduction_db: Option<S<f64>>,
    pub weight_range: Option<S<Vec<S<f64>>>>,
    pub response_speeds_hz: Option<S<Vec<S<f64>>>>,
    pub kalman_force_noise: Option<S<f64>>,
    pub kalman_sensor_noise: Option<S<f64>>,
    pub kalman_min_decay: Option<S<f64>>,
    pub rigid_band: Option<S<Vec<S<f64>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPid {
    pub alpha1: Option<S<f64>>,
    pub alpha2: Option<S<f64>>,
    pub t1: Option<S<f64>>,
    pub t2: Option<S<f64>>,
    pub integral_time: Option<S<f64>>,
    pub gains: Option<S<Vec<S<f64>>>>,
    pub rigid_targets_hz: Option<S<Vec<S<f64>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFilter {
    pub frequency_hz: Option<S<f64>>,
    pub damping: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLq {
    pub weight: Option<S<f64>>,
    pub input_weight: Option<S<f64>>,
    pub design_speed_hz: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRotor {
    pub name: Option<String>,
    pub description: Option<String>,
    pub orientation: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    pub shear: Option<bool>,
    pub rotary_inertia: Option<bool>,
    pub gyroscopic: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMaterial {
    pub name: S<String>,
    pub density: S<f64>,
    pub youngs_modulus: S<f64>,
    pub poisson_ratio: Option<S<f64>>,
    pub shear_modulus: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawShaft {
    pub length: S<f64>,
    pub outer_diameter: S<f64>,
    pub inner_diameter: Option<S<f64>>,
    pub outer_diameter_end: Option<S<f64>>,
    pub inner_diameter_end: Option<S<f64>>,
    pub material: S<String>,
    pub elements: S<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDisk {
    pub name: Option<String>,
    pub z: S<f64>,
    pub mass: Option<S<f64>>,
    pub polar_inertia: Option<S<f64>>,
    pub diametral_inertia: Option<S<f64>>,
    pub width: Option<S<f64>>,
    pub outer_diameter: Option<S<f64>>,
    pub inner_diameter: Option<S<f64>>,
    pub material: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBearing {
    pub name: Option<String>,
    pub z: S<f64>,
    pub kxx: Option<S<f64>>,
    pub kyy: Option<S<f64>>,
    pub kxy: Option<S<f64>>,
    pub kyx: Option<S<f64>>,
    pub cxx: Option<S<f64>>,
    pub cyy: Option<S<f64>>,
    pub cxy: Option<S<f64>>,
    pub cyx: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAmb {
    pub name: S<String>,
    pub z: S<f64>,
    pub current_gain: Option<S<f64>>,
    pub negative_stiffness: Option<S<f64>>,
    pub coil_turns: Option<S<f64>>,
    pub pole_area: Option<S<f64>>,
    pub air_gap: Option<S<f64>>,
    pub bias_current: Option<S<f64>>,
    pub pole_angle_deg: Option<S<f64>>,
    pub current_limit: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensor {
    pub name: S<String>,
    pub z: S<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawErom {
    pub modes: Option<S<i64>>,
    pub stations: Option<S<Vec<S<f64>>>>,
    pub names: Option<S<Vec<S<String>>>>,
    pub damping_ratio: Option<S<f64>>,
    pub max_frequency_error: Option<S<f64>>,
}
