//! The mechanical part of a [`RotorSpec`] (rotor name, model switches, materials, shaft sections,
//! disks, linear bearings) written as an ambrotor rotor file. Numbers are written in Rust's
//! shortest round-trip form, so `parse_rotor(rotor_toml(spec))` gives the same numbers back.
//! AMBs, sensors, EROM and controller tables are not written (a rotor imported from elsewhere
//! has none: add them by hand).

use super::spec::RotorSpec;
use std::fmt::Write;

fn text(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// An array-of-tables entry `[[kind]]`: its `name` when given, then one `key = value` line per
/// number.
fn array_table(o: &mut String, kind: &str, name: Option<&str>, numbers: &[(&str, f64)]) {
    let _ = writeln!(o, "\n[[{kind}]]");
    if let Some(name) = name {
        let _ = writeln!(o, "name = {}", text(name));
    }
    for (key, value) in numbers {
        let _ = writeln!(o, "{key} = {value:?}");
    }
}

/// The rotor file text of `spec`'s mechanical rotor.
pub fn rotor_toml(spec: &RotorSpec) -> String {
    let mut out = String::new();
    let o = &mut out;
    let _ = writeln!(o, "[rotor]\nname = {}", text(&spec.name));
    if !spec.description.is_empty() {
        let _ = writeln!(o, "description = {}", text(&spec.description));
    }
    let m = &spec.options;
    let _ = writeln!(
        o,
        "\n[model]\nshear = {}\nrotary_inertia = {}\ngyroscopic = {}",
        m.shear, m.rotary_inertia, m.gyroscopic
    );
    for mat in &spec.materials {
        let numbers = [
            ("density", mat.density),
            ("youngs_modulus", mat.youngs_modulus),
            ("shear_modulus", mat.shear_modulus),
        ];
        array_table(o, "material", Some(&mat.name), &numbers);
    }
    for s in &spec.sections {
        let numbers = [
            ("length", s.length),
            ("outer_diameter", s.outer_diameter),
            ("inner_diameter", s.inner_diameter),
        ];
        array_table(o, "shaft", None, &numbers);
        if s.outer_diameter_end != s.outer_diameter || s.inner_diameter_end != s.inner_diameter {
            let _ = writeln!(
                o,
                "outer_diameter_end = {:?}\ninner_diameter_end = {:?}",
                s.outer_diameter_end, s.inner_diameter_end
            );
        }
        let material = text(&spec.materials[s.material].name);
        let _ = writeln!(o, "material = {material}\nelements = {}", s.elements);
    }
    for d in &spec.disks {
        let numbers = [
            ("z", d.z),
            ("mass", d.mass),
            ("polar_inertia", d.polar_inertia),
            ("diametral_inertia", d.diametral_inertia),
        ];
        array_table(o, "disk", Some(&d.name), &numbers);
    }
    for b in &spec.bearings {
        array_table(o, "bearing", Some(&b.name), &[("z", b.z)]);
        for (m, letter) in [(&b.k, "k"), (&b.c, "c")] {
            for (r, row) in ["x", "y"].iter().enumerate() {
                for (c, col) in ["x", "y"].iter().enumerate() {
                    let _ = writeln!(o, "{letter}{row}{col} = {:?}", m[r][c]);
                }
            }
        }
    }
    out
}
