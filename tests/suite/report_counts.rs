//! One `report` of the example computes each expensive stage as few times as its sections need,
//! counted where the stage is computed (`ambrotor::computations`, written by the report as
//! `computations.json`), and every JSON file it writes names the same critical speeds; its page
//! speaks of the example only (the UFU rig's page holds none of its numbers), its captions
//! written from its own design.

use std::path::Path;

/// Every number under a key that names the critical speeds (`critical_speeds_hz`,
/// `critical_speed_hz`, `passed_critical_speeds_hz`, the `speed_hz` of each `critical_speeds`
/// row), with its file and path; the full lists (key `critical_speeds_hz`) apart.
/// (`closed_loop_critical_speeds_hz`, the closed loop's 1× crossings per controller, is the
/// reference of the run-up's values and is not collected.)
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
                    "lq_target_speeds_hz",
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
                    if k == "critical_speeds_hz" || k == "lq_target_speeds_hz" {
                        out.lists.push((p.clone(), xs));
                    }
                }
                // The crossings a run-up reached (and the Campbell diagram's rows), each an
                // object with its speed.
                if let (true, serde_json::Value::Array(a)) = (k == "critical_speeds", x) {
                    let speeds = a.iter().filter_map(|c| c["speed_hz"].as_f64());
                    out.values.extend(speeds.map(|s| (p.clone(), s)));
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

/// `ambrotor --quiet report ROTOR --out DIR` into a new temporary DIR, asserted successful.
fn report(rotor: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(["--quiet", "report", rotor, "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir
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

/// The README's main command computes one open-loop Campbell diagram and one control design:
/// the Campbell section, the page (the paper table reads the same diagram) and the design's
/// critical speeds read one diagram (the section is drawn on the design's critical-speed
/// grid), and the run-up and the rejection section run the design's controllers
/// (`ControlDesign::of_design`: no tuning, no diagram of their own). Any recomputation fails
/// the count.
///
/// The critical speeds: every list in every JSON file equals the design's within 1e-10
/// relative (one diagram: in fact equal), and every single value (a run-up's crossings,
/// passed or not, and its API 617 rows) is one of the design's: the rotor-only list or a
/// controller's closed-loop crossings with 1× (`closed_loop_critical_speeds_hz`, the loop as
/// built: what a run-up traverses).
///
/// Then the page (see [`the_ufu_rigs_page_holds_none_of_the_examples_numbers`]), on the same
/// report of the example, and the UFU rig's report, which also computes one Campbell diagram
/// and one design and names one set of critical speeds.
#[test]
fn one_report_computes_each_stage_once_and_names_one_set_of_critical_speeds() {
    let dir = report("examples/seed_rotor.toml");
    let files = json_files(dir.path());
    one_campbell_and_one_design(&files);
    one_set_of_critical_speeds(&files, 3);
    runups_traverse_the_designs_crossings(&files);
    let ufu = report("examples/ufu_amb_rig.toml");
    the_ufu_rigs_page_holds_none_of_the_examples_numbers(&dir, &ufu);
    the_runup_section_says_where_the_rotor_is(&dir);
    the_ufu_rigs_page_names_its_controller(&ufu);
    let ufu_files = json_files(ufu.path());
    one_campbell_and_one_design(&ufu_files);
    one_set_of_critical_speeds(&ufu_files, 3);
}

/// The compressor's report as the example's: one open-loop Campbell diagram and one control
/// design, though it has a section more, API 617 Level I stability (its `[[impeller]]`), whose
/// loop is the design's controller (`Study::stability` on the study's design, no synthesis of
/// its own); every JSON file names the design's critical speeds.
#[test]
fn the_compressors_report_computes_one_design_for_every_section() {
    let dir = report("examples/compressor.toml");
    let files = json_files(dir.path());
    one_campbell_and_one_design(&files);
    one_set_of_critical_speeds(&files, 1);
    let page = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(
        page.contains("API 617 Level I screening"),
        "no Level I section on the compressor's page"
    );
}

/// `computations.json` of a report counts one Campbell diagram and one design (one PID tuning and
/// one controller synthesis), whose LQ weight
/// and Kalman recovery were each searched once (the run-up took the design's).
fn one_campbell_and_one_design(files: &[(String, serde_json::Value)]) {
    let counts = &files
        .iter()
        .find(|(n, _)| n == "computations.json")
        .unwrap()
        .1;
    assert_eq!(counts["campbell"], 1, "{counts}");
    assert_eq!(counts["design"], 1, "{counts}");
    assert_eq!(counts["synthesis"], 1, "{counts}");
    assert_eq!(counts["weight_search"], 1, "{counts}");
    assert_eq!(counts["recovery_search"], 1, "{counts}");
}

/// The critical speeds of a report's JSON files are one set (see
/// [`one_report_computes_each_stage_once_and_names_one_set_of_critical_speeds`]): the design's
/// list has `count` speeds.
fn one_set_of_critical_speeds(files: &[(String, serde_json::Value)], count: usize) {
    let mut named: Vec<(String, Named)> = Vec::new();
    for (name, v) in files {
        let mut n = Named::default();
        collect(v, "", &mut n);
        if !n.values.is_empty() {
            named.push((name.clone(), n));
        }
    }
    let names: Vec<&str> = named.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["campbell.json", "design.json", "runup.json"]);
    let design = &named[1].1.lists[0];
    assert_eq!(design.0, "/lq_target_speeds_hz");
    let reference = &design.1;
    assert_eq!(reference.len(), count, "{reference:?}");
    let same = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-10;
    let crossings = &files.iter().find(|(n, _)| n == "design.json").unwrap().1
        ["closed_loop_critical_speeds_hz"];
    let mut values = reference.clone();
    for kind in ["pid", "lq", "lqg"] {
        let list = crossings[kind].as_array().unwrap();
        assert!(!list.is_empty(), "{kind}: no closed-loop crossing");
        values.extend(list.iter().map(|c| c["speed_hz"].as_f64().unwrap()));
    }
    for (file, n) in &named {
        for (path, list) in &n.lists {
            assert_eq!(list.len(), reference.len(), "{file}{path}: {list:?}");
            for (a, b) in list.iter().zip(reference) {
                assert!(same(*a, *b), "{file}{path}: {a} against {b}");
            }
        }
        for (path, s) in &n.values {
            assert!(
                values.iter().any(|r| same(*s, *r)),
                "{file}{path}: {s} is none of {values:?}"
            );
        }
    }
}

/// Each run-up's critical speeds are its controller's closed-loop crossings in the design (the
/// loop as built), every one the ramp reached from 0 Hz traversed, and each traversed one not
/// passed says why, in the row and in the run's verdict.
fn runups_traverse_the_designs_crossings(files: &[(String, serde_json::Value)]) {
    let file = |name: &str| &files.iter().find(|(n, _)| n == name).unwrap().1;
    let (design, runup) = (file("design.json"), file("runup.json"));
    let runs = runup["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for run in runs {
        let s = &run["summary"];
        let kind = s["controller"].as_str().unwrap();
        assert_eq!(s["critical_speeds_from"], "closed_loop", "{kind}");
        let own: Vec<f64> = design["closed_loop_critical_speeds_hz"][kind]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["speed_hz"].as_f64().unwrap())
            .collect();
        let rows = s["critical_speeds"].as_array().unwrap();
        assert!(!rows.is_empty(), "{kind}");
        let verdict = s["verdict"].as_str().unwrap();
        for c in rows {
            let f = c["speed_hz"].as_f64().unwrap();
            assert!(own.contains(&f), "{kind}: {f} Hz is none of {own:?}");
            assert_eq!(c["traversed"], true, "{kind}: {c}");
            match c["not_passed"].as_str() {
                Some(why) => {
                    assert_eq!(c["passed"], false);
                    assert!(
                        verdict.contains(&format!("did not pass {f:.1} Hz")),
                        "{verdict}"
                    );
                    assert!(!why.is_empty());
                }
                None => assert_eq!(c["passed"], true, "{kind}: {c}"),
            }
        }
    }
}

/// The page's prose: paragraphs, figure and table captions and headings, without the inlined
/// figures, the style sheet and the tables' cells (which are data by construction).
fn prose(page: &str) -> String {
    let mut out = String::new();
    for (open, close) in [
        ("<p>", "</p>"),
        ("<figcaption>", "</figcaption>"),
        ("<caption>", "</caption>"),
        ("<h1>", "</h1>"),
        ("<h2>", "</h2>"),
    ] {
        let mut rest = page;
        while let Some(i) = rest.find(open) {
            let tail = &rest[i + open.len()..];
            let j = tail.find(close).unwrap_or(tail.len());
            let text = &tail[..j];
            // Inlined figures sit inside <figure>, not in the caption; drop any markup left.
            let mut plain = String::new();
            let mut in_tag = false;
            for c in text.chars() {
                match c {
                    '<' => in_tag = true,
                    '>' => in_tag = false,
                    c if !in_tag => plain.push(c),
                    _ => {}
                }
            }
            out += &plain;
            out += " | ";
            rest = &tail[j..];
        }
    }
    out
}

/// The numbers of a text with a decimal point or of three digits or more (`158.8`, `0.115`,
/// `189`): the ones that name a property of a rotor rather than a count.
fn numbers(text: &str) -> std::collections::BTreeSet<String> {
    let b = text.as_bytes();
    let mut out = std::collections::BTreeSet::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.' || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        let n = text[i..j].trim_end_matches('.');
        let next_word = j < b.len() && (b[j].is_ascii_alphabetic() || b[j] == b'_');
        if !next_word && (n.contains('.') || n.len() >= 3) {
            out.insert(n.to_string());
        }
        i = j;
    }
    out
}

/// The UFU rig's report speaks only of the UFU rig: no number of the example's page prose
/// appears in its page prose but those that are genuinely the same on both (each named below).
/// The example's rest-response caption states its own design's loop damping (the equivalent
/// bearings fitted with the loop's ζ, design.json), not a number written into the program.
fn the_ufu_rigs_page_holds_none_of_the_examples_numbers(
    seed: &tempfile::TempDir,
    ufu: &tempfile::TempDir,
) {
    let page =
        |d: &tempfile::TempDir| std::fs::read_to_string(d.path().join("report.html")).unwrap();
    let (seed_page, ufu_page) = (prose(&page(seed)), prose(&page(ufu)));
    let seed_numbers = numbers(&seed_page);
    assert!(seed_numbers.len() > 40, "{seed_numbers:?}");
    // Genuinely the same: the standards' names (ISO 14839-3, ISO 21940-11, API 617) and
    // ISO 14839-3's zone A limit |S| = 3 in dB, the unbalance grade G 2.5; both files' 20 kHz loop and the sample rates
    // 1.5 to 8 times it that the remedy searches; the report's 0-400 Hz range and its ramp of
    // 10 × the files' 40 Hz/s; 10 kHz, the example's FE convergence limit and the rig's
    // sensor bandwidth.
    let same = [
        "14839", "21940", "617", "2.5", "9.5", "20000", "30000", "160000", "400", "10000",
    ];
    let ufu_numbers = numbers(&ufu_page);
    let shared: Vec<&String> = ufu_numbers
        .intersection(&seed_numbers)
        .filter(|n| !same.contains(&n.as_str()))
        .collect();
    assert!(
        shared.is_empty(),
        "the example's numbers on the UFU page: {shared:?}"
    );

    let design: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(seed.path().join("design.json")).unwrap())
            .unwrap();
    let modes = design["equivalent_bearings"]["loop_damping"]["rigid_modes"]
        .as_array()
        .unwrap();
    let zeta = |k: usize| modes[k]["damping_ratio"].as_f64().unwrap();
    let stated = format!("ζ {:.2} and {:.3}", zeta(0), zeta(1));
    assert!(seed_page.contains(&stated), "{stated} not in the caption");
}

