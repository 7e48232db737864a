//! A PID tuning that reports success has checked stability; a failure names the pole and its
//! root cause (a 90 kg compressor-like rotor, k_i = 300 N/A, k_s = 1.5e6 N/m,
//! was reported "closed-loop rigid modes at rest: [35.00, 85.00] Hz" as met while the loop had a
//! real pole at +137 /s).

use ambrotor::closedloop::{design, DesignError, TuningError};
use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;

const COMPRESSOR: &str = r#"
[rotor]
name = "compressor"

[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[shaft]]
length = 1.2
outer_diameter = 0.1
material = "steel"
elements = 24

[[disk]]
name = "impeller"
z = 0.6
width = 0.08
outer_diameter = 0.25
inner_diameter = 0.1
material = "steel"

[[amb]]
name = "NDE"
z = 0.15
current_gain = 300.0
negative_stiffness = 1.5e6

[[amb]]
name = "DE"
z = 1.05
current_gain = 300.0
negative_stiffness = 1.5e6

[[sensor]]
name = "S_NDE"
z = 0.1

[[sensor]]
name = "S_DE"
z = 1.1
"#;

fn unstable(text: &str) -> (f64, f64, String) {
    let spec = parse_rotor(text, "compressor.toml").unwrap();
    let model = FeModel::new(&spec);
    match design(&spec, &model, &[0.0]) {
        Err(DesignError::Tuning(TuningError::Unstable {
            pole_re,
            pole_im,
            cause,
            ..
        })) => (pole_re, pole_im, cause),
        Err(other) => panic!("another error: {other}"),
        Ok(d) => panic!("reported as tuned: {:?}", d.analyses.rigid_modes_hz),
    }
}

/// The static condition: with the paper's lead-lag (|C(jω)|/C(0) = 14.4 at 35 Hz) the tuned
/// static stiffness k_i K is 1.4e5 N/m against k_s = 1.5e6 N/m. The unstable pole is real, near
/// the rigid rotor's negative-stiffness pole sqrt((k_s − k_i K)/m) with m = 50 kg per AMB
/// (about 165 /s; the lead-lag's own dynamics move it, so only its sign and realness are
/// asserted), and raising k_i is not offered as a remedy (k_i K does not depend on it).
#[test]
fn static_condition_is_the_named_cause() {
    for targets in ["", "\n[controller.pid]\nrigid_targets_hz = [60.0, 120.0]\n"] {
        let (re, im, cause) = unstable(&format!("{COMPRESSOR}{targets}"));
        assert!(re > 0.0 && im.abs() < 1e-6 * re, "{re} {im}");
        assert!(cause.contains("not above k_s"), "{cause}");
        assert!(cause.contains("whatever k_i is"), "{cause}");
    }
}

/// With less lead the static condition holds, and the pole that remains unstable is
/// oscillating (an elastic mode): the cause says so, with its frequency, not the static one.
#[test]
fn elastic_instability_names_its_mode() {
    let text = format!("{COMPRESSOR}\n[controller.pid]\nalpha1 = 1.5\nalpha2 = 1.5\n");
    let (re, im, cause) = unstable(&text);
    assert!(re > 0.0 && im.abs() > 100.0 * re, "{re} {im}");
    let hz = im.abs() / (2.0 * std::f64::consts::PI);
    assert!(cause.contains(&format!("{hz:.1} Hz")), "{cause}");
    assert!(cause.contains("k_i K > k_s holds"), "{cause}");
}
