//! The EROM's default stations that fail say so with a set that works: on the supercritical
//! long shaft of `docs/wip/rotors/newuser_longshaft.toml` with `[erom] modes = 3` the default
//! stations (ends, AMBs, sensors, disks: two sensor/AMB pairs 30 mm apart) leave the reference
//! body a negative mass. The error names them, the cause (the mass) and the first candidate set
//! that works; written into the file under `[erom] stations`, that set is identified with a
//! positive reference body and reproduces the FE frequencies at rest within the 5 % default
//! (the check every design applies).

use ambrotor::erom::{default_stations, Erom, EromError};
use ambrotor::fe::FeModel;
use ambrotor::input::parse_rotor;

const LONGSHAFT: &str = "docs/wip/rotors/newuser_longshaft.toml";

#[test]
fn the_long_shafts_failing_default_stations_name_a_set_that_works() {
    let text = std::fs::read_to_string(LONGSHAFT).unwrap();
    assert!(text.contains("[erom]\nmodes = 3\n"));
    let spec = parse_rotor(&text, LONGSHAFT).unwrap();
    let model = FeModel::new(&spec);
    let err = Erom::identify(&spec, &model).unwrap_err();
    let EromError::DefaultStations {
        tried,
        cause,
        working,
        ..
    } = &err
    else {
        panic!("not the default stations' error: {err}");
    };
    assert_eq!(*tried, default_stations(&spec));
    assert!(
        matches!(**cause, EromError::NonPhysical { what: "mass", value, .. } if value < 0.0),
        "{cause}"
    );
    let z = working.as_ref().expect("a set that works");
    let list: Vec<String> = z.iter().map(|v| format!("{v:?}")).collect();
    let key = format!("stations = [{}]", list.join(", "));
    let words = err.to_string();
    assert!(words.contains(&format!("`[erom] {key}`")), "{words}");
    assert!(words.contains("-4.6012e-1 kg"), "{words}");
    // The set written into the file, as the error says.
    let fixed = text.replace("[erom]\n", &format!("[erom]\n{key}\n"));
    let spec = parse_rotor(&fixed, "fixed.toml").unwrap();
    assert_eq!(spec.erom.stations.as_deref(), Some(z.as_slice()));
    let model = FeModel::new(&spec);
    let erom = Erom::identify_checked(&spec, &model).unwrap();
    assert!(erom.reference.mass_kg > 0.0, "{}", erom.reference.mass_kg);
    for (fe, e) in erom.frequencies_at_rest_hz().unwrap() {
        assert!((e / fe - 1.0).abs() <= 0.05, "{e} Hz vs the FE's {fe} Hz");
    }
}