/// The run-up section renders, per controller, its largest displacement at each AMB against
/// that AMB's air gap (runup.json `max_amb_displacement_m`, `amb_air_gaps_m`, in the page's
/// words and rounding), whether it left the gap (the example's runs stay inside: `left_gap`
/// null, the cell `no`), and the static operating point of each controller at each AMB.
fn the_runup_section_says_where_the_rotor_is(seed: &tempfile::TempDir) {
    let page = std::fs::read_to_string(seed.path().join("report.html")).unwrap();
    let runup: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(seed.path().join("runup.json")).unwrap())
            .unwrap();
    for h in [
        "<th>largest displacement at each AMB (of its air gap)</th>",
        "<th>left the air gap</th>",
        "<th>closed-loop crossings with 1× in the run [Hz] (F forward, B backward)</th>",
    ] {
        assert!(page.contains(h), "no column {h}");
    }
    assert!(page.contains("Static operating point per controller and AMB at the run's start speed"));
    let ambs = runup["ambs"].as_array().unwrap();
    let gaps = runup["amb_air_gaps_m"].as_array().unwrap();
    assert_eq!(ambs.len(), 2);
    for run in runup["runs"].as_array().unwrap() {
        let s = &run["summary"];
        assert!(s["left_gap"].is_null());
        let cells: Vec<String> = ambs
            .iter()
            .zip(gaps)
            .zip(s["max_amb_displacement_m"].as_array().unwrap())
            .map(|((a, g), d)| {
                let (g, d) = (g.as_f64().unwrap(), d.as_f64().unwrap());
                format!(
                    "{}: {:.1} µm ({:.1} % of its {:.0} µm gap)",
                    a.as_str().unwrap(),
                    1e6 * d,
                    100.0 * d / g,
                    1e6 * g
                )
            })
            .collect();
        // (A long cell carries a class: the cell is matched from its text on.)
        let cell = format!(">{}</td><td>no</td>", cells.join("; "));
        assert!(page.contains(&cell), "no cell {cell}");
        let sp = &s["static_point"];
        let controller = s["controller"].as_str().unwrap();
        assert_eq!(sp["ambs"].as_array().unwrap().len(), 2, "{controller}");
    }
    // One static row per controller and AMB, under the table's caption.
    let table = page
        .split("Static operating point per controller and AMB")
        .nth(1)
        .unwrap();
    let table = &table[..table.find("</table>").unwrap()];
    assert_eq!(table.matches("<tr><td>").count(), 6, "{table}");
}

/// The UFU rig runs transfer functions: its page never calls its controller the paper's
/// double lead-lag of eq. 27, and its run-up names the file's law.
fn the_ufu_rigs_page_names_its_controller(ufu: &tempfile::TempDir) {
    let page = std::fs::read_to_string(ufu.path().join("report.html")).unwrap();
    let text = prose(&page);
    for paper in ["eq. 27", "double lead-lag"] {
        assert!(!page.contains(paper), "the UFU page says {paper}");
    }
    assert!(
        text.contains("transfer function alone (the file's transfer-function controller)"),
        "the run-up does not name the file's law"
    );
}
