//! `odsmc trim` end to end: the binary on the textbook's acceptance point (Stevens & Lewis
//! Table 3.6-3, V_t = 502 ft/s, sea level, x_cg = 0.35 and 0.30), the table output, and the
//! exit codes of the error paths.

use std::process::{Command, Output};

fn odsmc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_odsmc")).args(args).output().expect("the odsmc binary runs")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn textbook_trim_point_as_json() {
    let v = json(&odsmc(&["trim", "--vt", "502", "--alt", "0", "--json"]));
    // Table 3.6-3: α = 0.03691 rad, θ = α, δe = −0.7588°, throttle 0.1385 — within half a unit
    // of the printed last digit (the printed values are rounded).
    assert!((num(&v, "alpha_rad") - 0.03691).abs() <= 0.5e-5);
    assert!((num(&v, "theta_rad") - 0.03691).abs() <= 0.5e-5);
    assert!((num(&v, "elevator_deg") + 0.7588).abs() <= 0.5e-4);
    assert!((num(&v, "throttle") - 0.1385).abs() <= 0.5e-4);
    assert!(num(&v, "residual") <= 1e-9);
    assert_eq!(num(&v, "xcg"), 0.35);
    assert_eq!(v["state"].as_array().map(|a| a.len()), Some(7));
}

#[test]
fn cg_and_climb_options() {
    // Table 3.6-3, x_cg = 0.30: α = 0.03936 rad, δe = −1.931°, throttle 0.1485.
    let v = json(&odsmc(&["trim", "--vt", "502", "--alt", "0", "--xcg", "0.3", "--json"]));
    assert!((num(&v, "alpha_rad") - 0.03936).abs() <= 0.5e-5);
    assert!((num(&v, "elevator_deg") + 1.931).abs() <= 0.5e-3);
    assert!((num(&v, "throttle") - 0.1485).abs() <= 0.5e-4);
    // A 3° climb: θ = α + γ, more throttle than level flight.
    let c = json(&odsmc(&["trim", "--vt", "502", "--alt", "0", "--gamma", "3", "--json"]));
    assert!((num(&c, "theta_rad") - num(&c, "alpha_rad") - 3f64.to_radians()).abs() < 1e-12);
    assert!(num(&c, "throttle") > 0.1385);
}

#[test]
fn readable_table_without_json() {
    let out = odsmc(&["trim", "--vt", "502", "--alt", "0"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("stand-in for the thesis's HIRM"), "{text}");
    for key in ["alpha", "theta", "elevator", "throttle", "residual"] {
        assert!(text.contains(key), "{key} missing in\n{text}");
    }
    assert!(text.contains("-0.7588°"), "{text}");
}

#[test]
fn exit_codes_of_the_error_paths() {
    // Below the minimum speed: a well-formed request without a trim → 1.
    let out = odsmc(&["trim", "--vt", "100", "--alt", "0"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no trim exists"));
    assert!(out.stdout.is_empty());
    // Supersonic, above the engine tables, negative speed, bad c.g. → 2.
    for args in [
        &["trim", "--vt", "1300", "--alt", "0"][..],
        &["trim", "--vt", "502", "--alt", "60000"][..],
        &["trim", "--vt", "-5", "--alt", "0"][..],
        &["trim", "--vt", "502", "--alt", "0", "--xcg", "2"][..],
    ] {
        let out = odsmc(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("odsmc: error: "));
    }
    // Missing required option: clap's usage error, also 2.
    assert_eq!(odsmc(&["trim", "--vt", "502"]).status.code(), Some(2));
}
