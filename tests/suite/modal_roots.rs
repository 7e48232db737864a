//! The roots of the full model: the reduced rotor's eigenvalues refined on the full
//! banded model, their continuation along the speed axis, the critical speeds found by root
//! finding against a fine speed grid, and the refusal of a model too large for a dense solve.

use crate::common::*;
use ambrotor::fe::FeModel;
use ambrotor::modal::{
    Campbell, CampbellMethod, ModalError, ModalOptions, PlaneModes, ReducedRotor, Root, Whirl,
};
use std::f64::consts::PI;

pub(crate) const TIMOSHENKO: &str = "shear = true\nrotary_inertia = true\ngyroscopic = true";

pub(crate) const DISK: &str = r#"
[[disk]]
name = "disk"
z = 0.35
mass = 12.0
polar_inertia = 0.12
diametral_inertia = 0.07
"#;

/// A 0.6 m × 50 mm shaft of 30 elements with a disk: free-free, on anisotropic undamped
/// bearings, or on damped anisotropic bearings.
fn rotor(bearings: &str) -> FeModel {
    model(&shaft(
        0.6,
        0.05,
        30,
        TIMOSHENKO,
        &format!("{DISK}{bearings}"),
    ))
}

pub(crate) fn bearing_pair(k: &str) -> String {
    [0.0, 0.6]
        .iter()
        .enumerate()
        .map(|(i, z)| format!("[[bearing]]\nname = \"b{i}\"\nz = {z}\n{k}\n"))
        .collect()
}

fn rotors() -> Vec<(&'static str, FeModel)> {
    vec![
        ("free-free", rotor("")),
        (
            "anisotropic",
            rotor(&bearing_pair("kxx = 2e7\nkyy = 1.2e7")),
        ),
        (
            "damped",
            rotor(&bearing_pair(
                "kxx = 2e7\nkyy = 1.2e7\ncxx = 800.0\ncyy = 500.0",
            )),
        ),
    ]
}

/// The 8 lowest frequencies at or above 1 Hz of the exact reduction (every plane mode in the
/// basis: the full model's roots to round-off).
fn exact(model: &FeModel, speed_rad_s: f64) -> Vec<f64> {
    lowest(&ReducedRotor::new(model, None).unwrap(), speed_rad_s, 8)
}

/// The `k` lowest frequencies at or above 1 Hz of a reduced rotor's solve, Hz.
fn lowest(reduced: &ReducedRotor, speed_rad_s: f64, k: usize) -> Vec<f64> {
    let mut f: Vec<f64> = reduced
        .solve_without_shapes(speed_rad_s)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .filter(|&f| f >= 1.0)
        .collect();
    f.sort_by(f64::total_cmp);
    f.truncate(k);
    f
}

