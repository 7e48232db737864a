//! The DSP's speed schedule: its tables (LQ gain, Kalman predictor) are stored at the speeds of
//! an increasing grid and read, at the measured speed `Ω`, linearly between the two grid
//! speeds around it and held constant outside the grid, as a DSP holds a gain table:
//!
//! ```text
//! M(Ω) = (1 − w) M_j + w M_{j+1},   Ω_j ≤ Ω < Ω_{j+1},   w = (Ω − Ω_j) / (Ω_{j+1} − Ω_j),
//! ```
//!
//! (`w = 0` at and below the first grid speed, `w = 1` at and above the last). The design's
//! analyses of PID + LQG, the simulation's controller and the C export read the same tables
//! through [`grid_interval`].

use faer::Mat;

/// The interval `j` of the increasing grid `g` that holds `speed_hz` and the weight `w` of its
/// upper point (held constant outside the grid, as a DSP holds a gain table).
#[inline(always)]
pub fn grid_interval(g: &[f64], speed_hz: f64) -> (usize, f64) {
    let n = g.len();
    if n < 2 || speed_hz <= g[0] {
        return (0, 0.0);
    }
    if speed_hz >= g[n - 1] {
        return (n - 2, 1.0);
    }
    let j = g.partition_point(|&s| s <= speed_hz) - 1;
    (j, (speed_hz - g[j]) / (g[j + 1] - g[j]))
}

/// The two grid points `(j, min(j + 1, n − 1))` and the weight of the second that a table on
/// the grid `g` (not empty) is read at `speed_hz` from ([`grid_interval`]).
pub fn grid_ends(g: &[f64], speed_hz: f64) -> ([usize; 2], f64) {
    let (j, w) = grid_interval(g, speed_hz);
    ([j, (j + 1).min(g.len().saturating_sub(1))], w)
}

/// `(1 − w) a + w b` entry by entry (`a` at `w = 0`, `b` at `w = 1`, exactly, for finite
/// entries).
pub fn lerp(a: &Mat<f64>, b: &Mat<f64>, w: f64) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |r, c| {
        (1.0 - w) * a[(r, c)] + w * b[(r, c)]
    })
}
