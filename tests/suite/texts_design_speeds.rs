//! `ambrotor design`'s default speeds cover the rotor's operating range: 0 to the larger of
//! 400 Hz and 1.2 × `[operating] max_speed_hz`, every 10 Hz (`study::stability::design_speeds_for`);
//! the grid is said at the top of the output, and a verdict unstable only above the operating
//! range says so.

use ambrotor::input::parse_rotor;
use ambrotor::study::stability::{design_speeds_for, design_speeds_hz};

fn seed_with(operating: &str) -> ambrotor::input::RotorSpec {
    let text = std::fs::read_to_string("examples/seed_rotor.toml").unwrap() + operating;
    parse_rotor(&text, "seed.toml").unwrap()
}

/// The seed (no `[operating]`) and a rotor whose maximum speed is at most 400/1.2 Hz keep the
/// 0:400:41 grid; above it the grid reaches 1.2 × the maximum speed rounded up to 10 Hz.
#[test]
fn the_default_grid_covers_the_operating_range() {
    let base = design_speeds_hz();
    assert_eq!(base.len(), 41);
    assert_eq!(base[40], 400.0);
    assert_eq!(design_speeds_for(&seed_with("")), base);
    let op = |max: f64| format!("\n[operating]\nmin_speed_hz = 50.0\nmax_speed_hz = {max:?}\n");
    assert_eq!(design_speeds_for(&seed_with(&op(180.0))), base);
    let g = design_speeds_for(&seed_with(&op(500.0)));
    assert_eq!((g.len(), g[0], g[60]), (61, 0.0, 600.0));
    assert!(g.windows(2).all(|w| (w[1] - w[0] - 10.0).abs() < 1e-12));
    let g = design_speeds_for(&seed_with(&op(345.0)));
    assert_eq!((g.len(), g[g.len() - 1]), (43, 420.0));
}

/// On the flywheel of `docs/wip/rotors/newuser_flywheel_pid.toml` (operating 50-150 Hz) PID
/// alone is unstable at 210-400 Hz only: its verdict says it lies above the operating range, and
/// the grid is said at the top of the output.
#[test]
fn an_instability_above_the_operating_range_is_said_to_be() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ambrotor"))
        .args([
            "--quiet",
            "design",
            "docs/wip/rotors/newuser_flywheel_pid.toml",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let top: Vec<&str> = text.lines().take(3).collect();
    assert!(
        top.iter()
            .any(|l| l.starts_with("speeds analysed: 0-400 Hz, 41 speeds")
                && l.ends_with("[operating] 50-150 Hz")),
        "{top:?}"
    );
    let pid = text.lines().find(|l| l.starts_with("PID: ")).unwrap();
    assert!(
        pid.starts_with("PID: UNSTABLE on the whole rotor at 210-400 Hz, above the operating range (max 150 Hz):"),
        "{pid}"
    );
}
