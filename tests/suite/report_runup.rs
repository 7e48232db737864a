//! The report's run-up figure marks the speeds the run-up traverses: per controller the
//! crossings of its closed-loop Campbell diagram with 1× on the loop as built (the design's
//! list, forward and backward as the design gives their whirl) inside the run's speed range,
//! on that controller's curve; the rotor-only crossings only for a rotor on supports (the
//! example is free-free on its AMBs: its FE rotor's free-free crossings at 131, 206 and 329 Hz
//! are no speeds of the machine and are not drawn).

use ambrotor::closedloop::LoopController;
use ambrotor::modal::Whirl;
use ambrotor::study::{RunupOptions, Study};

/// The design's crossings of `c` with whirl `w` in `[lo, hi]`, sorted.
fn design_crossings(
    d: &ambrotor::closedloop::Design,
    c: LoopController,
    w: Whirl,
    (lo, hi): (f64, f64),
) -> Vec<f64> {
    let m = &d.analyses.critical;
    let list = match c {
        LoopController::Pid => &m.pid,
        LoopController::Lq => &m.lq,
        LoopController::Lqg => &m.lqg,
    };
    let mut v: Vec<f64> = list
        .iter()
        .filter(|x| x.whirl == Some(w) && (lo..=hi).contains(&x.speed_hz))
        .map(|x| x.speed_hz)
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The example's run-up (the report's: the design's controllers, the ramp 10× the file's): in
/// each sensor's panel, the marks named after a controller and a whirl lie at exactly that
/// controller's closed-loop crossings of that whirl in the run's range (bit for bit: the same
/// numbers, passed through the simulation's summary), each on the controller's own envelope
/// (its value there by linear interpolation between the 2 Hz bins, to 1e-12 relative, or held
/// at the axis' edge); no reference line, the example having no supports.
#[test]
fn the_runup_figure_marks_the_closed_loop_crossings_in_range() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed_rotor.toml");
    let study = Study::new(ambrotor::input::load(&path).unwrap());
    let speeds: Vec<f64> = (0..81).map(|i| 5.0 * i as f64).collect();
    let opts = RunupOptions {
        rate_factor: 10.0,
        ..RunupOptions::default()
    };
    let r = study.runup_of_design(&speeds, &opts, |_, _| {}).unwrap();
    let d = study.design(&speeds).unwrap();
    assert!(d.analyses.critical.rotor_only_hz.is_empty());
    assert!(r.rotor_only_speeds_hz.is_empty());
    assert_eq!(r.runs.len(), 3);
    let fig = ambrotor::report::figures::runup(&r, "seed");
    assert_eq!(fig.panels.len(), r.sensors.len());
    let range = (r.start_hz, r.end_hz);
    let mut marked = 0;
    for (k, p) in fig.panels.iter().enumerate() {
        assert!(p.vlines.is_empty(), "{:?}", p.vlines);
        for (run, c) in
            r.runs
                .iter()
                .zip([LoopController::Pid, LoopController::Lq, LoopController::Lqg])
        {
            let label = run.summary.controller.label_with(&r.law_label);
            for (w, name) in [(Whirl::Forward, "forward"), (Whirl::Backward, "backward")] {
                let want = design_crossings(d, c, w, range);
                let series = p
                    .series
                    .iter()
                    .find(|s| s.name == format!("{label}: {name} crossing with 1×"));
                let mut got = series.map_or(Vec::new(), |s| s.x.clone());
                got.sort_by(f64::total_cmp);
                assert_eq!(got, want, "{label} {name}, sensor {k}");
                marked += got.len();
                if let Some(s) = series {
                    on_the_envelope(s, run, k, p.y_range);
                }
            }
        }
    }
    // PID 7, PID + LQ 4, PID + LQG 9 crossings in 0-378 Hz, at each of the two sensors.
    assert!(marked >= 2 * 10, "{marked} marks");
}

/// Each mark of `s` is on `run`'s envelope at sensor `k` (µm), or at the edge of the log axis
/// `y_range` where the envelope is outside it.
fn on_the_envelope(
    s: &ambrotor::report::Series,
    run: &ambrotor::study::RunupRun,
    k: usize,
    y_range: Option<(f64, f64)>,
) {
    let (x, e) = (&run.envelope_speed_hz, &run.envelope_m[k]);
    for (&c, &y) in s.x.iter().zip(&s.y) {
        let j = x.partition_point(|v| *v < c).clamp(1, x.len() - 1);
        let t = ((c - x[j - 1]) / (x[j] - x[j - 1])).clamp(0.0, 1.0);
        let v = 1e6 * (e[j - 1] + t * (e[j] - e[j - 1]));
        let v = match y_range {
            Some((lo, hi)) => v.clamp(lo, hi),
            None => v,
        };
        assert!(
            (y - v).abs() <= 1e-12 * v.abs(),
            "{}: {y} against {v} at {c} Hz",
            s.name
        );
    }
}

/// The example's text with one soft `[[bearing]]` support added (1e5 N/m at z = 0.1 m, beside
/// its AMBs).
fn supported_seed() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed_rotor.toml");
    let text = std::fs::read_to_string(path).unwrap();
    format!("{text}\n[[bearing]]\nname = \"soft\"\nz = 0.1\nkxx = 1e5\nkyy = 1e5\n")
}

/// A run-up whose controllers the run designs itself (PID alone, the ramp 10× the file's):
/// the rotor on a `[[bearing]]` support gets one reference line per rotor-only crossing in the
/// run's range in every sensor's panel, at exactly those speeds (the elastic 1× crossings of
/// the FE rotor on its support, 131.1, 206.2 and 328.7 Hz, all inside 0-378 Hz); the same rotor
/// free-free gets none (its free-free crossings are no speeds of the machine).
#[test]
fn the_runup_figure_draws_rotor_only_crossings_only_for_a_supported_rotor() {
    let opts = RunupOptions {
        controllers: vec![ambrotor::sim::ControllerKind::Pid],
        rate_factor: 10.0,
        ..RunupOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("supported.toml");
    std::fs::write(&file, supported_seed()).unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/seed_rotor.toml");
    for (p, supported) in [(file, true), (path, false)] {
        let study = Study::new(ambrotor::input::load(&p).unwrap());
        let r = study.runup(&opts, |_, _| {}).unwrap();
        let want: Vec<f64> = r.rotor_only_in_range().collect();
        assert_eq!(want.len(), if supported { 3 } else { 0 }, "{want:?}");
        let fig = ambrotor::report::figures::runup(&r, "seed");
        for p in &fig.panels {
            let got: Vec<f64> = p.vlines.iter().map(|v| v.0).collect();
            assert_eq!(got, want);
            assert!(p
                .vlines
                .iter()
                .all(|v| v.1.starts_with("rotor-only critical speed")));
        }
    }
}
