//! A horizontal rotor under state feedback hangs at its static equilibrium: PID + LQ on
//! `examples/ufu_amb_rig.toml` (horizontal, 32.2 / 26.0 N of static load on its AMBs) feeds
//! back the state's deviation from the rotor hanging at the design's static currents, so the
//! first samples command exactly those currents and the rotor stays where it hangs.

//!
//! The rig is taken without its `[controller.chain]`: with the DSP's one sample of delay the
//! full-state LQ (designed on the chain-free sampled model) is unstable as built, in either
//! orientation, which is not what these tests are about (the static operating point).

use super::common::without_chain;
use super::sim_runup_example::{simulate, speeds};
use std::path::PathBuf;
use std::process::Command;

/// The UFU rig without its signal chain, written to a temporary file; `edit` changes its text.
fn rig_without_chain(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ambrotor-static-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, edit(without_chain("examples/ufu_amb_rig.toml"))).unwrap();
    p
}

fn run(file: &str, controller: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![file, "runup", "--controller", controller];
    args.extend_from_slice(extra);
    simulate(&args)
}

fn design_static_currents(file: &str) -> Vec<f64> {
    let o = Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(["design", file, "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    d["static_load"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["control_current_a"].as_f64().unwrap())
        .collect()
}

/// Over the first 10 ms (the run-up starting at rest) the LQ's largest current per AMB is
/// its static current of the design's static load to 1e-3 relative (measured 2e-4 and 6e-4:
/// the start of the spin and the default unbalance) and the rotor stays within 1e-7 m of its
/// hanging position (2.3e-4 of the 0.432 mm air gap; measured 3.4e-8 and 4.6e-8 m). Fed back
/// from the undeformed rotor instead, the shaft's static sag drove the currents to 255 A and
/// the rotor out of the air gap within 7 ms.
#[test]
fn lq_on_a_horizontal_rotor_holds_it_at_the_static_currents() {
    let path = rig_without_chain("hold.toml", |t| t);
    let file = path.to_str().unwrap();
    let stat = design_static_currents(file);
    assert_eq!(stat.len(), 2);
    let r = &run(file, "lq", &["--duration", "0.01"])["lq"];
    assert_eq!(r["touchdown"], false, "{}", r["verdict"]);
    for (i, s) in speeds(&r["max_current_a"]).iter().zip(&stat) {
        assert!((i / s - 1.0).abs() < 1e-3, "{i} A vs static {s} A");
    }
    assert!(speeds(&r["max_displacement_m"]).iter().all(|x| *x < 1e-7));
    std::fs::remove_file(&path).ok();
}

/// The whole run-up: the horizontal rotor under PID + LQ passes what the same rotor set vertical
/// passes (no touchdown, inside the air gap) and its largest displacement equals the vertical
/// one's to 10 % (measured 3.1 % and 0.9 %: the static currents move the AMBs' operating
/// point, their `k_i` and `k_s`, which the vertical rotor's bias-only point does not).
#[test]
fn horizontal_lq_runup_passes_as_the_vertical_one_does() {
    let horizontal = rig_without_chain("horizontal.toml", |t| t);
    let file = horizontal.to_str().unwrap();
    assert!(without_chain("examples/ufu_amb_rig.toml").contains("orientation = \"horizontal\""));
    let vertical = rig_without_chain("vertical.toml", |t| {
        t.replace("orientation = \"horizontal\"", "orientation = \"vertical\"")
    });
    let h = &run(file, "lq", &[])["lq"];
    let v = &run(vertical.to_str().unwrap(), "lq", &[])["lq"];
    for r in [h, v] {
        assert_eq!(r["touchdown"], false, "{}", r["verdict"]);
        assert!(r["ran_away_at_hz"].is_null(), "{}", r["verdict"]);
    }
    assert_eq!(
        h["passed_critical_speeds_hz"],
        v["passed_critical_speeds_hz"]
    );
    let (dh, dv) = (
        speeds(&h["max_displacement_m"]),
        speeds(&v["max_displacement_m"]),
    );
    for (a, b) in dh.iter().zip(&dv) {
        assert!((a / b - 1.0).abs() < 0.1, "{a} vs {b} m");
    }
    std::fs::remove_file(&horizontal).ok();
    std::fs::remove_file(&vertical).ok();
}
