//! `odsmc analyze` end to end: the JSON contract on thesis plants and one clear, non-zero-exit
//! message per malformed spec.

use std::path::PathBuf;
use std::process::Command;

fn odsmc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_odsmc"))
}

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn tmp_spec(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("odsmc-analyze-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn json_of(path: &std::path::Path) -> serde_json::Value {
    let out = odsmc().arg("analyze").arg(path).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn pairs(v: &serde_json::Value) -> Vec<(f64, f64)> {
    v.as_array().unwrap().iter().map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap())).collect()
}

#[test]
fn dc_motor_json_contract() {
    let j = json_of(&examples().join("dc_motor.toml"));
    for key in ["G", "H", "C", "poles", "invariant_zeros", "fictitious_zeros", "assumptions"] {
        assert!(j.get(key).is_some(), "missing key {key}");
    }
    let a = &j["assumptions"];
    assert_eq!(a["A1"], true);
    assert_eq!(a["A2"], true);
    assert_eq!(a["controllable"], true);
    assert_eq!(a["observable"], true);
    // §5.5.2, Remark 5.5.1: zeros {−1.3911, −0.0376}; the 4-decimal data moves them by ~1e-3 (errata).
    let mut z = pairs(&j["invariant_zeros"]);
    z.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    assert_eq!(z.len(), 2);
    assert!((z[0].0 + 1.3911).abs() < 2e-3 && z[0].1 == 0.0, "{z:?}");
    assert!((z[1].0 + 0.0376).abs() < 2e-3 && z[1].1 == 0.0, "{z:?}");
    assert_eq!(j["G"][1][1].as_f64().unwrap(), 0.6282);
}

#[test]
fn beaver_fictitious_triple_has_no_zeros() {
    // §3.4: "the fictitious system (G, H, L) does not have invariant zeros".
    let j = json_of(&examples().join("dh_beaver.toml"));
    assert_eq!(j["fictitious_zeros"].as_array().unwrap().len(), 0);
}

#[test]
fn continuous_plant_is_discretised_by_zoh() {
    // §7.3 HIRM at Mach 0.3, τ = 0.025: printed Gp to 4 decimals, zeros {−0.9962, 0.9874}.
    let spec = tmp_spec(
        "hirm.toml",
        r#"
[plant]
sample_time = 0.025
A = [[-0.5430, 0.9826, 0.0], [-1.0674, -0.4144, 0.0], [0.0, 1.0, 0.0]]
B = [[-0.1114], [-3.2599], [0.0]]
C = [[0.0, 0.0, 1.0]]
"#,
    );
    let j = json_of(&spec);
    assert!((j["G"][0][0].as_f64().unwrap() - 0.9862).abs() < 5e-5);
    assert!((j["G"][1][0].as_f64().unwrap() + 0.0264).abs() < 5e-5);
    assert!((j["H"][1][0].as_f64().unwrap() + 0.0810).abs() < 5e-5);
    let mut z = pairs(&j["invariant_zeros"]);
    z.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    assert!((z[0].0 + 0.9962).abs() < 1e-4 && (z[1].0 - 0.9874).abs() < 1e-4, "{z:?}");
}

#[test]
fn a_violated_assumption_is_reported_not_an_error() {
    // G singular: A1 false, fictitious zeros null, exit 0.
    let spec = tmp_spec(
        "singular.toml",
        "[plant]\nsample_time = 0.1\nG = [[0.0, 1.0], [0.0, 0.0]]\nH = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\n",
    );
    let j = json_of(&spec);
    assert_eq!(j["assumptions"]["A1"], false);
    assert!(j["fictitious_zeros"].is_null());
}

#[test]
fn bad_specs_fail_with_a_message_naming_the_key() {
    let good = "[plant]\nsample_time = 0.1\nG = [[0.5, 0.1], [0.0, 0.3]]\nH = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\n";
    let cases: Vec<(&str, String, &str)> = vec![
        ("missing-ts", good.replace("sample_time = 0.1\n", ""), "sample_time"),
        ("ragged", good.replace("[0.0, 0.3]", "[0.0]"), "plant.G"),
        ("wrong-size-h", good.replace("H = [[0.0], [1.0]]", "H = [[0.0], [1.0], [2.0]]"), "H"),
        ("nan", good.replace("0.3", "nan"), "plant.G"),
        ("syntax", good.replace("]]\nH", "]\nH"), "x.toml"),
        ("unknown-key", good.replace("H =", "Hh ="), "Hh"),
        ("no-plant", "name = \"x\"\n".into(), "plant"),
        ("both-kinds", good.replace("C =", "A = [[1.0]]\nC ="), "plant"),
    ];
    for (name, text, needle) in cases {
        let p = tmp_spec(&format!("{name}.toml"), &text);
        let out = odsmc().arg("analyze").arg(&p).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("odsmc: error:"), "{name}: {err}");
        let needle = if needle == "x.toml" { format!("{name}.toml") } else { needle.to_string() };
        assert!(err.contains(&needle), "{name}: {err}");
    }
    let out = odsmc().arg("analyze").arg("/nonexistent/spec.toml").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read spec file"));
}
