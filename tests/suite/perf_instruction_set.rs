//! The sample loop's two copies (`sim::engine::isa`): the AVX2 copy, taken where the CPU has
//! AVX2, and the baseline copy, forced by `AMBROTOR_ISA=baseline`, give the same run-up bit for
//! bit. Both runs are whole `simulate` processes of the example, so the dispatch itself is what
//! is compared (on a CPU without AVX2 both runs take the baseline copy and agree trivially).

use std::process::Command;

/// `ambrotor simulate examples/seed_rotor.toml runup --controller C --duration D --json`, the
/// baseline copy forced or not; its JSON text without the `wall_time_s` line (the one field
/// that may differ).
fn runup(controller: &str, duration: &str, baseline: bool) -> String {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ambrotor"));
    cmd.args([
        "simulate",
        "examples/seed_rotor.toml",
        "runup",
        "--controller",
    ])
    .args([controller, "--duration", duration, "--quiet", "--json"]);
    if baseline {
        cmd.env("AMBROTOR_ISA", "baseline");
    } else {
        cmd.env_remove("AMBROTOR_ISA");
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| !l.contains("\"wall_time_s\""))
        .collect();
    lines.join("\n")
}

/// PID alone through its first touchdown (5.05 s: the contact steps, three a sample, and the
/// touchdown log), and PID + LQG (the state feedback, the observer, the gain tables) over its
/// first second: the two copies' JSON text equal line for line (serde_json writes each `f64`
/// in its shortest round-trip form, so equal text is equal bits).
#[test]
fn avx2_and_baseline_copies_give_the_same_run_up_bit_for_bit() {
    for (controller, duration) in [("pid", "5.5"), ("lqg", "1.0")] {
        let (fast, base) = (
            runup(controller, duration, false),
            runup(controller, duration, true),
        );
        assert!(fast.lines().count() > 100, "{controller}: {fast}");
        assert!(fast == base, "{controller}: the two copies differ");
        let v: serde_json::Value = serde_json::from_str(&base).unwrap();
        let touchdowns = v[controller]["touchdowns"].as_array().unwrap().len();
        // PID alone must reach its first touchdown for the contact steps to be compared.
        assert!(
            controller != "pid" || touchdowns > 0,
            "no touchdown: {base}"
        );
    }
}
