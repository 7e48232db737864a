//! Times ambrotor's sensitivity at the controller input on a loop exported by
//! `ambrotor design ROTOR.toml --out DIR` (`DIR/loop_at_rest.json`): `S = (I + P K)⁻¹` by
//! `control::LoopTransfer` (plant with its amplifier and sensor lags; the delay and the
//! sampling of the chain are left out so that python-control's `feedback` +
//! `frequency_response` computes the same loop, see `bench/peers/control_sensitivity.py`).
//!
//! ```text
//! cargo run --release --example loop_sensitivity -- DIR/loop_at_rest.json [POINTS] [REPEAT]
//! ```
//!
//! Prints one JSON object: the frequencies (Hz, log-spaced 1 Hz to 10 kHz), `|S_kk|` per axis,
//! and the best wall time of REPEAT evaluations (s).

use ambrotor::control::LoopTransfer;
use ambrotor::control::{AxisChain, SignalChain};
use ambrotor::statespace::StateSpace;
use faer::Mat;
use serde_json::Value;
use std::time::Instant;

fn matrix(v: &Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("matrix rows");
    let (r, c) = (rows.len(), rows.first().map_or(0, Vec::len));
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

fn system(v: &Value) -> StateSpace {
    StateSpace::new(
        matrix(&v["A"]),
        matrix(&v["B"]),
        matrix(&v["C"]),
        matrix(&v["D"]),
        None,
    )
    .expect("valid state space")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: loop_sensitivity LOOP.json [POINTS] [REPEAT]");
    let points: usize = args.get(2).map_or(2000, |s| s.parse().expect("POINTS"));
    let repeat: usize = args.get(3).map_or(5, |s| s.parse().expect("REPEAT"));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).expect("read")).unwrap();
    let axes: Vec<AxisChain> = doc["chains"]
        .as_array()
        .expect("chains")
        .iter()
        .map(|c| AxisChain {
            amplifier_bandwidth_hz: c["amplifier_bandwidth_hz"].as_f64(),
            sensor_bandwidth_hz: c["sensor_bandwidth_hz"].as_f64(),
            ..AxisChain::default()
        })
        .collect();
    let chain = SignalChain::analog_loop(axes);
    let hz: Vec<f64> = (0..points)
        .map(|i| 10f64.powf(4.0 * i as f64 / (points - 1) as f64))
        .collect();
    let w: Vec<f64> = hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let mut best = f64::INFINITY;
    let mut s_kk = Vec::new();
    for _ in 0..repeat {
        let t = Instant::now();
        let (p, k) = (system(&doc["plant"]), system(&doc["controller"]));
        let lt = LoopTransfer::new(&p, &k, &chain).expect("loop");
        let s = lt.sensitivity_matrix(&w).expect("sensitivity");
        best = best.min(t.elapsed().as_secs_f64());
        s_kk = (0..chain.axes.len())
            .map(|a| s.iter().map(|m| m[(a, a)].norm()).collect::<Vec<f64>>())
            .collect();
    }
    println!(
        "{}",
        serde_json::json!({ "time_s": best, "hz": hz, "s_kk": s_kk, "axes": chain.axes.len() })
    );
}
