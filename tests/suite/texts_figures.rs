//! The words and figures a new user misread: `frf` prints its frequency range with the tree's
//! number formatter (the log grid's last point is `999.9999999999998`, not `1000`), and the
//! lift-off figure of a horizontal rotor plots the axis of its start offset (the bottom of the
//! clearance, −y), labelled, where it plotted x (flat) under "along the start offset".

fn ambrotor(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn frf_prints_its_range_as_numbers() {
    let o = ambrotor(&[
        "frf",
        "examples/seed_rotor.toml",
        "--input",
        "B2_x",
        "--output",
        "B1_x",
        "--points",
        "50",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains(": 50 frequencies 1-1000 Hz\n"), "{text}");
}

/// The new user's horizontal compressor (`docs/wip/rotors/newuser_comp.toml`) starts resting on
/// its backup bearings at −y. The lift-off figure has one panel per sensor along y, labelled
/// so, its title giving the offset.
#[test]
fn the_lift_off_figure_of_a_horizontal_rotor_plots_the_offset_axis() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = ambrotor(&[
        "--quiet",
        "simulate",
        "docs/wip/rotors/newuser_comp.toml",
        "levitation",
        "--controller",
        "pid",
        "--duration",
        "0.02",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.path().join("levitation.svg")).unwrap();
    assert!(
        svg.contains("along the start offset (y = -"),
        "no offset in the title"
    );
    assert!(svg.contains("y at "), "no y panel");
    assert!(!svg.contains("x at "), "an x panel for an offset along y");
}
