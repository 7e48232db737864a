//! `[controller] kind`, `[controller.chain]`, `[controller.amb.<name>]`, `[operating]` and
//! `[rotor] orientation`: values read as written, defaults as documented, and bad values refused
//! with file:line:key: reason.

use ambrotor::input::{
    parse_rotor, ChainSpec, ControllerLaw, Discretisation, OperatingRange, Orientation,
    RotorFileError,
};

const BASE: &str = r#"[rotor]
name = "r"

[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[shaft]]
length = 0.6
outer_diameter = 0.05
material = "steel"
elements = 6

[[amb]]
name = "A"
z = 0.1
current_gain = 80.0
negative_stiffness = 2e5

[[amb]]
name = "B"
z = 0.5
current_gain = 80.0
negative_stiffness = 2e5
"#;

fn with(extra: &str) -> String {
    format!("{BASE}\n{extra}")
}

/// Line of the first occurrence of `needle` in `text` (1-based).
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1
}

fn check(text: &str, needle: &str, key: &str, reason: &str) {
    let e: RotorFileError = parse_rotor(text, "bad.toml").expect_err("must be refused");
    let msg = e.to_string();
    assert!(msg.starts_with("bad.toml:"), "{msg}");
    assert_eq!(e.line(), Some(line_of(text, needle)), "{msg}");
    assert!(e.key().unwrap().contains(key), "key {key:?} in {msg}");
    assert!(msg.contains(reason), "reason {reason:?} in {msg}");
}

/// Without the new tables: lead-lag, ideal chain (Padé order 2, Tustin), no operating range,
/// vertical.
#[test]
fn defaults() {
    let spec = parse_rotor(BASE, "ok.toml").unwrap();
    let r = &spec.controller.radial;
    assert_eq!(r.law, ControllerLaw::LeadLag);
    assert_eq!(r.chain, ChainSpec::default());
    assert_eq!(r.chain.pade_order, 2);
    assert_eq!(r.chain.discretisation, Discretisation::Tustin);
    assert!(r.chain.amplifier_bandwidth_hz.is_none() && r.chain.sample_rate_hz.is_none());
    assert_eq!(spec.operating, None);
    assert_eq!(spec.orientation, Orientation::Vertical);
}

/// A common PID with the default derivative filter `10 k_p/(2π k_d)`, a chain, and AMB "B"
/// overriding the law with a transfer function and the sample rate only (the other chain keys
/// are inherited).
#[test]
fn common_law_chain_and_override() {
    let text = with(
        r#"
[operating]
min_speed_hz = 50.0
max_speed_hz = 150.0

[controller]
kind = "pid"
kp = 6000.0
ki = 1000.0
kd = 4.0

[controller.chain]
amplifier_bandwidth_hz = 1500.0
sensor_bandwidth_hz = 5000.0
delay_s = 5e-5
pade_order = 1
sample_rate_hz = 10000.0

[controller.amb.B]
kind = "transfer"
numerator = [1.0, 100.0]
denominator = [1.0, 1000.0]
gain = 5000.0

[controller.amb.B.chain]
sample_rate_hz = 20000.0
discretisation = "zoh"
"#,
    );
    let spec = parse_rotor(&text, "ok.toml").unwrap();
    assert_eq!(
        spec.operating,
        Some(OperatingRange {
            min_speed_hz: 50.0,
            max_speed_hz: 150.0
        })
    );
    let r = &spec.controller.radial;
    let a = r.for_amb("A");
    let ControllerLaw::Pid {
        kp,
        ki,
        kd,
        derivative_filter_hz,
    } = a.law
    else {
        panic!("{:?}", a.law);
    };
    assert_eq!((kp, ki, kd), (6000.0, 1000.0, 4.0));
    let wd = derivative_filter_hz.unwrap();
    assert!((wd - 10.0 * 6000.0 / (2.0 * std::f64::consts::PI * 4.0)).abs() < 1e-9);
    assert_eq!(a.chain.pade_order, 1);
    assert_eq!(a.chain.sample_rate_hz, Some(10000.0));
    let b = r.for_amb("B");
    assert_eq!(
        b.law,
        ControllerLaw::Transfer {
            numerator: vec![1.0, 100.0],
            denominator: vec![1.0, 1000.0],
            gain: 5000.0
        }
    );
    assert_eq!(b.chain.sample_rate_hz, Some(20000.0));
    assert_eq!(b.chain.discretisation, Discretisation::Zoh);
    assert_eq!(b.chain.amplifier_bandwidth_hz, Some(1500.0));
    assert_eq!(b.chain.delay_s, Some(5e-5));
}

