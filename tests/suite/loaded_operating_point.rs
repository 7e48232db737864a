//! The AMBs of a horizontal rotor linearised where the weight puts them: the loaded y axis's
//! negative stiffness `k_s (1 + (i_s/i_0)²)` in the design plant, against a closed form, an
//! independent numpy loop of the new user's compressor and the simulation's linearised loop.

use super::common::shaft;
use ambrotor::erom::{Erom, LinearErom};
use ambrotor::fe::FeModel;
use ambrotor::input::RotorSpec;
use ambrotor::linalg::balance::balanced_eigenvalues;
use ambrotor::plant::{rotor_plant, OperatingPoint, PlantKind};
use faer::{c64, Mat};
use std::process::Command;

/// A uniform steel shaft 0.6 m × 80 mm (23.7 kg) on two identical AMBs and two sensors at
/// 0.1 and 0.5 m (symmetric about the centre of gravity): `amb` is the body of each `[[amb]]`.
fn symmetric_rotor(orientation: &str, amb: &str) -> RotorSpec {
    let ambs: String = [("A1", 0.1), ("A2", 0.5)]
        .iter()
        .map(|(n, z)| format!("[[amb]]\nname = \"{n}\"\nz = {z}\n{amb}\n"))
        .collect();
    let extra = format!(
        "[rotor]\nname = \"symmetric\"\norientation = \"{orientation}\"\n{ambs}\n\
         [[sensor]]\nname = \"S1\"\nz = 0.1\n\n[[sensor]]\nname = \"S2\"\nz = 0.5\n"
    );
    shaft(0.6, 0.08, 12, "", &extra)
}

const CIRCUIT: &str = "coil_turns = 200.0\npole_area = 1.2e-3\nair_gap = 5.0e-4\n\
                       bias_current = 1.0\npole_angle_deg = 22.5";
const KP: f64 = 4000.0;
const KD: f64 = 6.0;

/// The plant at rest closed by the ideal PD `i = −k_p y − k_d ẏ` on every sensor axis
/// (`ẏ = C A x`: the sensors read positions); its poles.
fn pd_poles(spec: &RotorSpec) -> Vec<c64> {
    let model = FeModel::new(spec);
    let erom = Erom::identify(spec, &model).unwrap();
    let p = rotor_plant(&LinearErom::new(&erom), spec, 0.0, PlantKind::Amb).unwrap();
    let (a, b, c) = (p.a().to_owned(), p.b(), p.c().to_owned());
    let na = c.nrows();
    let ca = &c * &a;
    let fb = Mat::from_fn(na, a.ncols(), |i, j| KP * c[(i, j)] + KD * ca[(i, j)]);
    let bi = b.subcols(0, na).to_owned();
    let acl = &a - &bi * &fb;
    balanced_eigenvalues(acl.as_ref()).unwrap()
}

fn nearest(poles: &[c64], s: c64) -> c64 {
    *poles
        .iter()
        .min_by(|p, q| (**p - s).norm().total_cmp(&(**q - s).norm()))
        .unwrap()
}

/// The root with positive imaginary part of `m s² + 2 k_i k_d s + 2 (k_i k_p − k_s) = 0`: the
/// translation of a rigid rotor of mass `m` on two AMBs symmetric about its centre of gravity,
/// each AMB's sensor at its station, under PD.
fn rigid_translation(m: f64, ki: f64, ks: f64) -> c64 {
    let (b, k) = (2.0 * ki * KD / m, 2.0 * (ki * KP - ks) / m);
    c64::new(-b / 2.0, (k - b * b / 4.0).sqrt())
}

