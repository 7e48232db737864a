//! `campbell-timing ROTOR.toml MAX_HZ N_SPEEDS COUNT REPEAT`: median wall time (s) of
//! `Campbell::compute` over `N_SPEEDS` speeds 0..MAX_HZ — the call `ambrotor.Rotor.campbell`
//! makes from Python (same defaults: reduction basis from COUNT) — printed as JSON.

use ambrotor::fe::FeModel;
use ambrotor::modal::{Campbell, ModalOptions};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 6 {
        return Err("usage: campbell-timing ROTOR.toml MAX_HZ N_SPEEDS COUNT REPEAT".into());
    }
    let spec = ambrotor::input::load(&a[1])?;
    let (max_hz, n, count, repeat): (f64, usize, usize, usize) =
        (a[2].parse()?, a[3].parse()?, a[4].parse()?, a[5].parse()?);
    let model = FeModel::new(&spec);
    let speeds: Vec<f64> = (0..n).map(|k| max_hz * k as f64 / (n - 1) as f64).collect();
    let opts = ModalOptions { count, basis: None };
    let mut times = Vec::new();
    let mut branches = 0;
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        let c = Campbell::compute(&model, &speeds, &opts, None)?;
        times.push(t.elapsed().as_secs_f64());
        branches = c.branches.len();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"median_s\": {}, \"min_s\": {}, \"branches\": {branches}}}",
        times[times.len() / 2],
        times[0]
    );
    Ok(())
}
