//! Property suite: the example rotor files mutated by a seeded generator (numbers set to 0,
//! negative, huge, tiny, nan/inf; keys removed; wrong types; duplicated tables; long and
//! strange names; values scaled) and run through the library's front door: load → info (mass
//! properties) → modes at rest → EROM, and every case through the binary as `info`, `modes` and
//! `erom --json`. Each run must end in a clean error naming file:line:col and the key, or in a
//! success whose numbers (every number of the JSON document) are all finite; never a panic
//! (or, for the binary, an abort).
//!
//! 300 cases (the seed rotor, the UFU rig and the compressor in turn) run in CI;
//! `faults_property_nightly` (ignored) runs 3000 and adds `design` and `campbell` through the
//! binary for every 50th case.

use ambrotor::erom::Erom;
use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;
use ambrotor::modal::{ModalOptions, Modes};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// A reproducible generator (64-bit LCG, Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) % n as u64) as usize
    }
}

const VALUES: &[&str] = &[
    "0",
    "0.0",
    "-0.0",
    "-1.0",
    "-1e5",
    "1e308",
    "1.797e308",
    "-1.797e308",
    "1e-308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "\"text\"",
    "[]",
    "[1.0, 2.0]",
    "true",
    "{}",
    "1e20",
    "3",
    "-3",
    "99999999999999999999",
    "\"\"",
    "[[1.0]]",
];

const NAMES: &[&str] = &[
    "\"B2 */ extern int x; /*\"",
    "\"<script>alert(1)</script>\"",
    "\"\\u202e reversed\"",
    "\"a\\nb\"",
    "\"\"",
    "\"../../etc/passwd\"",
];

/// One mutation of `text` and its description.
fn mutate(text: &str, rng: &mut Lcg) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let values: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim_start();
            !l.starts_with('#') && !l.starts_with('[') && l.contains(" = ")
        })
        .collect();
    let headers: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].starts_with('['))
        .collect();
    let i = values[rng.below(values.len())];
    let (key, value) = lines[i].split_once(" = ").unwrap();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let what = match rng.below(7) {
        0..=2 => {
            let v = VALUES[rng.below(VALUES.len())];
            out[i] = format!("{key} = {v}");
            format!("line {}: {key} = {v}", i + 1)
        }
        3 => {
            out.remove(i);
            format!("line {}: {key} removed", i + 1)
        }
        4 => {
            // Duplicate a table (its header and the lines up to the next header).
            let h = headers[rng.below(headers.len())];
            let end = headers
                .iter()
                .copied()
                .find(|&j| j > h)
                .unwrap_or(lines.len());
            let block: Vec<String> = out[h..end].to_vec();
            out.extend(block);
            format!("table at line {} duplicated", h + 1)
        }
        5 => {
            let name = if rng.below(2) == 0 {
                format!("\"{}\"", "n".repeat(5000))
            } else {
                NAMES[rng.below(NAMES.len())].to_string()
            };
            match values
                .iter()
                .find(|&&j| lines[j].trim_start().starts_with("name = "))
            {
                Some(&j) if rng.below(2) == 0 => {
                    out[j] = format!("name = {name}");
                    format!("line {}: name = {}", j + 1, &name[..name.len().min(40)])
                }
                _ => {
                    out[i] = format!("{key} = {name}");
                    format!("line {}: {key} = {}", i + 1, &name[..name.len().min(40)])
                }
            }
        }
        _ => {
            let f = ["1e3", "1e-3", "1e12", "1e-12", "-1"][rng.below(5)];
            match value.trim().parse::<f64>() {
                Ok(x) => {
                    let scaled = x * f.parse::<f64>().unwrap();
                    out[i] = format!("{key} = {scaled:e}");
                    format!("line {}: {key} × {f}", i + 1)
                }
                Err(_) => format!("line {}: unchanged", i + 1),
            }
        }
    };
    (out.join("\n") + "\n", what)
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The front door on one text: Err(description) when a property fails.
fn front_door(text: &str) -> Result<(), String> {
    let spec = match parse_rotor(text, "mut.toml") {
        Err(e) => {
            let msg = e.to_string();
            let ok = e.line().is_some_and(|l| l >= 1)
                && e.key().is_some_and(|k| !k.is_empty())
                && msg.starts_with("mut.toml:");
            return if ok {
                Ok(())
            } else {
                Err(format!("unclear error: {msg}"))
            };
        }
        Ok(s) => s,
    };
    let _ = ambrotor::input::plausibility_warnings(&spec);
    let model = FeModel::new(&spec);
    let mp = model.mass_properties();
    let props = [
        mp.mass_kg,
        mp.cg_z_m,
        mp.diametral_inertia_kg_m2,
        mp.polar_inertia_kg_m2,
        spec.length(),
    ];
    if !all_finite(&props) {
        return Err(format!("accepted, but mass properties {props:?}"));
    }
    if let Ok(modes) = Modes::compute(&model, 0.0, &ModalOptions::default()) {
        for m in &modes.modes {
            if !all_finite(&[m.frequency_hz, m.damping_ratio]) {
                return Err(format!("mode {} Hz, ζ {}", m.frequency_hz, m.damping_ratio));
            }
        }
    }
    if let Ok(erom) = Erom::identify(&spec, &model) {
        for e in erom.elements.iter().chain([&erom.reference]) {
            let v = [
                e.mass_kg,
                e.inertia_x_kg_m2,
                e.inertia_y_kg_m2,
                e.inertia_z_kg_m2,
            ];
            if !all_finite(&v) {
                return Err(format!("EROM element {}: {v:?}", e.name));
            }
        }
    }
    Ok(())
}

