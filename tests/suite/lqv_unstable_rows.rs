//! API 617 rows and ISO 14839-3 zones of a loop unstable as built are marked in design.json
//! and in the text: `api617*[*].loop_unstable` and `api617_at_critical_speeds.*[*]
//! .loop_unstable` are true exactly where the controller's verdict finds its loop unstable at
//! the analysed speed nearest the row's (the seed's PID alone is unstable from 20 Hz up, the
//! UFU's PID + LQ at every speed), and the text's zone of such a controller says it is no
//! verdict.

use ambrotor::closedloop::LoopController;
use ambrotor::study::Study;
use std::path::Path;
use std::process::Command;

const SPEEDS: [f64; 5] = [0.0, 100.0, 200.0, 300.0, 400.0];

#[test]
fn seed_pid_rows_on_an_unstable_loop_are_marked() {
    let study = Study::load(Path::new("examples/seed_rotor.toml")).unwrap();
    let d = study.design(&SPEEDS).unwrap();
    let w = d.analyses.whole_rotor.as_ref().unwrap();
    let a = &d.analyses.acceptance;
    let mut marked = 0;
    for (c, peaks) in [
        (LoopController::Pid, &a.api617),
        (LoopController::Lqg, &a.api617_lqg),
    ] {
        for p in peaks {
            assert_eq!(
                p.loop_unstable,
                w.unstable_near(c, p.check.speed_hz),
                "{c:?} {p:?}"
            );
            marked += p.loop_unstable as usize;
        }
    }
    let x = &d.analyses.api617_crossings;
    for (c, rows) in [(LoopController::Pid, &x.pid), (LoopController::Lqg, &x.lqg)] {
        for r in rows {
            let s = r.crossing.speed_hz;
            assert_eq!(r.loop_unstable, w.unstable_near(c, s), "{c:?} at {s} Hz");
            marked += r.loop_unstable as usize;
        }
    }
    assert!(
        marked > 0,
        "the seed's PID alone is unstable as built at its peaks"
    );
    let j = serde_json::to_value(study.design_document(&SPEEDS).unwrap()).unwrap();
    assert!(j["api617"][0]["loop_unstable"].is_boolean());
    assert!(j["api617_at_critical_speeds"]["pid"][0]["loop_unstable"].is_boolean());

    let out = Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args([
            "design",
            "examples/seed_rotor.toml",
            "--speeds",
            "0:400:5",
            "--quiet",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("(loop unstable as built: not a verdict)"),
        "the zone of PID alone (unstable as built) is marked:\n{text}"
    );
    assert!(text.contains("every controller stable as built (design.json stable): NO"));
}

#[test]
fn ufu_lq_rows_on_its_unstable_sampled_loop_are_marked() {
    let study = Study::load(Path::new("examples/ufu_amb_rig.toml")).unwrap();
    let d = study.design(&SPEEDS).unwrap();
    let v = d.analyses.lq_as_built.as_ref().unwrap();
    let a = &d.analyses.acceptance;
    assert!(!a.api617_lq.is_empty());
    for p in &a.api617_lq {
        assert_eq!(p.loop_unstable, v.unstable_near(p.check.speed_hz), "{p:?}");
    }
    for r in &d.analyses.api617_crossings.lq {
        assert_eq!(r.loop_unstable, v.unstable_near(r.crossing.speed_hz));
    }
    assert!(a.api617_lq.iter().any(|p| p.loop_unstable));
}
