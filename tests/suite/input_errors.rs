//! Bad rotor files give a clear error naming file, line, key and reason; never a panic.

use ambrotor::input::{parse_rotor, RotorFileError};

const BASE: &str = r#"[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[shaft]]
length = 0.6
outer_diameter = 0.05
material = "steel"
elements = 6
"#;

fn err(text: &str) -> RotorFileError {
    parse_rotor(text, "bad.toml").expect_err("must be refused")
}

/// Asserts the error points at `line`, names `key`, and its message contains `reason`.
fn check(text: &str, line: usize, key: &str, reason: &str) {
    let e = err(text);
    let msg = e.to_string();
    assert!(msg.starts_with("bad.toml:"), "{msg}");
    assert_eq!(e.line(), Some(line), "{msg}");
    assert!(e.key().unwrap().contains(key), "key {key:?} in {msg}");
    assert!(msg.contains(reason), "reason {reason:?} in {msg}");
}

#[test]
fn the_base_file_is_valid() {
    let spec = parse_rotor(BASE, "ok.toml").unwrap();
    assert_eq!(spec.sections.len(), 1);
    assert!((spec.materials[0].shear_modulus - 2.1e11 / 2.6).abs() < 1.0);
}

#[test]
fn unknown_key() {
    check(
        &BASE.replace("elements = 6", "elements = 6\nouter_diam = 0.1"),
        12,
        "outer_diam",
        "unknown field",
    );
}

#[test]
fn missing_material() {
    check(
        &BASE.replace("material = \"steel\"", "material = \"stee1\""),
        10,
        "shaft[0].material",
        "no material named \"stee1\"",
    );
}

#[test]
fn non_positive_length_and_diameter() {
    check(
        &BASE.replace("length = 0.6", "length = 0.0"),
        8,
        "shaft[0].length",
        "must be positive",
    );
    check(
        &BASE.replace("outer_diameter = 0.05", "outer_diameter = -0.05"),
        9,
        "shaft[0].outer_diameter",
        "must be positive",
    );
}

#[test]
fn inner_not_below_outer() {
    check(
        &BASE.replace(
            "outer_diameter = 0.05",
            "outer_diameter = 0.05\ninner_diameter = 0.05",
        ),
        10,
        "shaft[0].inner_diameter",
        "must be smaller",
    );
}

#[test]
fn station_outside_the_rotor() {
    let t = format!("{BASE}\n[[disk]]\nz = 0.7\nmass = 1.0\n");
    check(&t, 14, "disk[0].z", "outside the rotor");
    let t = format!("{BASE}\n[[sensor]]\nname = \"B1\"\nz = -0.01\n");
    check(&t, 15, "sensor[0].z", "outside the rotor");
}

#[test]
fn nan_and_inf() {
    check(
        &BASE.replace("density = 7850.0", "density = nan"),
        3,
        "material[0].density",
        "finite",
    );
    check(
        &BASE.replace("youngs_modulus = 2.1e11", "youngs_modulus = inf"),
        4,
        "material[0].youngs_modulus",
        "finite",
    );
}

#[test]
fn poisson_out_of_range() {
    check(
        &BASE.replace("poisson_ratio = 0.3", "poisson_ratio = 0.5"),
        5,
        "material[0].poisson_ratio",
        "outside (-1, 0.5)",
    );
    check(
        &BASE.replace("poisson_ratio = 0.3", "poisson_ratio = -1.2"),
        5,
        "material[0].poisson_ratio",
        "outside (-1, 0.5)",
    );
    // From E and G: ν = E/(2G) − 1 = 0.75.
    check(
        &BASE.replace("poisson_ratio = 0.3", "shear_modulus = 6.0e10"),
        5,
        "material[0].shear_modulus",
        "outside (-1, 0.5)",
    );
}

#[test]
fn syntax_error_and_wrong_type() {
    let e = err(&BASE.replace("elements = 6", "elements = \"six\""));
    assert_eq!(e.line(), Some(11), "{e}");
    let e = err(&BASE.replace("length = 0.6", "length = = 0.6"));
    assert_eq!(e.line(), Some(8), "{e}");
}

#[test]
fn amb_needs_gains_or_circuit() {
    let t = format!("{BASE}\n[[amb]]\nname = \"B2\"\nz = 0.55\ncurrent_gain = 80.0\n");
    check(&t, 13, "amb[0].negative_stiffness", "missing");
    let t = format!("{BASE}\n[[amb]]\nname = \"B2\"\nz = 0.55\ncoil_turns = 100.0\npole_area = 4e-4\nair_gap = 5e-4\nbias_current = 2.0\npole_angle_deg = 22.5\n");
    let spec = parse_rotor(&t, "ok.toml").unwrap();
    let a = &spec.ambs[0];
    // k_i = μ0 N² A i0 cos α / g0², k_s = μ0 N² A i0² cos α / g0³
    let mu0 = 4e-7 * std::f64::consts::PI;
    let c = mu0 * 1e4 * 4e-4 * 22.5f64.to_radians().cos();
    assert!((a.current_gain / (c * 2.0 / 25e-8) - 1.0).abs() < 1e-12);
    assert!((a.negative_stiffness / (c * 4.0 / 1.25e-10) - 1.0).abs() < 1e-12);
}

#[test]
fn duplicate_names_and_missing_shaft() {
    let t = format!("{BASE}\n[[amb]]\nname = \"B2\"\nz = 0.55\ncurrent_gain = 80.0\nnegative_stiffness = 2e5\n[[sensor]]\nname = \"B2\"\nz = 0.6\n");
    check(&t, 19, "sensor[0].name", "duplicate name");
    let e = err(
        "[[material]]\nname = \"s\"\ndensity = 1.0\nyoungs_modulus = 1.0\npoisson_ratio = 0.3\n",
    );
    assert!(e.to_string().contains("at least one [[shaft]]"), "{e}");
}

#[test]
fn io_error_names_the_file() {
    let e = ambrotor::input::load("/nonexistent/rotor.toml").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/rotor.toml"));
}