/// Where a JSON document holds a null or a non-finite number (serde writes a NaN or an
/// infinity as null) at a path (indices dropped: `ambs.current_limit`) not in `optional`: that
/// path. `optional` holds the paths where the unmutated example already has a null (an
/// optional key it does not give).
fn non_finite(v: &serde_json::Value, at: &str, optional: &[String]) -> Option<String> {
    use serde_json::Value;
    match v {
        Value::Null => (!optional.iter().any(|o| o == at)).then(|| at.to_string()),
        Value::Number(n) => (!n.as_f64().is_some_and(f64::is_finite)).then(|| at.to_string()),
        Value::Array(a) => a.iter().find_map(|x| non_finite(x, at, optional)),
        Value::Object(o) => o
            .iter()
            .find_map(|(k, x)| non_finite(x, &format!("{at}.{k}"), optional)),
        _ => None,
    }
}

/// The keys a mutation description (`line 164: current_limit removed; …`) says were removed.
fn removed_keys(what: &str) -> Vec<&str> {
    what.split("; ")
        .filter_map(|w| w.strip_suffix(" removed")?.rsplit(": ").next())
        .collect()
}

/// The paths of `v`'s nulls (indices dropped).
fn nulls(v: &serde_json::Value, at: &str, out: &mut Vec<String>) {
    use serde_json::Value;
    match v {
        Value::Null => out.push(at.to_string()),
        Value::Array(a) => a.iter().for_each(|x| nulls(x, at, out)),
        Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| nulls(x, &format!("{at}.{k}"), out)),
        _ => {}
    }
}

/// `ambrotor <command> --json` through the binary: exit 0 with a JSON document of finite
/// numbers only (nulls only where the example has them), or exit 1 with an `error:` message
/// (one about the rotor file names its line, column and key); never a panic (101) or an
/// abort (a signal). The document on success.
fn binary_json(
    args: &[&str],
    p: &std::path::Path,
    optional: &[String],
) -> Result<Option<serde_json::Value>, String> {
    let (code, doc, err) = run_json(args, p);
    let cmd = args.join(" ");
    match code {
        Some(0) => {
            let doc = doc.ok_or_else(|| format!("{cmd}: no JSON document on stdout"))?;
            match non_finite(&doc, "", optional) {
                Some(at) => Err(format!("{cmd} --json: {at} is not a finite number")),
                None => Ok(Some(doc)),
            }
        }
        Some(1) => {
            let name = p.display().to_string();
            match err.lines().find_map(|l| l.strip_prefix("error: ")) {
                Some(e) if !e.starts_with(&name) || e.contains('`') => Ok(None),
                _ => Err(format!("{cmd}: unclear error: {err}")),
            }
        }
        other => Err(format!("{cmd} exited {other:?}: {err}")),
    }
}