/// (a) On the horizontal rotor the y axes carry `W/2` each, `i_s = W/(2 k_i)` (0.52 A against
/// the 1.0 A bias), and the design plant's vertical translation under PD is, to 1e-9 relative,
/// the pole of the same rotor written with `k_s,eff = k_s (1 + (i_s/i_0)²)` and `k_i` as
/// constants (the round-off of two eigenvalue solves, measured 1e-13); the horizontal x axis,
/// unloaded, keeps the centred pole to 1e-9. Both agree with the rigid closed form
/// `m s² + 2 k_i k_d s + 2 (k_i k_p − k_s) = 0` to 1e-3 (the rotor's elastic modes, 3 kHz and up,
/// shift the 30 Hz translation by `~(f/f_e)²`), and the loaded pole's shift from the centred one,
/// `|s|²` falling by `2 (k_s,eff − k_s)/m`, is met to 1e-3 of itself.
#[test]
fn loaded_vertical_translation_matches_the_closed_form() {
    let loaded = symmetric_rotor("horizontal", CIRCUIT);
    let amb = &loaded.ambs[0];
    let (ki, ks) = (amb.current_gain, amb.negative_stiffness);
    let i0 = amb.circuit.as_ref().unwrap().bias_current;
    let mass = FeModel::new(&loaded).mass_properties().mass_kg;
    let i_s = mass * ambrotor::closedloop::gravity::GRAVITY_M_S2 / 2.0 / ki;
    assert!((0.5..0.9).contains(&(i_s / i0)), "i_s/i0 = {}", i_s / i0);
    let ks_eff = ks * (1.0 + (i_s / i0).powi(2));
    let op = OperatingPoint::of(&loaded, &FeModel::new(&loaded).mass_properties());
    assert!((op.axes[1].static_current_a / i_s - 1.0).abs() < 1e-14);
    assert!((op.axes[1].negative_stiffness / ks_eff - 1.0).abs() < 1e-14);
    assert_eq!(op.axes[0].negative_stiffness, ks);

    let constants = symmetric_rotor(
        "vertical",
        &format!("current_gain = {ki:e}\nnegative_stiffness = {ks_eff:e}"),
    );
    let centred = symmetric_rotor("vertical", CIRCUIT);
    let (s_y, s_x) = (
        rigid_translation(mass, ki, ks_eff),
        rigid_translation(mass, ki, ks),
    );
    let poles = pd_poles(&loaded);
    let (y, x) = (nearest(&poles, s_y), nearest(&poles, s_x));
    let y_ref = nearest(&pd_poles(&constants), s_y);
    let x_ref = nearest(&pd_poles(&centred), s_x);
    assert!((y - y_ref).norm() < 1e-9 * y_ref.norm(), "{y} vs {y_ref}");
    assert!((x - x_ref).norm() < 1e-9 * x_ref.norm(), "{x} vs {x_ref}");
    for (p, s) in [(y, s_y), (x, s_x)] {
        assert!((p - s).norm() < 1e-3 * s.norm(), "{p} vs closed form {s}");
    }
    let shift = x.norm_sqr() - y.norm_sqr();
    let expected = 2.0 * (ks_eff - ks) / mass;
    assert!(
        (shift / expected - 1.0).abs() < 1e-3,
        "|s|² shift {shift} vs {expected}"
    );
}

/// `ambrotor ARGS`: its output.
fn ambrotor(args: &[&str]) -> std::process::Output {
    let bin = env!("CARGO_BIN_EXE_ambrotor");
    Command::new(bin).args(args).output().unwrap()
}