#[test]
fn statespace_kind() {
    let text = with(
        "[controller]\nkind = \"statespace\"\na = [[0.0, 1.0], [-4.0, -2.0]]\nb = [0.0, 1.0]\nc = [1000.0, 10.0]\nd = 5.0\n",
    );
    let spec = parse_rotor(&text, "ok.toml").unwrap();
    assert_eq!(
        spec.controller.radial.law,
        ControllerLaw::StateSpace {
            a: vec![vec![0.0, 1.0], vec![-4.0, -2.0]],
            b: vec![0.0, 1.0],
            c: vec![1000.0, 10.0],
            d: 5.0
        }
    );
}

#[test]
fn bad_controller_values_are_refused_with_their_line() {
    check(
        &with("[controller]\nkind = \"pdi\"\n"),
        "kind = \"pdi\"",
        "controller.kind",
        "unknown kind",
    );
    check(
        &with("[controller]\nkind = \"pid\"\nkp = -1.0\n"),
        "kp = -1.0",
        "controller.kp",
        "must not be negative",
    );
    check(
        &with("[controller]\nkind = \"transfer\"\nnumerator = [1.0, 0.0, 0.0]\ndenominator = [1.0, 1.0]\n"),
        "numerator = [1.0, 0.0, 0.0]",
        "controller.numerator",
        "improper",
    );
    check(
        &with("[controller]\nkind = \"transfer\"\nnumerator = [1.0]\ndenominator = [0.0, 1.0]\n"),
        "denominator = [0.0, 1.0]",
        "controller.denominator",
        "leading",
    );
    check(
        &with(
            "[controller]\nkind = \"transfer\"\nkp = 1.0\nnumerator = [1.0]\ndenominator = [1.0]\n",
        ),
        "kp = 1.0",
        "controller.kp",
        "not a key of kind",
    );
    check(
        &with("[controller]\nkp = 1.0\n"),
        "kp = 1.0",
        "controller.kp",
        "give `kind`",
    );
    check(
        &with("[controller]\nkind = \"statespace\"\na = [[0.0, 1.0], [1.0]]\nb = [0.0, 1.0]\nc = [1.0, 0.0]\n"),
        "a = [[0.0",
        "controller.a[1]",
        "square",
    );
    check(
        &with("[controller]\nkind = \"statespace\"\na = [[0.0]]\nb = [0.0, 1.0]\nc = [1.0]\n"),
        "b = [0.0, 1.0]",
        "controller.b",
        "2 values for 1 states",
    );
    check(
        &with("[controller]\nkind = \"pid\"\nkd = 1.0\n"),
        "kind = \"pid\"",
        "controller.derivative_filter_hz",
        "missing",
    );
    check(
        &with("[controller.amb.C]\nkind = \"leadlag\"\n"),
        "[controller.amb.C]",
        "controller.amb.C",
        "no AMB named \"C\"",
    );
    check(
        &with("[controller.chain]\npade_order = 3\n"),
        "pade_order = 3",
        "controller.chain.pade_order",
        "must be 1 or 2",
    );
    check(
        &with("[controller.chain]\ndelay_s = 0.0\n"),
        "delay_s = 0.0",
        "controller.chain.delay_s",
        "must be positive",
    );
    check(
        &with("[controller.amb.A.chain]\ndiscretisation = \"euler\"\n"),
        "discretisation",
        "controller.amb.A.chain.discretisation",
        "unknown rule",
    );
}

#[test]
fn bad_operating_and_orientation_are_refused() {
    check(
        &with("[operating]\nmin_speed_hz = 100.0\nmax_speed_hz = 50.0\n"),
        "max_speed_hz = 50.0",
        "operating.max_speed_hz",
        "below the minimum",
    );
    check(
        &with("[operating]\nmin_speed_hz = 0.0\nmax_speed_hz = 50.0\n"),
        "min_speed_hz = 0.0",
        "operating.min_speed_hz",
        "must be positive",
    );
    check(
        &BASE.replace("name = \"r\"", "name = \"r\"\norientation = \"sideways\""),
        "orientation",
        "rotor.orientation",
        "unknown orientation",
    );
    let h = BASE.replace("name = \"r\"", "name = \"r\"\norientation = \"horizontal\"");
    assert_eq!(
        parse_rotor(&h, "ok.toml").unwrap().orientation,
        Orientation::Horizontal
    );
}
