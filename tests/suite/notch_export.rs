//! The exported C controller with the generalized notch filter: compiled with `cc`, its current
//! commands equal the Rust DSP's ([`DigitalController::step`]) on a test vector, to round-off.

use ambrotor::control::notch::PhaseParameter;
use ambrotor::export::to_c_checked;
use ambrotor::fe::FeModel;
use ambrotor::input::{load, RejectionMode, UnbalanceRejection};
use ambrotor::sim::notch::DspNotch;
use ambrotor::sim::{ControllerKind, DigitalController, Discretisation, SignalChain, Simulation};
use std::io::Write;

/// Deterministic pseudo-random numbers in [-1, 1) (a 64-bit LCG).
fn random(n: usize, seed: u64) -> Vec<f64> {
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

const MAIN_C: &str = r#"#include "controller.h"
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

/// A phase table over 100-300 Hz whose entries vary with speed (so the interpolation is used).
fn table(na: usize) -> (Vec<f64>, Vec<PhaseParameter>) {
    let speeds = vec![100.0, 180.0, 300.0];
    let r = random(3 * 2 * na * na, 3);
    let phases = (0..3)
        .map(|g| {
            let at = |o: usize, i: usize, j: usize| 50.0 * r[((g * 2 + o) * na + i) * na + j];
            PhaseParameter {
                re: (0..na)
                    .map(|i| (0..na).map(|j| at(0, i, j)).collect())
                    .collect(),
                im: (0..na)
                    .map(|i| (0..na).map(|j| at(1, i, j)).collect())
                    .collect(),
            }
        })
        .collect();
    (speeds, phases)
}

/// Both modes, PID and PID + LQG, the speed swept through the fade-in and an off band: the C
/// and the Rust commands agree to 1e-12 of the largest command (the same arithmetic in the same
/// order; `cos`, `sin`, `exp` of the C library may differ from Rust's in the last bit).
#[test]
fn exported_c_notch_filter_equals_the_rust_one() {
    let spec = load("examples/compressor.toml").expect("example");
    let model = FeModel::new(&spec);
    let sim = Simulation::new(&spec, &model, SignalChain::from_spec(&spec).expect("chain"))
        .expect("simulation");
    let dir = tempfile::tempdir().expect("tempdir");
    for (kind, mode) in [
        (ControllerKind::Pid, RejectionMode::ForceFree),
        (ControllerKind::Lqg, RejectionMode::DisplacementFree),
    ] {
        let ctrl = DigitalController::new(&sim.design, kind, &sim.chain, Discretisation::Zoh)
            .expect("controller");
        let na = ctrl.n_axes;
        let rej = UnbalanceRejection {
            on_above_hz: 120.0,
            off_bands_hz: vec![[200.0, 220.0]],
            fade_hz: 15.0,
            mode,
            gain: Some(40.0),
        };
        let (speeds, phases) = table(na);
        let notch = DspNotch::from_table(&rej, 40.0, 1.0 / ctrl.sample_rate_hz, speeds, &phases)
            .expect("table");
        let mut ctrl = ctrl.with_notch(notch);
        let (h, c) = to_c_checked(&ctrl).expect("finite");
        assert!(h.contains("#define AMB_NOTCH 1"));
        std::fs::write(dir.path().join("controller.h"), h).expect("write");
        std::fs::write(dir.path().join("controller.c"), c).expect("write");
        std::fs::write(dir.path().join("main.c"), MAIN_C).expect("write");
        let exe = dir.path().join("ctrl");
        let st = std::process::Command::new("cc")
            .args(["-std=c99", "-O2", "-o"])
            .arg(&exe)
            .arg(dir.path().join("main.c"))
            .arg(dir.path().join("controller.c"))
            .arg("-lm")
            .status()
            .expect("cc runs");
        assert!(st.success(), "cc failed");
        let steps = 3000;
        let r = random(steps * na, 11);
        let (mut input, mut expected) = (String::new(), Vec::new());
        let mut cur = vec![0.0; na];
        for k in 0..steps {
            // 90 → 330 Hz: below, through the fade-in, the off band and above the table.
            let speed = 90.0 + 240.0 * k as f64 / steps as f64;
            let t = k as f64 / ctrl.sample_rate_hz;
            let y: Vec<f64> = (0..na)
                .map(|a| {
                    1e-5 * ((2.0 * std::f64::consts::PI * speed * t).cos() + 0.3 * r[k * na + a])
                })
                .collect();
            input += &format!("{speed:.17e} ");
            for v in &y {
                input += &format!("{v:.17e} ");
            }
            input += "\n";
            ctrl.step(&y, speed, &[], &mut cur);
            expected.push(cur.clone());
        }
        let mut child = std::process::Command::new(&exe)
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("run");
        // Fed from a thread: the answer fills the pipe before the question is all written.
        let mut stdin = child.stdin.take().expect("stdin");
        let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()).expect("feed"));
        let out = child.wait_with_output().expect("output");
        feeder.join().expect("fed");
        let text = String::from_utf8(out.stdout).expect("utf8");
        let got: Vec<Vec<f64>> = text
            .lines()
            .map(|l| {
                l.split_whitespace()
                    .map(|v| v.parse().expect("number"))
                    .collect()
            })
            .collect();
        assert_eq!(got.len(), steps);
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
        eprintln!("{kind:?} {mode:?}: largest |C − Rust| {worst:e} A of {scale:e} A");
        assert!(
            worst <= 1e-12 * scale,
            "{kind:?}: C vs Rust differ by {worst} A"
        );
    }
}