/// `ambrotor ARGS --json`: its JSON.
fn ambrotor_json(args: &[&str]) -> serde_json::Value {
    let o = ambrotor(&[args, &["--json"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

const COMPRESSOR: &str = "tests/suite/reference/loaded_compressor.toml";

/// The compressor's text with `[rotor] orientation` set to `orientation`, written to a
/// temporary file.
fn compressor_as(orientation: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(COMPRESSOR).unwrap().replace(
        "orientation = \"horizontal\"",
        &format!("orientation = \"{orientation}\""),
    );
    let dir = std::env::temp_dir().join(format!("ambrotor-loaded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("compressor_{orientation}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn fixture() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string("tests/fixtures/loaded_compressor.json").unwrap())
        .unwrap()
}

/// (b) The new user's horizontal compressor (55 kg, 1.5 A bias, static currents 0.575 and
/// 1.045 A): the design's PID loop at rest, judged on the whole rotor as built (the DSP's sampled
/// loop), is UNSTABLE with the spectral radius of the independent numpy loop
/// (`reference/loaded_check.py`: its own Timoshenko FE, 401 nodes) to 1e-6 and its growth rate
/// `ln ρ / T` (+6.87 1/s at 21.8 Hz) to 1e-3 relative. The centred loops of the two models agree
/// to 4e-9 in ρ (the FE discretisations), so 1e-6 is the FE difference with a margin of 250;
/// 1e-6 in ρ is 1.5e-3 of the growth rate. The same rotor standing vertical (no static load)
/// is stable with the numpy centred ρ to the same 1e-6. The static currents and the loaded k_s
/// agree to 1e-6 relative (the FE mass and centre of gravity: numpy's against ambrotor's). The
/// design's text says the PID loop is unstable on the whole rotor from rest on.
#[test]
fn compressor_pid_at_rest_is_unstable_when_loaded() {
    let f = fixture();
    let fs = 1e4;
    let d = ambrotor_json(&["design", COMPRESSOR, "--speeds", "0:200:2"]);
    for (k, l) in d["static_load"].as_array().unwrap().iter().enumerate() {
        for (key, fk) in [
            ("control_current_a", "static_current_a"),
            (
                "loaded_negative_stiffness_n_m",
                "loaded_negative_stiffness_n_m",
            ),
        ] {
            let (a, b) = (l[key].as_f64().unwrap(), f[fk][k].as_f64().unwrap());
            assert!((a / b - 1.0).abs() < 1e-6, "{key} {a} vs {b}");
        }
    }
    let rho = d["whole_rotor"]["pid"]["worst"][0].as_f64().unwrap();
    let want = f["loaded"]["spectral_radius"].as_f64().unwrap();
    assert!(rho > 1.0, "the loaded loop at rest: ρ {rho}");
    assert!((rho - want).abs() < 1e-6, "ρ {rho} vs numpy {want}");
    let growth = rho.ln() * fs;
    let g_want = f["loaded"]["growth_per_s"].as_f64().unwrap();
    assert!(
        (growth / g_want - 1.0).abs() < 1e-3,
        "{growth} vs {g_want} 1/s"
    );
    assert_eq!(d["verdicts"]["pid"]["stable"], false);
    assert!(d["verdicts"]["pid"]["unstable_speeds_hz"]
        .as_array()
        .unwrap()
        .contains(&serde_json::json!(0.0)));
    let o = ambrotor(&["design", COMPRESSOR, "--speeds", "0:200:2"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("PID: UNSTABLE on the whole rotor at 0-200 Hz"),
        "{text}"
    );

    let vertical = compressor_as("vertical");
    let v = ambrotor_json(&["design", vertical.to_str().unwrap(), "--speeds", "0:200:2"]);
    let rho_v = v["whole_rotor"]["pid"]["worst"][0].as_f64().unwrap();
    let want_v = f["centred"]["spectral_radius"].as_f64().unwrap();
    assert!(
        rho_v < 1.0 && (rho_v - want_v).abs() < 1e-6,
        "{rho_v} vs {want_v}"
    );
}

/// (c) The simulation's static point of the same rotor is judged on the loaded loop as built:
/// its spectral radius at rest is the design's whole-rotor one (`whole_rotor.pid.worst` at
/// 0 Hz: the converged rotor's sampled PID loop at the loaded operating point), above 1, and its
/// words say the loop cannot hold the rotor. The two whole-rotor models are converged each for
/// its own run (the design's 0-200 Hz grid, the levitation at rest: different cut-offs and mode
/// counts), so they agree to their convergence, not bit for bit: 1e-9 (measured 2.6e-11; the
/// design model's EROM loop, 1.0006865, is 3.5e-7 away and fails it).
#[test]
fn simulation_static_point_is_the_loaded_loop() {
    let d = ambrotor_json(&["design", COMPRESSOR, "--speeds", "0:200:2"]);
    let design = d["whole_rotor"]["pid"]["worst"][0].as_f64().unwrap();
    let s = ambrotor_json(&[
        "simulate",
        COMPRESSOR,
        "levitation",
        "--controller",
        "pid",
        "--duration",
        "0.002",
    ]);
    let sp = &s["pid"]["static_point"];
    let rho = sp["spectral_radius"].as_f64().unwrap();
    assert!((rho - design).abs() < 1e-9, "{rho} vs design {design}");
    assert!(rho > 1.0, "{rho}");
}

/// (d) Beyond the bias: the seed rotor set horizontal hangs most of its 11 kg on B6, whose
/// static current (several amperes) is far beyond its 0.4 A bias. One coil is off at rest, so no
/// linearisation is a promise: the design tunes and judges the loop on the centred bias, i.e.
/// its summary and verdicts are those of the same rotor set vertical (the centred plant, exactly),
/// and it says in words, first in the text, that no linear verdict is a promise there.
#[test]
fn beyond_the_bias_the_design_is_the_centred_one_and_says_so() {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap();
    assert!(!text.contains("orientation"));
    let dir = std::env::temp_dir().join(format!("ambrotor-loaded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("seed_horizontal.toml");
    std::fs::write(
        &path,
        text.replace("[rotor]\n", "[rotor]\norientation = \"horizontal\"\n"),
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let speeds = ["--speeds", "0:200:2"];
    let h = ambrotor_json(&["design", p, speeds[0], speeds[1]]);
    let v = ambrotor_json(&["design", "examples/seed_rotor.toml", speeds[0], speeds[1]]);
    let b6 = h["static_load"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["amb"] == "B6")
        .unwrap();
    assert_eq!(b6["beyond_bias"], true, "{b6}");
    assert!(b6["control_current_a"].as_f64().unwrap() > 0.4, "{b6}");
    assert_eq!(h["summary"], v["summary"]);
    assert_eq!(h["verdicts"], v["verdicts"]);
    let words = h["operating_point"].as_array().unwrap();
    assert!(words.iter().any(|w| {
        let w = w.as_str().unwrap();
        w.contains("B6") && w.contains("beyond") && w.contains("centred bias")
    }));
    let o = ambrotor(&["design", p, speeds[0], speeds[1]]);
    let out = String::from_utf8_lossy(&o.stdout);
    let first = out.lines().nth(1).unwrap_or_default();
    assert!(first.starts_with("NOT A PROMISE: B6"), "{out}");
}
