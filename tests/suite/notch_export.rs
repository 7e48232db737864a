//! The exported C controller with the generalized notch filter: compiled with `cc`, its current
//! commands equal the Rust DSP's ([`DigitalController::step`]) on a test vector, to round-off.

use crate::common::random;
use ambrotor::control::notch::PhaseParameter;
use ambrotor::export::to_c_checked;
use ambrotor::fe::FeModel;
use ambrotor::input::{load, RejectionMode, UnbalanceRejection};
use ambrotor::sim::notch::DspNotch;
use ambrotor::sim::{ControllerKind, DigitalController, Discretisation, SignalChain, Simulation};

/// A phase table over 100-300 Hz whose entries vary with speed (so the interpolation is used).
fn table(na: usize) -> (Vec<f64>, Vec<PhaseParameter>) {
    let speeds = vec![100.0, 180.0, 300.0];
    let r = random(3 * 2 * na * na, 3);
    let phases = (0..3)
        .map(|g| {
            let at = |o: usize, i: usize, j: usize| 50.0 * r[((g * 2 + o) * na + i) * na + j];
            PhaseParameter {
                re: (0..na)
                    .map(|i| (0..na).map(|j| at(0, i, j)).collect())
                    .collect(),
                im: (0..na)
                    .map(|i| (0..na).map(|j| at(1, i, j)).collect())
                    .collect(),
            }
        })
        .collect();
    (speeds, phases)
}

/// Both modes, PID and PID + LQG, the speed swept (90 → 330 Hz) below, through the fade-in, the
/// off band and above the table: the C
/// and the Rust commands agree to 1e-12 of the largest command (the same arithmetic in the same
/// order; `cos`, `sin`, `exp` of the C library may differ from Rust's in the last bit).
#[test]
fn exported_c_notch_filter_equals_the_rust_one() {
    let spec = load("examples/compressor.toml").expect("example");
    let model = FeModel::new(&spec);
    let sim = Simulation::new(&spec, &model, SignalChain::from_spec(&spec).expect("chain"))
        .expect("simulation");
    let dir = tempfile::tempdir().expect("tempdir");
    for (kind, mode) in [
        (ControllerKind::Pid, RejectionMode::ForceFree),
        (ControllerKind::Lqg, RejectionMode::DisplacementFree),
    ] {
        let ctrl = DigitalController::new(&sim.design, kind, &sim.chain, Discretisation::Zoh)
            .expect("controller");
        let na = ctrl.n_axes;
        let rej = UnbalanceRejection {
            on_above_hz: 120.0,
            off_bands_hz: vec![[200.0, 220.0]],
            fade_hz: 15.0,
            mode,
            gain: Some(40.0),
        };
        let (speeds, phases) = table(na);
        let notch = DspNotch::from_table(&rej, 40.0, 1.0 / ctrl.sample_rate_hz, speeds, &phases)
            .expect("table");
        let mut ctrl = ctrl.with_notch(notch);
        let (h, c) = to_c_checked(&ctrl).expect("finite");
        let worst = c_against_rust(&mut ctrl, &h, &c, dir.path(), (90.0, 330.0));
        eprintln!("{kind:?} {mode:?}: largest |C − Rust| {worst:e} of the largest command");
        assert!(
            worst <= 1e-12,
            "{kind:?}: C vs Rust differ by {worst} of the largest command"
        );
    }
}

/// Compiles `h`, `c` with a driver in `dir`, feeds it and `ctrl` the same test vector (the speed
/// swept over `speeds`, a 1× signal plus noise) and returns the largest |C − Rust| command over
/// the largest command.
fn c_against_rust(
    ctrl: &mut DigitalController,
    h: &str,
    c: &str,
    dir: &std::path::Path,
    speeds: (f64, f64),
) -> f64 {
    let na = ctrl.n_axes;
    assert!(h.contains("#define AMB_NOTCH 1"));
    let exe = crate::common::compile_c_controller(dir, h, c);
    let steps = 3000;
    let r = random(steps * na, 11);
    let samples: Vec<(f64, Vec<f64>)> = (0..steps)
        .map(|k| {
            let speed = speeds.0 + (speeds.1 - speeds.0) * k as f64 / steps as f64;
            let t = k as f64 / ctrl.sample_rate_hz;
            let y = (0..na)
                .map(|a| {
                    1e-5 * ((2.0 * std::f64::consts::PI * speed * t).cos() + 0.3 * r[k * na + a])
                })
                .collect();
            (speed, y)
        })
        .collect();
    let (worst, scale) = crate::common::c_against_rust(&exe, ctrl, &samples);
    worst / scale
}

/// `ambrotor export-controller` on the compressor example: the exported controller carries the
/// file's generalized notch filter (its table as the file gives it), names the file's
/// discretisation (Tustin: `[controller.chain]` gives none) in the JSON and the C header, and
/// its C, compiled, commands what the Rust controller with the same filter commands, to 1e-12 of
/// the largest command, the speed swept through the fade-in (100-120 Hz), the off band
/// (480-580 Hz with its fades) and above.
#[test]
fn exported_example_carries_the_files_notch_filter() {
    let spec = load("examples/compressor.toml").expect("example");
    let model = FeModel::new(&spec);
    let sim = Simulation::new(&spec, &model, SignalChain::from_spec(&spec).expect("chain"))
        .expect("simulation");
    let dir = tempfile::tempdir().expect("tempdir");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args([
            "export-controller",
            "examples/compressor.toml",
            "--controller",
            "pid",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .expect("ambrotor runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pid = dir.path().join("pid");
    let read = |f: &str| std::fs::read_to_string(pid.join(f)).expect("exported file");
    let json: serde_json::Value = serde_json::from_str(&read("controller.json")).expect("json");
    assert_eq!(json["discretisation"], "tustin");
    let file = spec
        .controller
        .radial
        .unbalance_rejection
        .clone()
        .expect("table");
    assert_eq!(json["notch"]["spec"]["on_above_hz"], file.on_above_hz);
    assert_eq!(json["notch"]["spec"]["mode"], "force_free");
    let (h, c) = (read("controller.h"), read("controller.c"));
    assert!(h.contains("Tustin discretisation"), "{h}");
    let tustin = Discretisation::Tustin;
    let mut rust = DigitalController::new(&sim.design, ControllerKind::Pid, &sim.chain, tustin)
        .expect("controller");
    let notch =
        DspNotch::new(&sim.design, &rust, &file, sim.runup.end_hz.max(180.0)).expect("notch");
    assert_eq!(
        json["notch"]["speeds_hz"],
        serde_json::json!(notch.speeds_hz)
    );
    rust = rust.with_notch(notch);
    let worst = c_against_rust(&mut rust, &h, &c, dir.path(), (90.0, 640.0));
    eprintln!(
        "exported compressor PID + notch: largest |C − Rust| {worst:e} of the largest command"
    );
    assert!(
        worst <= 1e-12,
        "C vs Rust differ by {worst} of the largest command"
    );
}
