//! design.json states one verdict per controller and one meaning per key (the UFU rig, 20 kHz
//! DSP, whose three controllers are judged on different loops): `stable` is every controller
//! stable as built; `min_damping_ratio` is each verdict's least damped pole; the
//! `design_model_*` verdicts are the design model (the EROM) in the loop the verdict is on, the
//! `analog_design_model_*` ones the continuous design model (the closed-loop Campbell).

use ambrotor::study::Study;
use serde_json::Value;
use std::path::Path;

const SPEEDS: [f64; 5] = [0.0, 100.0, 200.0, 300.0, 400.0];

fn empty(v: &Value) -> bool {
    v.as_array().expect("a list").is_empty()
}

#[test]
fn ufu_design_json_keys_agree() {
    let study = Study::load(Path::new("examples/ufu_amb_rig.toml")).unwrap();
    let j = serde_json::to_value(study.design_document(&SPEEDS).unwrap()).unwrap();
    let all = ["pid", "lq", "lqg"];
    for c in all {
        let v = &j["verdicts"][c];
        assert_eq!(j[format!("stable_{c}")], v["stable"], "{c}");
        assert_eq!(
            v["stable"].as_bool(),
            Some(empty(&j["unstable_speeds_hz"][c]))
        );
        assert_eq!(
            j["min_damping_ratio"][c], v["least_damped"]["damping_ratio"],
            "{c}: min_damping_ratio is the verdict's least damped pole"
        );
        assert_eq!(
            v["design_model_stable"].as_bool(),
            Some(empty(&j["design_model_unstable_speeds_hz"][c])),
            "{c}"
        );
        assert_eq!(
            v["analog_design_model_stable"].as_bool(),
            Some(empty(&j["analog_design_model_unstable_speeds_hz"][c])),
            "{c}"
        );
        let analog: Vec<Value> = j["campbell"][c]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["stable"] == Value::Bool(false))
            .map(|p| p["speed_hz"].clone())
            .collect();
        assert_eq!(
            j["analog_design_model_unstable_speeds_hz"][c],
            Value::Array(analog)
        );
    }
    for c in ["pid", "lqg"] {
        assert_eq!(
            j["design_model_unstable_speeds_hz"][c],
            j["whole_rotor"][c]["design_model_unstable_speeds_hz"],
            "{c}: one design-model verdict"
        );
    }
    // PID + LQ's loop is the design model's: its design-model verdict is its verdict.
    assert_eq!(
        j["design_model_unstable_speeds_hz"]["lq"],
        j["unstable_speeds_hz"]["lq"]
    );
    let every = all
        .iter()
        .all(|c| j[format!("stable_{c}")] == Value::Bool(true));
    assert_eq!(j["stable"].as_bool(), Some(every));
    // The UFU rig: every controller is unstable as built somewhere.
    assert_eq!(j["stable"], Value::Bool(false));
    assert_eq!(j["stable_lq"], Value::Bool(false));
}
