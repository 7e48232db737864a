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
