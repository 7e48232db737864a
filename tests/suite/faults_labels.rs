//! Tables and captions name the rotor file's controller: a transfer-function or state-space law
//! is not labelled "PID" (the paper's word for its lead-lag), in the library's labels and in
//! the text of `ambrotor design`.

use ambrotor::control::{radial_law_name, ControllerKind};
use ambrotor::input::parse_rotor;
use std::process::Command;

const PID: &str = "kind = \"pid\"\nkp = 13900.0\nki = 1.4e5\nkd = 15.4\n";

/// The compressor example with its PID written as the equal transfer function
/// `C(s) = k_p + k_i/s + k_d s/(1 + s/ω_d)`, `ω_d = 10 k_p/k_d` (the PID's default filter),
/// over the common denominator `s (1 + s/ω_d)`.
fn compressor_as_transfer() -> String {
    let text = std::fs::read_to_string("examples/compressor.toml").expect("example");
    assert!(text.contains(PID));
    let (kp, ki, kd) = (13900.0f64, 1.4e5f64, 15.4f64);
    let wd = 10.0 * kp / kd;
    let law = format!(
        "kind = \"transfer\"\nnumerator = [{:e}, {:e}, {:e}]\ndenominator = [{:e}, 1.0, 0.0]\n",
        kp / wd + kd,
        kp + ki / wd,
        ki,
        1.0 / wd
    );
    text.replacen(PID, &law, 1)
}

#[test]
fn labels_name_the_files_radial_law() {
    let seed = std::fs::read_to_string("examples/seed_rotor.toml").expect("seed");
    let spec = parse_rotor(&seed, "seed").expect("valid");
    assert_eq!(radial_law_name(&spec), "PID");
    assert_eq!(ControllerKind::Lqg.label_for(&spec), "PID + LQG");
    let tf = parse_rotor(&compressor_as_transfer(), "c.toml").expect("valid");
    assert_eq!(radial_law_name(&tf), "transfer function");
    assert_eq!(
        ControllerKind::ALL.map(|k| k.label_for(&tf)),
        [
            "transfer function",
            "transfer function + LQ (ideal)",
            "transfer function + LQG"
        ]
    );
    let text = std::fs::read_to_string("examples/compressor.toml").expect("example");
    let ss = text.replacen(
        PID,
        "kind = \"statespace\"\na = [[-100.0]]\nb = [1.0]\nc = [1.0e6]\nd = 2.0e4\n",
        1,
    );
    let ss = parse_rotor(&ss, "c.toml").expect("valid");
    assert_eq!(ControllerKind::Pid.label_for(&ss), "state-space");
    let names: Vec<String> = tf.ambs.iter().map(|a| a.name.clone()).collect();
    let mixed = format!(
        "{text}\n[controller.amb.{}]\nkind = \"transfer\"\nnumerator = [30.0, 27800.0]\ndenominator = [1e-4, 1.0]\n",
        names[1]
    );
    let mixed = parse_rotor(&mixed, "c.toml").expect("valid");
    assert_eq!(radial_law_name(&mixed), "per-AMB laws");
}

#[test]
fn design_of_a_transfer_function_file_does_not_call_it_pid() {
    let dir = std::env::temp_dir().join(format!("ambrotor_labels_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("compressor_tf.toml");
    let text = compressor_as_transfer().replace(
        "path = \"",
        &format!("path = \"{}/examples/", env!("CARGO_MANIFEST_DIR")),
    );
    std::fs::write(&path, text).expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .arg("design")
        .arg(&path)
        .output()
        .expect("run");
    let t = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{t}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for label in [
        "transfer function: ",
        "transfer function + LQG: ",
        "transfer function alone, with the signal chain",
        "transfer function + LQ (ideal) peak [m/N]",
        "  transfer function + LQG: ",
    ] {
        assert!(t.contains(label), "{label:?} missing:\n{t}");
    }
    // Every controller label of the design's text names the file's law; the Kalman filter's
    // search line compares decay rates with the LQ loop's in the library's own words.
    let pid_lines: Vec<&str> = t
        .lines()
        .filter(|l| l.contains("PID") && !l.starts_with("LQG Kalman filter:"))
        .collect();
    assert!(pid_lines.is_empty(), "{pid_lines:#?}");
    let _ = std::fs::remove_dir_all(&dir);
}
