//! Bad input and faults, one test (or a few) per class: a statically unstable support, code
//! injected into the exported C, sizes nobody checked, failed writes to stdout and stderr,
//! half-written and colliding files, overflowing derived quantities, diagnostics, one
//! controller's failure, and the messages a user needs. Each asserts the clean outcome (an
//! error naming the key, or a success) where the tool used to panic, abort or mislead.

use ambrotor::input::parse_rotor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn seed_text() -> String {
    crate::common::paper_example_text()
}

fn ambrotor(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(args)
        .output()
        .unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The example with one bearing appended.
fn with_bearing(kxx: f64, kyy: f64) -> String {
    format!(
        "{}\n[[bearing]]\nname = \"soft\"\nz = 0.1\nkxx = {kxx:e}\nkyy = {kyy:e}\n",
        seed_text()
    )
}

/// One negative support stiffness on the free-free example: `modes` and `campbell` refuse the
/// rotor as statically unstable and name the bearing, in both the isotropic (kxx = kyy) and
/// the one-plane case; the positive support gives its 17.58 Hz rigid mode (the figure).
#[test]
fn statically_unstable_support_is_named_not_dropped() {
    let dir = tempfile::tempdir().unwrap();
    for (name, kxx, kyy) in [("iso.toml", -1e5, -1e5), ("one_plane.toml", -1e5, 1e5)] {
        let p = write(dir.path(), name, &with_bearing(kxx, kyy));
        for cmd in ["modes", "campbell"] {
            let mut args = vec![cmd, p.as_str()];
            if cmd == "campbell" {
                args.extend(["--speeds", "0:100:3"]);
            }
            let o = ambrotor(&args);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{cmd} {name}: {e}");
            assert!(
                e.contains("statically unstable") && e.contains("\"soft\""),
                "{e}"
            );
        }
    }
    let p = write(dir.path(), "pos.toml", &with_bearing(1e5, 1e5));
    let o = ambrotor(&["modes", &p, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let first = doc["modes"][0]["frequency_hz"].as_f64().unwrap();
    // The rigid translation on the 1e5 N/m support: 17.58 Hz as the issue measured (0.01 Hz).
    assert!((first - 17.58).abs() < 0.01, "{first}");
}

/// An AMB named to close a C comment and declare an identifier: the exported header escapes it,
/// so a C file using that identifier does not compile while the exported controller does
/// (`cc`, skipped when no C compiler is installed).
#[test]
fn rotor_file_names_cannot_inject_c() {
    if Command::new("cc").arg("--version").output().is_err() {
        eprintln!("no C compiler: skipped");
        return;
    }
    let evil = "B2 */ extern int injected_by_rotor_file; /*";
    let text = seed_text().replacen("name = \"B2\"", &format!("name = \"{evil}\""), 1);
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "evil.toml", &text);
    let out = dir.path().join("ctrl");
    let o = ambrotor(&["export-controller", &p, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let pid = out.join("pid");
    let header = std::fs::read_to_string(pid.join("controller.h")).unwrap();
    assert!(!header.contains("*/ extern"), "{header}");
    let cc = |src: &str, what: &str| {
        let f = pid.join(format!("{what}.c"));
        std::fs::write(&f, src).unwrap();
        Command::new("cc")
            .args(["-std=c99", "-c", "-I"])
            .arg(&pid)
            .arg(&f)
            .arg("-o")
            .arg(pid.join(format!("{what}.o")))
            .output()
            .unwrap()
    };
    let uses = "#include \"controller.h\"\nint f(void) { return injected_by_rotor_file; }\n";
    assert!(
        !cc(uses, "uses").status.success(),
        "the injected identifier is declared"
    );
    let c = std::fs::read_to_string(pid.join("controller.c")).unwrap();
    let built = cc(&c, "controller_copy");
    assert!(built.status.success(), "{}", stderr(&built));
}

/// Sizes nobody checked: each is refused at its key (or flag) with the size and the limit.
#[test]
fn sizes_are_refused_with_key_size_and_limit() {
    let seed = seed_text();
    let order = 3000;
    let den: Vec<String> = (0..=order).map(|_| "1.0".into()).collect();
    let transfer = format!(
        "{seed}\n[controller.amb.B2]\nkind = \"transfer\"\nnumerator = [1.0]\ndenominator = [{}]\n",
        den.join(", ")
    );
    let e = parse_rotor(&transfer, "t.toml").unwrap_err().to_string();
    assert!(
        e.contains("controller.amb.B2.denominator") && e.contains("order 3000"),
        "{e}"
    );
    assert!(e.contains("limit of order 100"), "{e}");

    let stations: Vec<String> = (0..20000)
        .map(|i| format!("{}", 0.6 * i as f64 / 19999.0))
        .collect();
    let text = regex_free_replace(
        &seed,
        "stations = [",
        &format!("stations = [{}]", stations.join(", ")),
    );
    let e = parse_rotor(&text, "s.toml").unwrap_err().to_string();
    assert!(
        e.contains("`erom.stations`") && e.contains("20000 stations") && e.contains("500"),
        "{e}"
    );

    let fast = format!("{seed}\n[controller.chain]\nsample_rate_hz = 1e9\n");
    let e = parse_rotor(&fast, "f.toml").unwrap_err().to_string();
    assert!(
        e.contains("controller.chain.sample_rate_hz") && e.contains("1e8"),
        "{e}"
    );

    let huge_pole = format!(
        "{seed}\n[controller.amb.B2]\nkind = \"transfer\"\nnumerator = [1.0]\ndenominator = [1.0, 1e300]\n"
    );
    let e = parse_rotor(&huge_pole, "p.toml").unwrap_err().to_string();
    assert!(
        e.contains("controller.amb.B2.denominator[1]") && e.contains("1e11"),
        "{e}"
    );

    let o = ambrotor(&[
        "design",
        example("seed_rotor.toml").to_str().unwrap(),
        "--speeds",
        "0:1e308:3",
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("--speeds") && e.contains("1e308") && e.contains("1e6 Hz"),
        "{e}"
    );

    let e = ambrotor::input::limits::simulation_steps(1e9, 1e4)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--duration") && e.contains("1e13 steps") && e.contains("1e7"),
        "{e}"
    );
}

/// The `--sample-rate` flags share the file key's limit: 1e9 Hz is refused naming the flag and
/// the 1e8 Hz limit (simulate ran 1e7 steps at 1 GHz for 10 ms before, export-controller
/// exported a 1 GHz controller).
#[test]
fn sample_rate_flags_share_the_file_limit() {
    for cmd in ["simulate", "export-controller"] {
        let mut args = vec![cmd, "examples/seed_rotor.toml"];
        args.extend(if cmd == "simulate" {
            ["levitation", "--duration", "0.01"]
        } else {
            ["--out", "/nonexistent/never-written", "--quiet"]
        });
        args.extend(["--sample-rate", "1e9"]);
        let o = ambrotor(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {e}");
        assert!(
            e.contains("--sample-rate") && e.contains("1e8 Hz"),
            "{cmd}: {e}"
        );
    }
}

/// Replaces the line starting with `start` by `line`.
fn regex_free_replace(text: &str, start: &str, line: &str) -> String {
    text.lines()
        .map(|l| if l.starts_with(start) { line } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A failed write to stderr never kills the run: `info` of a missing file exits 1 (not 101)
/// with stderr on /dev/full, and `info --out` still writes its JSON; a failed stdout write
/// (`info --json > /dev/full`) exits 1 and says so.
#[test]
fn failed_writes_to_stderr_and_stdout() {
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full");
    if full().is_err() {
        eprintln!("no /dev/full: skipped");
        return;
    }
    let run = |args: &[&str], out: Stdio, err: Stdio| {
        Command::new(env!("CARGO_BIN_EXE_ambrotor"))
            .args(args)
            .stdout(out)
            .stderr(err)
            .output()
            .unwrap()
    };
    let o = run(
        &["info", "/nonexistent.toml"],
        Stdio::null(),
        full().unwrap().into(),
    );
    assert_eq!(o.status.code(), Some(1));
    let dir = tempfile::tempdir().unwrap();
    let seed = example("seed_rotor.toml");
    let args = [
        "info",
        seed.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ];
    let o = run(&args, Stdio::null(), full().unwrap().into());
    assert_eq!(o.status.code(), Some(0));
    assert!(dir.path().join("info.json").exists());
    let o = run(
        &["info", seed.to_str().unwrap(), "--json"],
        full().unwrap().into(),
        Stdio::piped(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot write to stdout"),
        "{}",
        stderr(&o)
    );
}

/// Two runs writing into one `--out` at once both succeed and leave no temporary file; a
/// temporary left by a killed run (its process gone) is swept by the next write there.
#[test]
fn concurrent_outputs_do_not_collide_and_leave_no_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let stale = dir
        .path()
        .join(format!(".erom.json.{}-0-0.ambrotor-tmp.json", u32::MAX - 1));
    std::fs::write(&stale, b"half").unwrap();
    let seed = example("seed_rotor.toml");
    let spawn = || {
        Command::new(env!("CARGO_BIN_EXE_ambrotor"))
            .args(["erom", seed.to_str().unwrap(), "--out", out, "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    for child in [a, b] {
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    for f in [
        "erom.json",
        "erom_table1.csv",
        "erom_modes.svg",
        "erom_modes.png",
    ] {
        assert!(dir.path().join(f).metadata().unwrap().len() > 0, "{f}");
    }
}

/// A shaft 1.797e308 m long: valid key by key, but its mass overflows; refused at the key.
/// A string where a number belongs: the error names the key, not the value.
#[test]
fn overflowing_derived_quantities_and_type_errors_name_the_key() {
    let seed = seed_text();
    let long = seed.replacen("length = 0.475", "length = 1.797e308", 1);
    let e = parse_rotor(&long, "l.toml").unwrap_err();
    assert_eq!(e.key(), Some("shaft[2].length"), "{e}");
    assert!(e.to_string().contains("mass"), "{e}");
    let typed = seed.replacen("density = 7850.0", "density = \"7850\"", 1);
    let e = parse_rotor(&typed, "t.toml").unwrap_err();
    assert_eq!(e.key(), Some("material[0].density"), "{e}");
    let line = typed.lines().position(|l| l.contains("\"7850\"")).unwrap() + 1;
    assert!(e.to_string().starts_with(&format!("t.toml:{line}:")), "{e}");
    // A bias current of 1.797e308 A: k_i = μ0 N² A i0 cos α / g0² overflows (info --json gave
    // current_gain null with exit 0); refused at the AMB's table.
    let text = std::fs::read_to_string(example("compressor.toml")).unwrap();
    let hot = text.replacen("bias_current = 2.0", "bias_current = 1.797e308", 1);
    let e = parse_rotor(&hot, "b.toml").unwrap_err();
    assert_eq!(e.key(), Some("amb[0]"), "{e}");
    assert!(e.to_string().contains("k_i = inf"), "{e}");
}

/// `import-ross` of a ROSS disk of mass 0 cites the ROSS file's element and writes nothing.
#[test]
fn import_ross_errors_cite_the_ross_element() {
    let fixture =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ross/rotor_example.toml");
    let text = std::fs::read_to_string(fixture).unwrap();
    let zero = text.replacen("m = 32.58972765304033", "m = 0.0", 1);
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "ross.toml", &zero);
    let out = dir.path().join("rotor.toml");
    let o = ambrotor(&["import-ross", &p, "--out", out.to_str().unwrap()]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    let line = zero.lines().position(|l| l == "m = 0.0").unwrap() + 1;
    assert!(
        e.contains(&format!("ross.toml:{line}:")) && e.contains("DiskElement_Disk 0"),
        "{e}"
    );
    assert!(!out.exists());
}

/// Only the PID asked for: the LQ and Kalman stages are not run, the PID is built, and the LQ
/// controller is refused with the stage that was not designed (a typed value in the JSON).
#[test]
fn one_controllers_failure_leaves_the_others() {
    use ambrotor::sim::{ControlDesign, ControllerKind, DigitalController, SignalChain};
    let spec = parse_rotor(&seed_text(), "seed.toml").unwrap();
    let model = ambrotor::fe::FeModel::new(&spec);
    let chain = SignalChain::from_spec(&spec).unwrap();
    let campbell = ControlDesign::rotor_campbell(&spec, &model).unwrap();
    let d =
        ControlDesign::with_controllers(&spec, &model, &campbell, Some(100.0), 50.0, &chain, &[])
            .unwrap();
    assert!(!d.recovery.met && d.recovery.search.is_empty());
    let zoh = ambrotor::sim::Discretisation::Zoh;
    assert!(DigitalController::new(&d, ControllerKind::Pid, &chain, zoh).is_ok());
    let e = DigitalController::new(&d, ControllerKind::Lq, &chain, zoh).unwrap_err();
    assert!(e.to_string().contains("not asked for"), "{e}");
    let json = serde_json::to_value(&d.failures).unwrap();
    assert_eq!(json[0]["controller"], "lq");
    assert_eq!(json[1]["controller"], "lqg");
}

/// EROM Table 1's negative masses are explained in words.
#[test]
fn negative_erom_masses_are_explained() {
    let o = ambrotor(&["erom", example("seed_rotor.toml").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    // B1's diametral inertia is negative in the example's Table 1.
    assert!(text.contains("-0.0021"), "{text}");
    assert!(
        text.contains("negative masses or inertias (B1") && text.contains("legitimate"),
        "{text}"
    );
}

/// Laws whose realisation overflows, each valid key by key: a PID with kp = 1e300 (its
/// realisation's output row overflows: "C[0, 1] is not finite" in the middle of a design
/// before), a PID whose default derivative filter 10 kp/(2π kd) underflows (kd = 1e308), and a
/// transfer function whose input gain overflows. Each is read by the input stage and refused by
/// the control stage's check of the file (`control::parse_rotor`, the front ends' loader) with
/// the file, line and the controller table's key path (the common law and a per-AMB one).
#[test]
fn unrealisable_laws_are_refused_at_their_table() {
    let text = std::fs::read_to_string(example("compressor.toml")).unwrap();
    let pid = "kp = 13900.0\nki = 1.4e5\nkd = 15.4\n";
    assert!(text.contains(pid));
    let transfer = "kind = \"transfer\"\nnumerator = [1e300, 1e300]\ndenominator = [1.0, 1e10]\n";
    let cases = [
        (
            "kp",
            text.replacen("kp = 13900.0", "kp = 1e300", 1),
            "controller",
        ),
        (
            "kd",
            text.replacen("kd = 15.4", "kd = 1e308", 1),
            "controller",
        ),
        (
            "transfer",
            text.replacen(&format!("kind = \"pid\"\n{pid}"), transfer, 1),
            "controller",
        ),
        (
            "per-AMB transfer",
            format!("{text}\n[controller.amb.AMB2]\n{transfer}"),
            "controller.amb.AMB2",
        ),
    ];
    for (what, case, key) in cases {
        // The input stage reads the law; the control stage refuses it, at its table.
        assert!(parse_rotor(&case, "c.toml").is_ok(), "{what}");
        let e = ambrotor::control::parse_rotor(&case, "c.toml").unwrap_err();
        assert_eq!(e.key(), Some(key), "{what}: {e}");
        let s = e.to_string();
        assert!(
            s.starts_with("c.toml:") && s.contains("cannot be realised"),
            "{what}: {s}"
        );
    }
    assert!(parse_rotor(&text, "c.toml").is_ok());
}

/// A levitation the rotor never completes (the compressor's AMBs limited to 0.05 A, no backup
/// bearing): the table and the verdict say it did not rise instead of "rise time NaN", and
/// the JSON holds no NaN (serde's null for it is the documented "none").
#[test]
fn a_rotor_that_never_rose_has_no_nan_rise_time() {
    let text = std::fs::read_to_string(example("compressor.toml")).unwrap();
    assert_eq!(text.matches("current_limit = 3.0").count(), 2);
    let weak = text.replace("current_limit = 3.0", "current_limit = 0.05");
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "weak.toml", &weak);
    let args = [
        "simulate",
        &p,
        "levitation",
        "--controller",
        "pid",
        "--duration",
        "0.05",
    ];
    let o = ambrotor(&args);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!table.contains("NaN"), "{table}");
    assert!(table.contains("did not rise from 10 % to 90 %"), "{table}");
}
