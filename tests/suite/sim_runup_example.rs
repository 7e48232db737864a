//! The run-up acceptance: `ambrotor simulate examples/seed_rotor.toml runup` lifts the paper's
//! rotor through all of its critical speeds with PID + LQ (no touchdown, no current
//! saturation), and reports what PID alone does as it is. The example has no `[[unbalance]]`:
//! the run uses the stated default (ISO 21940-11 G 2.5 at the heaviest disk).

use std::process::Command;

/// `ambrotor simulate ARGS --json`, its JSON.
pub(crate) fn simulate(args: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .arg("simulate")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn runup(controller: &str) -> serde_json::Value {
    simulate(&[
        "examples/seed_rotor.toml",
        "runup",
        "--controller",
        controller,
    ])
}

pub(crate) fn speeds(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// PID + LQ lifts the example through its run-up: no touchdown, no saturation, the motion
/// stays far inside the 0.5 mm air gap (measured 1.5 µm, asserted below 50 µm: a tenth of the
/// gap), and the currents far below the 3 A limit (measured 0.18 A). Its critical speeds are
/// not judged: PID + LQ feeds back the design model's full state (ideal), its crossings are the
/// design model's closed-loop Campbell diagram's, which the simulation on its own does not
/// compute; the rotor-only crossings of this free-free rotor (131, 206, 329 Hz) are no speeds
/// of the machine and are passed by nobody.
#[test]
fn example_runup_with_pid_lq_stays_in_the_gap_and_its_crossings_are_not_judged() {
    let d = runup("lq");
    assert!(d["default_unbalance"].as_str().unwrap().contains("G 2.5"));
    let crit = speeds(&d["lq_target_speeds_hz"]);
    assert_eq!(crit.len(), 3, "{crit:?}");
    let r = &d["lq"];
    assert_eq!(r["critical_speeds_from"], "not_searched");
    assert!(speeds(&r["passed_critical_speeds_hz"]).is_empty());
    assert!(r["critical_speeds"].as_array().unwrap().is_empty());
    assert_eq!(r["touchdown"], false);
    assert_eq!(r["current_saturated"], false);
    assert!(r["ran_away_at_hz"].is_null());
    assert!(speeds(&r["max_displacement_m"]).iter().all(|x| *x < 5e-5));
    assert!(speeds(&r["max_current_a"]).iter().all(|i| *i < 3.0));
}

/// PID alone at the 10 kHz default is unstable in the sampled loop (its first bending mode
/// reaches |z| ≈ 1.0009): its orbit grows until the rotor meets the example's backup bearings
/// (clearance 0.25 mm, half the 0.5 mm air gap). The run continues through the touchdowns to
/// the end with a finite state; the rotor stays inside the protection of the backup bearings:
/// the penetration is the bearing's elastic deflection under the contact force (`δ = F / k`
/// to 5 %: the penalty's damping adds to `k δ` only while the orbit breathes) and uses less
/// than half the 0.25 mm between the clearance and the air gap
/// ([`ambrotor::sim::verdict::PROTECTION_FRACTION`]); every touchdown is a row, and no
/// critical speed at or above the first touchdown counts as passed (nor any, the loop being
/// unstable at every speed). Last run (2e8 N/m, 3000 N s/m, μ 0.2, spinning race, 150 V
/// supply bounding each coil's flux linkage): one touchdown on `top` from 62.2 Hz to the end,
/// a forward whirl at 1161 Hz rolling on the race (as fast without friction: the loop, not
/// the friction, keeps it), 66.1 µm, 13.2 kN; with the 20 kHz Tustin chain of a real DSP loop
/// 34.8 µm, 7.2 kN.
#[test]
fn pid_alone_is_reported_as_it_is() {
    let r = &runup("pid")["pid"];
    assert!(r["diverged_at_s"].is_null(), "{r}");
    assert_eq!(r["touchdown"], true, "{}", r["verdict"]);
    let rows = r["touchdowns"].as_array().unwrap();
    assert!(!rows.is_empty());
    for t in rows {
        assert!(t["peak_force_n"].as_f64().unwrap() > 0.0);
        assert!(t["duration_s"].as_f64().unwrap() > 0.0);
        assert!(t["speed_hz"].as_f64().unwrap().is_finite());
        assert!(t["whirl"].is_string());
        assert!(t["station"].is_string());
        // Rolling without slip on the spinning race (slip below 0.1 % of the surface speed,
        // over a touchdown of at least 50 ms, several whirl periods): the whirl in contact is
        // the kinematic −(Ω − ω_r) R / (c + δ), to 5 % (both are means over a touchdown whose
        // speed, race speed and penetration vary, and the mean of a product is not the product
        // of the means) plus what the slip itself allows: a slip `s` of the surface speed
        // `Ω R` moves the rolling rate by up to `s Ω R / (c + δ)`, with R = 11.8 mm, c + δ ≈
        // 0.26 mm that is `s` times 45 Ω (at 250 Hz and s = 7e-4, 7.7 Hz of a 67 Hz rate).
        // The bound on the slip is tight because the race spins up towards the journal's
        // speed: the rolling rate is the small difference Ω − ω_r, and a slip of 1 % of Ω R
        // is already of its order (a 61 ms touchdown at 0.9 % slip rolls at 93 Hz against a
        // kinematic −6 Hz).
        let slip = t["slip_fraction"].as_f64().unwrap_or(1.0);
        let long = t["duration_s"].as_f64().unwrap() >= 0.05;
        if let (true, Some(w)) = (slip < 1e-3 && long, t["contact_whirl_hz"].as_f64()) {
            let kin = t["rolling_whirl_hz"].as_f64().unwrap();
            let depth = 2.5e-4 + t["max_penetration_m"].as_f64().unwrap();
            let by_slip = slip * t["speed_hz"].as_f64().unwrap() * 11.8e-3 / depth;
            assert!(
                (w - kin).abs() < 0.05 * kin.abs() + by_slip,
                "{w} vs {kin} Hz at slip {slip} (slip allows {by_slip} Hz)"
            );
        }
    }
    let (c, k, gap) = (2.5e-4, 2.0e8, 5.0e-4);
    let pen = speeds(&r["max_penetration_m"]);
    let force = speeds(&r["peak_contact_force_n"]);
    assert!(pen.iter().all(|p| *p < 0.5 * (gap - c)), "{pen:?}");
    assert!(force.iter().any(|f| *f > 0.0));
    for (p, f) in pen.iter().zip(&force) {
        assert!((k * p - f).abs() <= 0.05 * f.max(1.0), "{p} m vs {f} N");
    }
    assert!(r["friction_energy_j"].as_f64().unwrap() >= 0.0);
    let first = rows
        .iter()
        .map(|t| t["speed_hz"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(speeds(&r["passed_critical_speeds_hz"])
        .iter()
        .all(|c| 1.15 * c < first));
    assert!(r["passed_critical_speeds_hz"]
        .as_array()
        .unwrap()
        .is_empty());
    let verdict = r["verdict"].as_str().unwrap();
    assert!(verdict.contains("touched down"), "{verdict}");
    assert!(
        verdict.contains("stayed inside the backup clearance"),
        "{verdict}"
    );
}

fn unbalance(controller: &str, speed: &str) -> serde_json::Value {
    let file = "examples/seed_rotor.toml";
    simulate(&[
        file,
        "unbalance",
        "--speed",
        speed,
        "--controller",
        controller,
    ])
}

/// A constant-speed run passes no critical speed, whatever it shows; PID + LQG's 1× current
/// stays below the 0.4 A bias at 150 Hz (measured 0.13 / 0.20 A) and exceeds it at 340 Hz on
/// both AMBs (the current reaches the 3 A limit and the rotor drifts onto its backup bearings:
/// the negative stiffness grows with the current), flagged per AMB with its speed range.
#[test]
fn a_constant_speed_run_passes_nothing_and_flags_current_beyond_bias() {
    let low = &unbalance("lqg", "150")["lqg"];
    assert!(low["current_beyond_bias"].as_array().unwrap().is_empty());
    assert!(speeds(&low["max_current_a"]).iter().all(|i| *i < 0.4));
    let high = &unbalance("lqg", "340")["lqg"];
    let flags = high["current_beyond_bias"].as_array().unwrap();
    let ambs: Vec<&str> = flags.iter().map(|f| f["amb"].as_str().unwrap()).collect();
    assert_eq!(ambs, ["B2", "B6"]);
    for f in flags {
        assert_eq!(f["from_hz"].as_f64(), Some(340.0));
        assert_eq!(f["to_hz"].as_f64(), Some(340.0));
    }
    for r in [low, high] {
        assert!(r["passed_critical_speeds_hz"]
            .as_array()
            .unwrap()
            .is_empty());
    }
    assert!(high["verdict"]
        .as_str()
        .unwrap()
        .contains("needed more than its bias current"));
}