fn max_rel(roots: &[Root], reference: &[f64]) -> f64 {
    assert_eq!(roots.len(), reference.len());
    roots
        .iter()
        .zip(reference)
        .map(|(r, f)| (r.frequency_hz / f - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Estimates from a 16-mode basis (truncation error ~1e-6 at speed), refined on the full model,
/// equal the exact reduction to 1e-10: the refinement's own error is the round-off of the banded
/// solves (the bench measures 4e-12 against a dense solve of the whole first-order matrix).
#[test]
fn refined_roots_equal_the_exact_reduction() {
    for (name, m) in rotors() {
        let reduced = ReducedRotor::new(&m, Some(16)).unwrap();
        for speed_hz in [0.0, 300.0, 900.0] {
            let w = 2.0 * PI * speed_hz;
            let roots = reduced.roots(&m, w, 8, 1.0).unwrap();
            assert!(roots.iter().all(|r| r.exact), "{name} at {speed_hz} Hz");
            let err = max_rel(&roots, &exact(&m, w));
            assert!(err < 1e-10, "{name} at {speed_hz} Hz: {err:e}");
        }
    }
}

/// Following the roots from speed to speed gives the roots of every speed solved on its own, to
/// 1e-9 (both are refined to round-off: measured worst 2.0e-10, on the free-free rotor at
/// 125 Hz; a root lost or jumped would differ by a whole spacing, 1e-2 or more).
#[test]
fn continuation_equals_speed_by_speed() {
    for (name, m) in rotors() {
        let reduced = ReducedRotor::new(&m, Some(16)).unwrap();
        let speeds: Vec<f64> = (0..41).map(|i| 2.0 * PI * 25.0 * i as f64).collect();
        let along = reduced.roots_along(&m, &speeds, 8, 1.0).unwrap();
        for (k, &w) in speeds.iter().enumerate() {
            let one = reduced.roots(&m, w, 8, 1.0).unwrap();
            let f: Vec<f64> = one.iter().map(|r| r.frequency_hz).collect();
            let err = max_rel(&along[k], &f);
            assert!(err < 1e-9, "{name} at {} Hz: {err:e}", w / (2.0 * PI));
        }
    }
}

/// The crossings of the sorted frequencies with the 1× line on a speed grid, linearly
/// interpolated, from the reduced rotor that `Campbell::compute` solves (its default basis).
fn grid_crossings(m: &FeModel, speeds_hz: &[f64]) -> Vec<f64> {
    let reduced = ReducedRotor::new(m, Some(ModalOptions::default().basis_size())).unwrap();
    let roots: Vec<Vec<f64>> = speeds_hz
        .iter()
        .map(|s| lowest(&reduced, 2.0 * PI * s, 10))
        .collect();
    let mut out = Vec::new();
    for (i, pair) in roots.windows(2).enumerate() {
        for (&f0, &f1) in pair[0].iter().zip(&pair[1]) {
            let (g0, g1) = (f0 - speeds_hz[i], f1 - speeds_hz[i + 1]);
            if (g0 > 0.0) != (g1 > 0.0) {
                let t = g0 / (g0 - g1);
                out.push(speeds_hz[i] + t * (speeds_hz[i + 1] - speeds_hz[i]));
            }
        }
    }
    out
}

/// Critical speeds found by root finding on a coarse Campbell grid (21 speeds) equal the
/// crossings of a fine grid of the same reduced rotor. The fine grid's linear interpolation errs by `O(h²)`: from grids of
/// 201 and 401 speeds its error is estimated as `|s_201 − s_401| / 3` (Richardson), and the
/// root-found speed must lie within 3 such estimates (plus 1e-9 relative) of `s_401`.
#[test]
fn critical_speeds_equal_a_fine_grid() {
    for (name, m) in rotors() {
        let coarse: Vec<f64> = (0..21).map(|i| 50.0 * i as f64).collect();
        let campbell = Campbell::compute(&m, &coarse, &ModalOptions::default(), None).unwrap();
        let crit: Vec<f64> = campbell
            .critical_speeds
            .iter()
            .map(|c| c.speed_hz)
            .filter(|&s| s > 5.0)
            .collect();
        assert!(crit.len() >= 2, "{name}: {crit:?}");
        let grid = |n: usize| -> Vec<f64> {
            let s: Vec<f64> = (0..n).map(|i| 1000.0 * i as f64 / (n - 1) as f64).collect();
            grid_crossings(&m, &s)
        };
        let (g1, g2) = (grid(201), grid(401));
        for &c in &crit {
            let nearest = |g: &[f64]| {
                g.iter()
                    .copied()
                    .min_by(|a, b| (a - c).abs().total_cmp(&(b - c).abs()))
                    .unwrap()
            };
            let (s1, s2) = (nearest(&g1), nearest(&g2));
            let tol = (s1 - s2).abs() + 1e-9 * c;
            assert!(
                (c - s2).abs() <= tol,
                "{name}: root finding {c} Hz, grids {s1} / {s2} Hz"
            );
        }
    }
}

/// 100000 elements in one section (the file format's limit): all plane modes by a dense solve
/// are refused with the size, not attempted (a 320 GB allocation); the lowest ones stay
/// available.
#[test]
fn oversized_model_is_refused() {
    let m = model(&shaft(1.0, 0.05, 100_000, TIMOSHENKO, ""));
    match PlaneModes::new(&m) {
        Err(e @ ModalError::TooLarge { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("200002"), "{msg}");
            assert!(msg.contains("GB"), "{msg}");
        }
        other => panic!("expected TooLarge, got {:?}", other.map(|p| p.len())),
    }
    match ReducedRotor::new(&m, None) {
        Err(ModalError::TooLarge { .. }) => {}
        other => panic!("expected TooLarge, got {:?}", other.map(|r| r.basis_size())),
    }
}

/// The Campbell diagram by continuation on the full model (`CampbellMethod::Followed`) against the dense solve of the exact reduction at every speed: each
/// elastic branch point is one of the exact roots to 1e-9 (both round-off: Newton stops at a
/// relative step of 1e-11; a lost or swapped root would be off by a spacing, 1e-2 or more), and
/// the critical speeds agree to 1e-9. The free-free rotor's forward rigid-body whirl (about 1 %
/// of the speed) is followed on the reduced rotor (its pivot in the full model's `Q(ω)`, `~ω² m`,
/// is under the round-off of `K`; `modal/low.rs`), so that branch equals the dense solve of the
/// same reduced rotor (`Campbell::compute`) to 1e-9. The damped rotor (not conservative) takes
/// the dense path and must give the same diagram as `Campbell::compute`.
#[test]
fn followed_campbell_equals_the_exact_reduction() {
    for (name, m) in rotors() {
        let speeds: Vec<f64> = (0..41).map(|i| 25.0 * i as f64).collect();
        let opts = ModalOptions::default();
        let followed =
            Campbell::compute_by(CampbellMethod::Followed, &m, &speeds, &opts, None).unwrap();
        let dense = Campbell::compute(&m, &speeds, &opts, None).unwrap();
        if name == "damped" {
            assert_eq!(
                format!("{:?}", followed.critical_speeds),
                format!("{:?}", dense.critical_speeds)
            );
            continue;
        }
        let rigid: Vec<_> = followed.branches.iter().filter(|b| b.rigid).collect();
        assert_eq!(
            rigid.is_empty(),
            name != "free-free",
            "{name}: rigid branches"
        );
        for b in rigid {
            let d = dense.branches.iter().find(|d| d.label == b.label).unwrap();
            for (k, (x, y)) in b.frequency_hz.iter().zip(&d.frequency_hz).enumerate() {
                assert_eq!(x.is_finite(), y.is_finite(), "{name} {} at {k}", b.label);
                if x.is_finite() {
                    assert!((x / y - 1.0).abs() < 1e-9, "{name} {}: {x} vs {y}", b.label);
                }
            }
        }
        let exact = ReducedRotor::new(&m, None).unwrap();
        for (k, &s) in speeds.iter().enumerate() {
            let f = exact.solve_without_shapes(2.0 * PI * s).unwrap();
            for b in followed.branches.iter().filter(|b| !b.rigid) {
                let v = b.frequency_hz[k];
                if !v.is_finite() {
                    continue;
                }
                let err = f
                    .modes
                    .iter()
                    .map(|r| (r.frequency_hz / v - 1.0).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(err < 1e-9, "{name} {} at {s} Hz: {err:e}", b.label);
            }
        }
        let full = ModalOptions {
            basis: Some(usize::MAX),
            ..opts
        };
        let reference = Campbell::compute(&m, &speeds, &full, None).unwrap();
        let crit = |c: &Campbell| -> Vec<f64> {
            c.critical_speeds
                .iter()
                .map(|c| c.speed_hz)
                .filter(|&s| s > 5.0)
                .collect()
        };
        let (a, b) = (crit(&followed), crit(&reference));
        assert!(!a.is_empty(), "{name}");
        assert_eq!(a.len(), b.len(), "{name}: {a:?} vs {b:?}");
        for (x, y) in a.iter().zip(&b) {
            assert!((x / y - 1.0).abs() < 1e-9, "{name}: {x} vs {y}");
        }
    }
}

/// At rest the modes of an anisotropic rotor are planar, neither forward nor backward; a
/// Campbell branch takes the whirl its mode has as soon as the rotor spins. So the diagram from
/// 0 Hz has `count` forward and `count` backward branches, each whole from 0 Hz, with the labels
/// of the diagram started at 0.01 Hz and its first frequencies to 1e-6 (the gyroscopic shift
/// over 0.01 Hz is of order `(Ω/ω)²`, below 1e-8). Both paths: continuation on the full model
/// and the dense solve of the reduced rotor. (Before, every planar mode at rest went to the
/// forward side: no backward branch began at 0 Hz, and the backward ones began at 25 Hz.)
#[test]
fn anisotropic_whirl_at_rest_is_the_whirl_when_spinning() {
    let m = rotor(&bearing_pair("kxx = 2e7\nkyy = 1.2e7"));
    let opts = ModalOptions {
        count: 4,
        basis: None,
    };
    let speeds: Vec<f64> = (0..21).map(|i| 25.0 * i as f64).collect();
    let mut spinning = speeds.clone();
    spinning[0] = 0.01;
    for path in [CampbellMethod::Followed, CampbellMethod::Reduced] {
        let at_rest = Campbell::compute_by(path, &m, &speeds, &opts, None).unwrap();
        let spun = Campbell::compute_by(path, &m, &spinning, &opts, None).unwrap();
        for whirl in [Whirl::Forward, Whirl::Backward] {
            let n = at_rest.branches.iter().filter(|b| b.whirl == whirl).count();
            assert_eq!(n, opts.count, "{path:?}: {whirl} branches");
        }
        let labels =
            |c: &Campbell| -> Vec<String> { c.branches.iter().map(|b| b.label.clone()).collect() };
        assert_eq!(labels(&at_rest), labels(&spun), "{path:?}");
        for (a, b) in at_rest.branches.iter().zip(&spun.branches) {
            assert!(
                a.frequency_hz.iter().all(|f| f.is_finite()),
                "{path:?} {}: not whole from 0 Hz",
                a.label
            );
            let rel = (a.frequency_hz[0] / b.frequency_hz[0] - 1.0).abs();
            assert!(rel < 1e-6, "{path:?} {}: {rel:e}", a.label);
        }
    }
}
