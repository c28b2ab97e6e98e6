//! `odsmc sweep`: the theory check on the thesis loops, shard/merge equality, determinism, plant
//! families and error handling. Runs the release binary on the repository's spec files.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn odsmc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_odsmc")).args(args).current_dir(repo()).output().expect("run odsmc");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odsmc-sweep-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn kind_stats<'a>(row: &'a Value, kind: &str) -> &'a Value {
    row["kinds"].as_array().unwrap().iter().find(|k| k["kind"] == kind).map(|k| &k["stats"]).unwrap()
}

/// §5.5.2 (DC motor, static ODSMC with integral action) and §4.4.1 (HIRM Mach 0.8, dynamic ODSMC):
/// no sampled cone-bounded uncertainty destabilises the loop below ρ₁, and the worst constant gain
/// destabilises it just above, where an independent frequency sweep puts the real stability radius.
#[test]
fn below_rho1_nothing_destabilises_the_thesis_loops() {
    let (code, out, err) = odsmc(&[
        "sweep",
        "examples/dc_motor.toml",
        "examples/hirm_m08_dynamic.toml",
        "--rho",
        "0.25,0.75,0.99,1.05,1.15",
        "--relative",
        "--samples",
        "30",
        "--horizon",
        "20000",
        "--json",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let summary = &v["summary"];
    assert_eq!(summary["violations"], 0);
    for (ci, case) in summary["cases"].as_array().unwrap().iter().enumerate() {
        let info = &v["cases"][ci];
        let name = info["name"].as_str().unwrap();
        assert!(info["certificate"]["ok"].as_bool().unwrap(), "{name}: certificate");
        let rho1 = case["rho1"].as_f64().unwrap();
        // The LMI bound equals the small-gain radius 1/‖N(zI − A)⁻¹B‖∞ of these loops: a numpy
        // frequency sweep (1e5 points) gives 1/‖T‖∞ = ρ₁(1 + 1.4e-6) for the DC motor and
        // ρ₁(1 + 4.2e-6) for the HIRM (grid underestimates ‖T‖∞); 1e-4 allows for that grid.
        let sg = info["small_gain_radius"].as_f64().unwrap();
        assert!(sg >= rho1 * (1.0 - 1e-7) && sg <= rho1 * (1.0 + 1e-4), "{name}: small-gain {sg} vs ρ₁ {rho1}");
        let rows = case["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 5);
        for row in rows.iter().filter(|r| r["below_rho1"] == true) {
            for k in row["kinds"].as_array().unwrap() {
                let (kind, s) = (k["kind"].as_str().unwrap(), &k["stats"]);
                if kind == "param-unmatched" {
                    continue; // outside the theory
                }
                assert_eq!(s["n"], 30, "{name} {kind}");
                assert_eq!(s["stable"], 30, "{name} ρ = {} {kind}: {s}", row["rho"]);
                if let Some(sr) = s["max_sr"].as_f64() {
                    assert!(sr < 1.0, "{name} {kind}: spectral radius {sr}");
                }
            }
        }
        // Real stability radius of A + BΔN over constant Δ (m = 1: min over ω of the least-norm
        // real Δ with Δ T(e^{jω}) = 1), numpy, 1e5 frequencies: 1.0797 ρ₁ (DC motor), 1.0943 ρ₁
        // (HIRM). So no constant gain of norm 1.05 ρ₁ destabilises, and one of norm 1.15 ρ₁ does.
        let at = |rel: f64| rows.iter().find(|r| (r["rel"].as_f64().unwrap() - rel).abs() < 1e-9).unwrap();
        let w105 = kind_stats(at(1.05), "lti-worst");
        assert_eq!(w105["sr_unstable"], 0, "{name}: {w105}");
        assert!(w105["max_sr"].as_f64().unwrap() < 1.0);
        let w115 = kind_stats(at(1.15), "lti-worst");
        assert!(w115["sr_unstable"].as_u64().unwrap() > 0, "{name}: the ascent found no destabilising gain: {w115}");
        let c = case["conservatism"].as_f64().unwrap();
        assert!((c - 1.15).abs() < 1e-9, "{name}: first instability at {c} ρ₁");
    }
    // Thesis §4.4.1 prints μ = 18.3554, ρ₁ = 0.2334 (from 4-decimal data and an LMI solved in
    // other coordinates); the certified optimum here is μ ≈ 18.323, ρ₁ ≈ 0.2336.
    let hirm = v["cases"][1]["rho1"].as_f64().unwrap();
    assert!((hirm - 0.2334).abs() < 1e-3, "{hirm}");
}

fn run_to(file: &Path, extra: &[&str]) -> Vec<u8> {
    let mut args = vec![
        "sweep",
        "examples/dc_motor.toml",
        "--rho",
        "0.5,1.5",
        "--relative",
        "--samples",
        "10",
        "--horizon",
        "3000",
        "--quiet",
        "--out",
        file.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    if !extra.contains(&"--chunk-size") {
        args.extend_from_slice(&["--chunk-size", "3"]);
    }
    let (code, _, err) = odsmc(&args);
    assert_eq!(code, 0, "{err}");
    std::fs::read(file).unwrap()
}

#[test]
fn shards_merge_to_exactly_one_run() {
    let full = run_to(&tmp("full.json"), &["--threads", "2"]);
    let full1 = run_to(&tmp("full1.json"), &["--threads", "1"]);
    assert_eq!(full, full1, "the result depends on the thread count");
    let shards: Vec<PathBuf> = (0..3).map(|i| tmp(&format!("shard{i}.json"))).collect();
    for (i, p) in shards.iter().enumerate() {
        let s = format!("{i}/3");
        let bytes = run_to(p, &["--shard", &s, "--threads", "1"]);
        let v: Value = serde_json::from_slice(&bytes).unwrap();
        assert!(v["summary"].is_null() && v["shard"]["count"] == 3);
    }
    let merged = tmp("merged.json");
    let (code, _, err) = odsmc(&[
        "sweep",
        "merge",
        shards[2].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&merged).unwrap(), full, "merge differs from one run");
    // A missing shard is an error naming it.
    let (code, _, err) = odsmc(&["sweep", "merge", shards[0].to_str().unwrap(), shards[2].to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("chunks are missing") && err.contains("(shards 1/3)"), "{err}");
    // A shard of another sweep (other seed) is refused.
    let other = tmp("other.json");
    run_to(&other, &["--shard", "1/3", "--seed", "5"]);
    let (code, _, err) =
        odsmc(&["sweep", "merge", shards[0].to_str().unwrap(), other.to_str().unwrap(), shards[2].to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("comes from another sweep"), "{err}");
}

#[test]
fn a_small_sweep_is_deterministic_for_a_seed() {
    let a = run_to(&tmp("det_a.json"), &[]);
    let b = run_to(&tmp("det_b.json"), &[]);
    assert_eq!(a, b);
    let c = run_to(&tmp("det_c.json"), &["--seed", "1"]);
    let (va, vc): (Value, Value) = (serde_json::from_slice(&a).unwrap(), serde_json::from_slice(&c).unwrap());
    assert_ne!(va["chunks"], vc["chunks"], "the seed does not reach the samples");
    // Per-sample seeds: the chunk size changes the layout, not the statistics.
    let d = run_to(&tmp("det_d.json"), &["--chunk-size", "4"]);
    let vd: Value = serde_json::from_slice(&d).unwrap();
    assert_eq!(va["summary"], vd["summary"]);
}

#[test]
fn plant_family_parameter_sweep() {
    let (code, out, err) = odsmc(&[
        "sweep",
        "benchmarks/sweep/pvtol_eps.toml",
        "--param",
        "eps=0.5,0.9",
        "--rho",
        "0,0.0005",
        "--kinds",
        "random,lti-worst",
        "--samples",
        "5",
        "--json",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let names: Vec<&str> = v["cases"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["pvtol[eps=0.5]", "pvtol[eps=0.9]"]);
    for (ci, case) in v["summary"]["cases"].as_array().unwrap().iter().enumerate() {
        let sg = v["cases"][ci]["small_gain_radius"].as_f64().unwrap();
        for row in case["rows"].as_array().unwrap() {
            // Small-gain theorem: below 1/‖T‖∞ no cone-bounded ξ destabilises, whatever ρ₁ is.
            if row["rho"].as_f64().unwrap() < sg {
                for k in ["random", "lti-worst"] {
                    let s = kind_stats(row, k);
                    assert_eq!(s["stable"], s["n"], "{}: ρ = {} {k}: {s}", names[ci], row["rho"]);
                }
            }
        }
    }
    // Different ε, different loops.
    assert_ne!(v["cases"][0]["small_gain_radius"], v["cases"][1]["small_gain_radius"]);
}

#[test]
fn errors_exit_2_with_a_message() {
    let cases: [(&[&str], &str); 6] = [
        (&["sweep", "examples/dc_motor.toml", "--param", "eps=1"], "needs a plant-family spec"),
        (&["sweep", "benchmarks/sweep/pvtol_eps.toml", "--param", "epsilon=1"], "no parameter `epsilon`"),
        (&["sweep", "examples/dc_motor.toml", "--shard", "3/3", "--out", "x.json"], "0 ≤ i < N"),
        (&["sweep", "examples/dc_motor.toml", "--shard", "0/3"], "--shard needs --out"),
        (&["sweep", "examples/dc_motor.toml", "--kinds", "gaussian"], "unknown class \"gaussian\""),
        (&["sweep", "examples/dc_motor.toml", "--rho-range", "0:1"], "a:b:n"),
    ];
    for (args, msg) in cases {
        let (code, _, err) = odsmc(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: {err}");
    }
}
