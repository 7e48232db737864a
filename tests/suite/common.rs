//! Rotor files used by several tests.
#![allow(dead_code)]

use ambrotor::fe::FeModel;
use ambrotor::input::{parse_rotor, RotorSpec};

/// A uniform steel shaft (E 2.1e11 Pa, ρ 7850 kg/m³, ν 0.3), free-free unless `extra` adds
/// supports; `model` is the `[model]` table body.
pub fn shaft(length: f64, diameter: f64, elements: usize, model: &str, extra: &str) -> RotorSpec {
    let text = format!(
        r#"
[model]
{model}

[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[shaft]]
length = {length}
outer_diameter = {diameter}
material = "steel"
elements = {elements}
{extra}
"#
    );
    parse_rotor(&text, "test.toml").expect("valid test rotor")
}

pub fn model(spec: &RotorSpec) -> FeModel {
    FeModel::new(spec)
}
