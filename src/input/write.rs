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
        let _ = writeln!(
            o,
            "\n[[material]]\nname = {}\ndensity = {:?}\nyoungs_modulus = {:?}\nshear_modulus = {:?}",
            text(&mat.name),
            mat.density,
            mat.youngs_modulus,
            mat.shear_modulus
        );
    }
    for s in &spec.sections {
        let _ = writeln!(
            o,
            "\n[[shaft]]\nlength = {:?}\nouter_diameter = {:?}\ninner_diameter = {:?}",
            s.length, s.outer_diameter, s.inner_diameter
        );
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
        let _ = writeln!(
            o,
            "\n[[disk]]\nname = {}\nz = {:?}\nmass = {:?}\npolar_inertia = {:?}\ndiametral_inertia = {:?}",
            text(&d.name),
            d.z,
            d.mass,
            d.polar_inertia,
            d.diametral_inertia
        );
    }
    for b in &spec.bearings {
        let _ = writeln!(o, "\n[[bearing]]\nname = {}\nz = {:?}", text(&b.name), b.z);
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
