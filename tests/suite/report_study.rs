//! The report runs on one `Study`: each stage computed once,
//! `report --json` one document, `--quiet`, `frf` with negative speeds and rpm, stable
//! forward/backward labels of a degenerate pair at rest.

use ambrotor::modal::ModalOptions;
use ambrotor::study::Study;
use std::process::Command;
use std::sync::Arc;

const EXAMPLE: &str = "examples/seed_rotor.toml";

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ambrotor"))
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = exe().args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// A second request with the same parameters returns the result already computed (the same
/// allocation), other parameters a new one; the FE model is meshed once.
#[test]
fn a_study_computes_each_stage_once() {
    let s = Study::load(EXAMPLE.as_ref()).unwrap();
    let opts = ModalOptions::default();
    let speeds = [0.0, 100.0, 200.0];
    let a = s.campbell(&speeds, &opts, None).unwrap();
    let b = s.campbell(&speeds, &opts, None).unwrap();
    assert!(Arc::ptr_eq(&a, &b));
    let c = s.campbell(&speeds[..2], &opts, None).unwrap();
    assert!(!Arc::ptr_eq(&a, &c));
    assert!(std::ptr::eq(s.model(), s.model()));
    let m1 = s.modes(0.0, &opts).unwrap();
    assert!(Arc::ptr_eq(&m1, &s.modes(0.0, &opts).unwrap()));
    assert!(std::ptr::eq(s.erom().unwrap(), s.erom().unwrap()));
}

/// `report --json` prints one JSON document with every section under its name, and no table.
#[test]
fn report_json_is_one_document() {
    let dir = tempfile::tempdir().unwrap();
    let o = exe()
        .args([
            "--quiet",
            "report",
            EXAMPLE,
            "--json",
            "--no-runup",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["info", "modes", "campbell", "erom", "design", "thrust"] {
        assert!(v[k].is_object(), "no {k} in {v}");
    }
    assert!(v["info"]["mass_kg"].as_f64().unwrap() > 10.0);
    assert!(dir.path().join("report.html").exists());
    // --quiet: no "wrote FILE" lines.
    assert!(!String::from_utf8_lossy(&o.stderr).contains("wrote"));
}

/// `frf --speed -100` is a speed (no `=` needed); `--rpm --speed 6000` is 100 Hz, the same
/// computation bit for bit.
#[test]
fn frf_negative_speed_and_rpm() {
    let base = [
        "frf", EXAMPLE, "--input", "B2_x", "--output", "B1_x", "--json",
    ];
    let neg = json(&[&base[..], &["--speed", "-100", "--points", "20"]].concat());
    assert_eq!(neg["speed_hz"].as_f64(), Some(-100.0));
    let hz = json(&[&base[..], &["--speed", "100", "--points", "20"]].concat());
    let rpm = json(&[&base[..], &["--rpm", "--speed", "6000", "--points", "20"]].concat());
    assert_eq!(rpm["speed_hz"].as_f64(), Some(100.0));
    assert_eq!(rpm["magnitude_m_per_n"], hz["magnitude_m_per_n"]);
}

/// At rest the two modes of each degenerate pair are labelled backward, forward whatever
/// `--count` (the basis size changes with it).
#[test]
fn degenerate_pair_labels_at_rest_follow_no_count() {
    for count in ["2", "3", "8", "12"] {
        let v = json(&["modes", EXAMPLE, "--json", "--count", count]);
        let whirl: Vec<&str> = v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["whirl"].as_str().unwrap())
            .collect();
        assert_eq!(&whirl[..2], ["backward", "forward"], "--count {count}");
    }
}
