//! `odsmc bench-suite` on a few plants: discrete COMPleib data are not re-discretised, plants
//! outside m ≤ p < n get "n/a" with the reason, thesis specs run their own design, and the two
//! result files are written.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

#[test]
fn suite_on_a_subset() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("odsmc-bench-suite-test-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_odsmc"))
        .args(["bench-suite", "--only", "AC5,AC12,REA1,dc-motor", "--quiet", "--json", "--out-dir"])
        .arg(&dir)
        .current_dir(&root)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["plants"].as_array().unwrap();
    let row = |n: &str| rows.iter().find(|r| r["name"] == n).unwrap_or_else(|| panic!("{n} missing"));
    assert_eq!(rows.len(), 4);

    // AC5 is discrete in the source (README of the data): used as given, τ = 1 s nominal.
    let ac5 = row("AC5");
    assert!(ac5["discretisation"].as_str().unwrap().contains("discrete in the source"));
    assert_eq!(
        (ac5["n"].as_u64(), ac5["m"].as_u64(), ac5["p"].as_u64(), ac5["ts"].as_f64()),
        (Some(4), Some(2), Some(2), Some(1.0))
    );

    // AC12 has p = n = 4: outside the thesis's class.
    let ac12 = row("AC12");
    assert_eq!(ac12["thesis_dimensions"], false);
    assert_eq!(ac12["auto_k"]["status"], "n/a");
    assert!(ac12["auto_k"]["note"].as_str().unwrap().contains("m ≤ p < n"));

    // REA1 (n = 4, m = 2, p = 3) is continuous: ZOH at the rule's τ, on the 1–2–5 series.
    let rea1 = row("REA1");
    assert!(rea1["discretisation"].as_str().unwrap().starts_with("ZOH"));
    let ts = rea1["ts"].as_f64().unwrap();
    let mant = ts / 10f64.powf(ts.log10().floor());
    assert!([1.0, 2.0, 5.0].iter().any(|m| (mant - m).abs() < 1e-9), "{ts}");

    // The §5.5.2 spec's own design reproduces `odsmc design` (ρ₁ = 0.244527, errata-consistent).
    let dc = row("dc-motor");
    assert_eq!(dc["a1"], true);
    assert_eq!(dc["a2"], true);
    let r = dc["spec_design"]["rho1"].as_f64().unwrap();
    assert!((r - 0.244527).abs() < 1e-5, "{r}");
    for k in ["auto_k", "static_codesign", "dynamic", "dynamic_codesign"] {
        assert_eq!(dc[k]["status"], "ok", "{k}: {}", dc[k]);
        assert!(dc[k]["rho1"].as_f64().unwrap() > 0.0);
    }
    let md = std::fs::read_to_string(dir.join("results.md")).unwrap();
    assert!(md.contains("| plant | source | n | m | p |") && md.contains("| dc-motor |"));
    let js: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(js["plants"].as_array().unwrap().len(), 4);
    let _ = std::fs::remove_dir_all(&dir);
}
