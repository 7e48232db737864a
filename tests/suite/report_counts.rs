//! One `report` of the example computes each expensive stage as few times as its sections need,
//! counted where the stage is computed (`ambrotor::computations`, written by the report as
//! `computations.json`), and every JSON file it writes names the same critical speeds.

use std::path::Path;

/// Every number under a key that names the critical speeds (`critical_speeds_hz`,
/// `critical_speed_hz`, `passed_critical_speeds_hz`), with its file and path; the full lists
/// (key `critical_speeds_hz`) apart. (`closed_loop_critical_speeds_hz`, the closed loop's 1×
/// crossings per controller, is another quantity on this tree and is not collected.)
#[derive(Default)]
struct Named {
    values: Vec<(String, f64)>,
    lists: Vec<(String, Vec<f64>)>,
}

fn collect(v: &serde_json::Value, path: &str, out: &mut Named) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{path}/{k}");
                if [
                    "critical_speeds_hz",
                    "critical_speed_hz",
                    "passed_critical_speeds_hz",
                ]
                .contains(&k.as_str())
                {
                    let xs: Vec<f64> = match x {
                        serde_json::Value::Array(a) => {
                            a.iter().map(|y| y.as_f64().expect("a speed")).collect()
                        }
                        y => vec![y.as_f64().expect("a speed")],
                    };
                    out.values.extend(xs.iter().map(|&s| (p.clone(), s)));
                    if k == "critical_speeds_hz" {
                        out.lists.push((p.clone(), xs));
                    }
                }
                collect(x, &p, out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                collect(x, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

fn json_files(dir: &Path) -> Vec<(String, serde_json::Value)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            let v = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            (name, v)
        })
        .collect()
}

/// The README's main command: the rotor-only Campbell diagram is computed once for the
/// Campbell section and the page (the paper table reads the same diagram); the design once.
/// Besides, on this tree, the design computes the open-loop diagram of its critical speeds on
/// its own grid, and the run-up and the rejection section each design their controllers again
/// (`sim::ControlDesign`, with its own critical-speed diagram): 4 Campbell diagrams and 3
/// designs in all. Any further recomputation fails the count.
///
/// The critical speeds: every list and value in every JSON file equals one of the design's
/// within 1e-10 relative. The diagrams on different speed grids bracket each crossing
/// differently and Newton stops at different iterates (measured up to 9e-12 relative apart);
/// the reduced rotor's diagram instead of the full model's moves them by 9e-9, which fails.
#[test]
fn one_report_computes_each_stage_once_and_names_one_set_of_critical_speeds() {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(["--quiet", "report", "examples/seed_rotor.toml", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = json_files(dir.path());
    let counts = &files
        .iter()
        .find(|(n, _)| n == "computations.json")
        .unwrap()
        .1;
    assert_eq!(counts["campbell"], 4, "{counts}");
    assert_eq!(counts["design"], 3, "{counts}");

    let mut named: Vec<(String, Named)> = Vec::new();
    for (name, v) in &files {
        let mut n = Named::default();
        collect(v, "", &mut n);
        if !n.values.is_empty() {
            named.push((name.clone(), n));
        }
    }
    let names: Vec<&str> = named.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["campbell.json", "design.json", "runup.json"]);
    let design = &named[1].1.lists[0];
    assert_eq!(design.0, "/critical_speeds_hz");
    let reference = &design.1;
    assert_eq!(reference.len(), 3, "{reference:?}");
    let same = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-10;
    for (file, n) in &named {
        for (path, list) in &n.lists {
            assert_eq!(list.len(), reference.len(), "{file}{path}: {list:?}");
            for (a, b) in list.iter().zip(reference) {
                assert!(same(*a, *b), "{file}{path}: {a} against {b}");
            }
        }
        for (path, s) in &n.values {
            assert!(
                reference.iter().any(|r| same(*s, *r)),
                "{file}{path}: {s} is none of {reference:?}"
            );
        }
    }
}
