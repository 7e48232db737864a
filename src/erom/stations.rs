//! The stations of the rigid body elements and their names.

use crate::input::RotorSpec;

/// The default station set when `[erom] stations` is absent: the AMB, sensor, disk and end
/// stations, without duplicates, from the top down.
pub fn default_stations(spec: &RotorSpec) -> Vec<f64> {
    let length = spec.length();
    let mut z: Vec<f64> = vec![0.0, length];
    z.extend(spec.ambs.iter().map(|a| a.z));
    z.extend(spec.sensors.iter().map(|s| s.z));
    z.extend(spec.disks.iter().map(|d| d.z));
    z.sort_by(|a, b| b.total_cmp(a));
    z.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * length);
    z
}

/// Names `B1..Bm` numbered from the top (largest z) down, as in the paper's Table 1, unless given.
pub fn station_names(z: &[f64], given: Option<&[String]>) -> Vec<String> {
    if let Some(n) = given {
        return n.to_vec();
    }
    let mut order: Vec<usize> = (0..z.len()).collect();
    order.sort_by(|&a, &b| z[b].total_cmp(&z[a]));
    let mut names = vec![String::new(); z.len()];
    for (rank, &i) in order.iter().enumerate() {
        names[i] = format!("B{}", rank + 1);
    }
    names
}

/// Station sets to try when the default set fails, in order, each of at least `n + 2`
/// stations on the mesh `nodes` (an element per station needs its own node), highest first:
///
/// 1. the rotor's masses: the ends, AMBs and disks (no sensor, whose station a few millimetres
///    from its AMB's makes two nearly equal constraint columns), each gap wider than
///    `h = L / (n + 3)` split evenly into gaps of at most `h`: the `n` retained modes have up to
///    `n + 1` nodes, and stations closer than their half-wavelengths measure each mode's shape
///    and slope at enough distinct points for the constraint matrix to keep its rank;
/// 2. the same with the sensors;
/// 3. `k` evenly spaced stations over the length for `k = n + 2 … 2n + 4`.
///
/// Each station is the nearest node; repeated nodes are dropped.
pub fn candidate_stations(spec: &RotorSpec, nodes: &[f64], n: usize) -> Vec<Vec<f64>> {
    let length = spec.length();
    let h = length / (n + 3) as f64;
    let masses: Vec<f64> = [0.0, length]
        .into_iter()
        .chain(spec.ambs.iter().map(|a| a.z))
        .chain(spec.disks.iter().map(|d| d.z))
        .collect();
    let with_sensors: Vec<f64> = masses
        .iter()
        .copied()
        .chain(spec.sensors.iter().map(|s| s.z))
        .collect();
    let mut out = vec![
        on_nodes(&refined(&masses, h), nodes),
        on_nodes(&refined(&with_sensors, h), nodes),
    ];
    for k in n + 2..=2 * n + 4 {
        let even: Vec<f64> = (0..k).map(|i| length * i as f64 / (k - 1) as f64).collect();
        out.push(on_nodes(&even, nodes));
    }
    out.retain(|z| z.len() >= n + 2);
    out.dedup();
    out
}

/// `z` with every gap wider than `h` split evenly into gaps of at most `h`.
fn refined(z: &[f64], h: f64) -> Vec<f64> {
    let mut z = z.to_vec();
    z.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    for w in z.windows(2) {
        let parts = ((w[1] - w[0]) / h).ceil().max(1.0) as usize;
        out.extend((0..parts).map(|i| w[0] + (w[1] - w[0]) * i as f64 / parts as f64));
    }
    out.extend(z.last());
    out
}

/// Each of `z` moved to the nearest of `nodes`, rounded to 12 significant digits (a node at
/// `1.1500000000000001` is written `1.15`: within the mesh's node tolerance `1e-9 L`, the same
/// node), repeated nodes dropped, highest first.
fn on_nodes(z: &[f64], nodes: &[f64]) -> Vec<f64> {
    let round = |v: f64| format!("{v:.11e}").parse().unwrap_or(v);
    let mut out: Vec<f64> = z
        .iter()
        .filter_map(|&v| {
            nodes
                .iter()
                .copied()
                .min_by(|a, b| (a - v).abs().total_cmp(&(b - v).abs()))
                .map(round)
        })
        .collect();
    out.sort_by(|a, b| b.total_cmp(a));
    out.dedup();
    out
}
