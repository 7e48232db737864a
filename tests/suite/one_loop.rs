//! One loop for every output when the rotor file gives no `sample_rate_hz`: the library's
//! `Study::load`, the CLI's `design --json`, `simulate --json` and `export-controller` all
//! analyse the DSP at the one documented default rate (`control::DEFAULT_SAMPLE_RATE_HZ`),
//! and the analog loop only when asked for. The CLI's JSON is the serde of the same study
//! results: verdicts compare exactly, figures to round-off ([`same`]).

use ambrotor::control::{RateSource, DEFAULT_SAMPLE_RATE_HZ};
use ambrotor::study::Study;
use std::path::Path;
use std::process::Command;

const SPEEDS: &str = "0:400:5";

/// The compressor example with its `[controller.chain] sample_rate_hz` line removed, in `dir`
/// (its DSP runs at 10 kHz, the default: the loop stays one whose PID levitates, so that the
/// whole design runs; the seed rotor's PID is unstable at 10 kHz and its design is refused, by
/// the library and the CLI alike).
fn without_rate(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string("examples/compressor.toml").unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("sample_rate_hz"))
        .collect();
    assert_eq!(
        kept.len() + 1,
        text.lines().count(),
        "one rate line removed"
    );
    let p = dir.join("compressor_no_rate.toml");
    std::fs::write(&p, kept.join("\n")).unwrap();
    p
}

fn cli(args: &[&str], file: &Path) -> std::process::Output {
    let o = Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .arg(args[0])
        .arg(file)
        .args(&args[1..])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// `a` and `b` equal: every string, flag and list length exactly, every number to 1e-6 of its
/// size. The CLI and this test are two processes whose multithreaded reductions may sum in
/// another order, so a pole's last bits can differ (seen: 1 ulp of a spectral radius); another
/// loop (the analog one, another rate) moves the poles by far more than 1e-6. Residuals and
/// round-off estimates are round-off themselves and are not compared. Text that prints a
/// number compares exactly: its few digits do not see the last bits.
fn same(path: &str, a: &serde_json::Value, b: &serde_json::Value) {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let skip = path.contains("residual") || path.contains("round_off");
            assert!(
                skip || (x - y).abs() <= 1e-6 * x.abs().max(y.abs()),
                "{path}: {x} vs {y}"
            );
        }
        (V::Array(x), V::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                same(&format!("{path}[{i}]"), u, v);
            }
        }
        (V::Object(x), V::Object(y)) => {
            let keys = |m: &serde_json::Map<String, V>| m.keys().cloned().collect::<Vec<_>>();
            assert_eq!(keys(x), keys(y), "{path}");
            for (k, u) in x {
                same(&format!("{path}.{k}"), u, &y[k]);
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// The library's study of a file without a rate is the loop at the default rate (not the
/// analog loop), and `design --json` prints the document of that study: every verdict and
/// list exactly, every figure to round-off ([`same`]). The analog study, asked for, is another
/// loop.
#[test]
fn a_file_without_a_rate_is_one_loop_for_the_library_and_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let file = without_rate(dir.path());
    let speeds: Vec<f64> = (0..5).map(|i| 100.0 * i as f64).collect();
    let study = Study::load(&file).unwrap();
    let lab = study.loop_as_built();
    assert_eq!(lab.sample_rate_hz, Some(DEFAULT_SAMPLE_RATE_HZ));
    assert_eq!(lab.rate_source, RateSource::Default);
    let d = study.design(&speeds).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    assert_eq!(w.sample_time_s, Some(1.0 / DEFAULT_SAMPLE_RATE_HZ));
    let library = serde_json::to_value(study.design_document(&speeds).unwrap()).unwrap();
    let o = cli(&["design", "--json", "--speeds", SPEEDS], &file);
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["stable", "stable_pid", "stable_lqg", "unstable_speeds_hz"] {
        assert_eq!(printed[key], library[key], "{key}");
    }
    for kind in ["pid", "lq", "lqg"] {
        for key in ["stable", "unstable_speeds_hz", "judged_on"] {
            let (a, b) = (
                &printed["verdicts"][kind][key],
                &library["verdicts"][kind][key],
            );
            assert_eq!(a, b, "{kind} {key}");
        }
    }
    assert_eq!(printed["loop_as_built"], library["loop_as_built"]);
    same("", &printed, &library);
    assert_eq!(printed["loop_as_built"]["rate_source"], "default");
    let analog = Study::load_as_built(&file, true).unwrap();
    assert_eq!(analog.loop_as_built().rate_source, RateSource::Analog);
    let wa = analog.design(&speeds).unwrap();
    assert_eq!(
        wa.analyses.whole_rotor.as_ref().unwrap().sample_time_s,
        None
    );
}

/// The simulation and the exported controller of that file run at the same default rate, and
/// every text output says so on a line of its own.
#[test]
fn simulate_and_export_run_the_default_rate() {
    let dir = tempfile::tempdir().unwrap();
    let file = without_rate(dir.path());
    let args = [
        "simulate",
        "levitation",
        "--controller",
        "pid",
        "--duration",
        "0.01",
    ];
    let mut json = args.to_vec();
    json.push("--json");
    let v: serde_json::Value = serde_json::from_slice(&cli(&json, &file).stdout).unwrap();
    assert_eq!(v["sample_rate_hz"].as_f64(), Some(DEFAULT_SAMPLE_RATE_HZ));
    let text = String::from_utf8(cli(&args, &file).stdout).unwrap();
    let line = "loop as built: sampled at 10000 Hz (the default DSP rate";
    assert!(text.contains(line), "{text}");
    let out = dir.path().join("export");
    let mut export = vec!["export-controller", "--controller", "pid", "--out"];
    export.push(out.to_str().unwrap());
    let o = cli(&export, &file);
    assert!(String::from_utf8_lossy(&o.stdout).contains(line));
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("pid/controller.json")).unwrap())
            .unwrap();
    assert_eq!(c["sample_rate_hz"].as_f64(), Some(DEFAULT_SAMPLE_RATE_HZ));
}
