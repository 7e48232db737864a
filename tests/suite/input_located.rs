//! Values that only the analysis can judge (the operating range against the analysed speeds, a
//! loop delay against the sample rate) are refused with the file, line, column, key and reason,
//! like the parser's errors, and never reach an allocation of the size they imply.

use ambrotor::control::{zoh_with_delays, ControllerError};
use ambrotor::statespace::StateSpace;
use ambrotor::study::Study;
use faer::Mat;

fn seed() -> String {
    std::fs::read_to_string("examples/seed_rotor.toml").unwrap()
}

/// 1-based line and column of the first `needle` in `text`.
fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    (line, at - before.rfind('\n').map_or(0, |p| p + 1) + 1)
}

/// rpm typed for Hz in `[operating]`: the design's refusal points to the value in the file.
#[test]
fn operating_range_beyond_the_analysis_names_file_line_and_key() {
    let text = seed() + "\n[operating]\nmin_speed_hz = 50.0\nmax_speed_hz = 21000.0\n";
    let spec = ambrotor::input::parse_rotor(&text, "seed_rpm.toml").unwrap();
    let speeds: Vec<f64> = (0..=8).map(|i| 50.0 * i as f64).collect();
    let e = Study::new(spec)
        .design(&speeds)
        .expect_err("refused")
        .to_string();
    let (line, column) = line_col(&text, "21000.0");
    let at = format!("seed_rpm.toml:{line}:{column}: `operating.max_speed_hz`: 21000 Hz");
    assert!(e.starts_with(&at), "{e}\nexpected it to start with {at}");
    assert!(e.contains("350.0 Hz"), "the rpm reading: {e}");
}

/// A delay in milliseconds typed as seconds (30 s at the default 10 kHz: 3e5 samples) is
/// refused where it is written.
#[test]
fn a_delay_of_thousands_of_samples_is_refused_at_its_key() {
    let text = seed().replace("[controller.chain]", "[controller.chain]\ndelay_s = 30.0");
    assert!(
        text.contains("delay_s = 30.0"),
        "the seed has a chain table"
    );
    let e = ambrotor::input::parse_rotor(&text, "seed_delay.toml")
        .expect_err("refused")
        .to_string();
    let (line, column) = line_col(&text, "30.0");
    let at = format!("seed_delay.toml:{line}:{column}: `controller.chain.delay_s`");
    assert!(e.starts_with(&at), "{e}");
    assert!(e.contains("samples of delay"), "{e}");
}

/// The sampled plant itself refuses a delay beyond the limit (a rate given on the command line
/// can make a file's delay long): a typed error, not an allocation failure.
#[test]
fn the_sampled_plant_refuses_a_delay_beyond_the_limit() {
    let sys = StateSpace::new(
        Mat::from_fn(1, 1, |_, _| -1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 1),
        None,
    )
    .unwrap();
    let e = zoh_with_delays(&sys, 1e-5, &[1.0]).expect_err("1e5 samples of delay");
    assert!(matches!(e, ControllerError::DelayTooLong { .. }), "{e}");
    assert!(
        zoh_with_delays(&sys, 1e-5, &[2.5e-5]).is_ok(),
        "2.5 samples are a delay"
    );
}