/// `ambrotor <command> --json FILE`: the exit code, the document on stdout and stderr.
fn run_json(
    args: &[&str],
    p: &std::path::Path,
) -> (Option<i32>, Option<serde_json::Value>, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(args)
        .arg("--json")
        .arg(p)
        .output()
        .unwrap();
    let doc = serde_json::from_slice(&o.stdout).ok();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    (o.status.code(), doc, err)
}

/// The commands every case runs through the binary, and the heavier ones a nightly run adds
/// for every 50th case.
const BINARY: &[&[&str]] = &[&["info"], &["modes"], &["erom"]];
const HEAVY: &[&[&str]] = &[&["design"], &["campbell", "--speeds", "0:400:5"]];

fn run_cases(cases: usize, seed: u64, heavy: bool) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    let bases = ["seed_rotor.toml", "ufu_amb_rig.toml", "compressor.toml"]
        .map(|f| std::fs::read_to_string(root.join(f)).unwrap());
    let dir = tempfile::tempdir().unwrap();
    let commands: Vec<&[&str]> = BINARY.iter().chain(HEAVY).copied().collect();
    // The nulls of each unmutated example's documents (of the heavy commands only when run).
    let optional: Vec<Vec<Vec<String>>> = bases
        .iter()
        .enumerate()
        .map(|(b, text)| {
            let p = dir.path().join(format!("base{b}.toml"));
            std::fs::write(&p, text).unwrap();
            let ran = if heavy { commands.len() } else { BINARY.len() };
            commands[..ran]
                .iter()
                .map(|args| {
                    let mut out = Vec::new();
                    if let (Some(0), Some(doc), _) = run_json(args, &p) {
                        nulls(&doc, "", &mut out);
                    }
                    out
                })
                .collect()
        })
        .collect();
    let mut rng = Lcg(seed);
    let mut failures = Vec::new();
    for case in 0..cases {
        let base = &bases[case % bases.len()];
        let (text, what) = mutate(base, &mut rng);
        // Two mutations in one case now and then.
        let (text, what) = if rng.below(4) == 0 {
            let (t, w) = mutate(&text, &mut rng);
            (t, format!("{what}; {w}"))
        } else {
            (text, what)
        };
        let r = catch_unwind(AssertUnwindSafe(|| front_door(&text)));
        match r {
            Ok(Ok(())) => {}
            Ok(Err(e)) => failures.push(format!("case {case} ({what}): {e}")),
            Err(p) => {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                failures.push(format!("case {case} ({what}): PANIC {msg}"));
            }
        }
        let p = dir.path().join(format!("case{case}.toml"));
        std::fs::write(&p, &text).unwrap();
        let ran = if heavy && case % 50 == 0 {
            commands.len()
        } else {
            BINARY.len()
        };
        for (c, args) in commands.iter().enumerate().take(ran) {
            // An optional key the mutation removed may be null wherever the document names it.
            let mut optional = optional[case % bases.len()][c].clone();
            let removed = removed_keys(&what);
            let doc = (!removed.is_empty())
                .then(|| run_json(args, &p).1)
                .flatten();
            if let Some(doc) = doc {
                let mut all = Vec::new();
                nulls(&doc, "", &mut all);
                optional.extend(
                    all.into_iter()
                        .filter(|at| removed.iter().any(|k| at.ends_with(&format!(".{k}")))),
                );
            }
            if let Err(e) = binary_json(args, &p, &optional) {
                failures.push(format!("case {case} ({what}): {e}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn faults_property_ci() {
    run_cases(300, 0x0a3b_5eed, false);
}

#[test]
#[ignore = "nightly: 3000 mutated rotor files, design and campbell every 50th"]
fn faults_property_nightly() {
    run_cases(3000, 0x00c0_ffee, true);
}
