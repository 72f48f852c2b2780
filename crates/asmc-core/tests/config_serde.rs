//! The configurations as data (`serde` feature): every field by name,
//! nested as in Rust, read back to the same value; unknown keys and
//! wrong lengths refused with the path of the field.

#![cfg(feature = "serde")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use asmc_core::admittance::AdmittanceConfig;
use asmc_core::asmc::Config;

#[test]
fn both_configs_round_trip_through_json() {
    let c = Config::sawyer();
    let text = serde_json::to_string(&c).unwrap();
    assert_eq!(serde_json::from_str::<Config<7>>(&text).unwrap(), c);
    let a = AdmittanceConfig::paper();
    let text = serde_json::to_string(&a).unwrap();
    assert_eq!(
        serde_json::from_str::<AdmittanceConfig<7>>(&text).unwrap(),
        a
    );
}

#[test]
fn the_format_is_the_fields_by_name() {
    let v = serde_json::to_value(Config::sawyer()).unwrap();
    assert_eq!(v["tracking"]["kv"], 5.0);
    assert_eq!(v["tracking"]["normal_rows"], "zero_error");
    assert_eq!(v["posture"]["q0"].as_array().unwrap().len(), 7);
    assert_eq!(v["gain_modes"][0]["mode"], "adaptive");
    assert_eq!(v["gain_modes"][0]["mu"], 0.02);
    assert_eq!(v["max_weights"][0], 1.0);
    assert!(v["max_weights"][1].is_null());
    assert!(v["rate_filter_hz"].is_null());
    assert_eq!(v["safety"]["frozen_ticks"], 10);
}

#[test]
fn unknown_keys_and_wrong_lengths_are_refused() {
    let mut v = serde_json::to_value(Config::sawyer()).unwrap();
    v["tracking"]["kvv"] = 1.0.into();
    let e = serde_json::from_value::<Config<7>>(v)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `kvv`"), "{e}");
    let mut v = serde_json::to_value(Config::sawyer()).unwrap();
    v["posture"]["q0"] = serde_json::json!([0.0, 1.0]);
    assert!(serde_json::from_value::<Config<7>>(v).is_err());
    // A gain mode without μ or window takes the paper's.
    let mut v = serde_json::to_value(Config::sawyer()).unwrap();
    v["gain_modes"][3] = serde_json::json!({"mode": "adaptive"});
    let c: Config<7> = serde_json::from_value(v).unwrap();
    assert_eq!(c.gain_modes[3], Config::sawyer().gain_modes[3]);
}
