//! Rotor files used by several tests.
#![allow(dead_code)]

use ambrotor::fe::FeModel;
use ambrotor::input::{parse_rotor, RotorSpec};

/// A uniform steel shaft (E 2.1e11 Pa, ρ 7850 kg/m³, ν 0.3), free-free unless `extra` adds
/// supports; `model` is the `[model]` table body.
pub fn shaft(length: f64, diameter: f64, elements: usize, model: &str, extra: &str) -> RotorSpec {
    let text = format!(
        r#"
[model]
{model}

[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[shaft]]
length = {length}
outer_diameter = {diameter}
material = "steel"
elements = {elements}
{extra}
"#
    );
    parse_rotor(&text, "test.toml").expect("valid test rotor")
}

pub fn model(spec: &RotorSpec) -> FeModel {
    FeModel::new(spec)
}

/// `ambrotor report examples/seed_rotor.toml --out DIR` (the README's main command), asserted
/// successful; its output.
pub fn report_example(dir: &std::path::Path) -> std::process::Output {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args(["report", "examples/seed_rotor.toml", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The seed example without its `[controller.chain]` (the DSP loop as built): the paper's
/// design is of the analog loop, and the tests that compare with the paper, or add a chain of
/// their own, start from it.
pub fn paper_example_text() -> String {
    without_chain("examples/seed_rotor.toml")
}

/// The rotor file at `path` without its `[controller.chain]` table: the analog, ideal-chain
/// loop of a model given without hardware (the paper's, ROSS's).
pub fn without_chain(path: &str) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let Some(start) = text.find("[controller.chain]") else {
        return text;
    };
    let end = text[start..]
        .find("\n[")
        .map_or(text.len(), |i| start + i + 1);
    format!("{}{}", &text[..start], &text[end..])
}

/// [`paper_example_text`] parsed.
pub fn paper_example() -> ambrotor::input::RotorSpec {
    ambrotor::input::parse_rotor(&paper_example_text(), "seed_rotor_analog.toml").unwrap()
}

/// The exported C controller against the Rust one: the compiled driver `exe` reads one line
/// `speed y_1 .. y_n` per sample on stdin (fed from a thread: the answer can fill the pipe
/// before the question is all written) and prints the commanded currents; `ctrl` steps the
/// same samples. Returns the largest difference of a command and the largest command.
pub fn c_against_rust(
    exe: &std::path::Path,
    ctrl: &mut ambrotor::sim::DigitalController,
    samples: &[(f64, Vec<f64>)],
) -> (f64, f64) {
    use std::io::Write;
    let (mut input, mut expected) = (String::new(), Vec::new());
    let mut cur = vec![0.0; ctrl.n_axes];
    for (speed, y) in samples {
        input += &format!("{speed:.17e} ");
        for v in y {
            input += &format!("{v:.17e} ");
        }
        input += "\n";
        ctrl.step(y, *speed, &[], &mut cur);
        expected.push(cur.clone());
    }
    let mut child = std::process::Command::new(exe)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("run");
    let mut stdin = child.stdin.take().expect("stdin");
    let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()).expect("feed"));
    let out = child.wait_with_output().expect("output");
    feeder.join().expect("fed");
    let got: Vec<Vec<f64>> = String::from_utf8(out.stdout)
        .expect("utf8")
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map(|v| v.parse().expect("number"))
                .collect()
        })
        .collect();
    assert_eq!(got.len(), samples.len());
    let scale = expected
        .iter()
        .flatten()
        .fold(0.0f64, |s, v| s.max(v.abs()));
    assert!(scale > 0.0);
    let worst = got
        .iter()
        .zip(&expected)
        .flat_map(|(g, e)| g.iter().zip(e).map(|(a, b)| (a - b).abs()))
        .fold(0.0f64, f64::max);
    (worst, scale)
}

/// Deterministic pseudo-random numbers in [-1, 1) (a 64-bit LCG).
pub fn random(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

/// The test driver of an exported controller: reads `speed y_1 .. y_n` lines, prints the
/// commanded currents.
const C_DRIVER: &str = r#"#include "controller.h"
#include <stdio.h>
int main(void) {
    amb_controller s; double y[AMB_N_AXES], i[AMB_N_AXES], speed; int k, n;
    amb_controller_reset(&s);
    while (scanf("%lf", &speed) == 1) {
        for (k = 0; k < AMB_N_AXES; ++k) if (scanf("%lf", &y[k]) != 1) return 1;
        amb_controller_step(&s, y, speed, NULL, i);
        for (n = 0; n < AMB_N_AXES; ++n) printf("%.17e ", i[n]);
        printf("\n");
    }
    return 0;
}
"#;

/// Writes the exported `controller.h` / `controller.c` and the driver into `dir` and compiles
/// them with `cc` (C99, libm); returns the executable.
pub fn compile_c_controller(dir: &std::path::Path, h: &str, c: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("controller.h"), h).expect("write");
    std::fs::write(dir.join("controller.c"), c).expect("write");
    std::fs::write(dir.join("main.c"), C_DRIVER).expect("write");
    let exe = dir.join("ctrl");
    let st = std::process::Command::new("cc")
        .args(["-std=c99", "-O2", "-o"])
        .arg(&exe)
        .arg(dir.join("main.c"))
        .arg(dir.join("controller.c"))
        .arg("-lm")
        .status()
        .expect("cc runs");
    assert!(st.success(), "cc failed");
    exe
}
