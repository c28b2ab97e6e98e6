//! Recordings and replay: a flight re-simulated from its recorded pilot input reproduces the
//! recording exactly; an edited recording is detected; the shipped R1–R3 pilot scripts fly
//! through `odsmc replay`. (F-16 model: the public stand-in for the HIRM.)

use std::path::{Path, PathBuf};
use std::process::Command;

use odsmc_cli::fly::design::setup_flight;
use odsmc_cli::fly::record::{PilotScript, parse_recording, replay_recording, run_script, write_recording};
use odsmc_cli::fly::spec::FlightSpec;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("odsmc-fly-replay-{}-{name}", std::process::id()))
}

fn odsmc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_odsmc")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn a_recorded_flight_replays_exactly_and_an_edited_one_does_not() {
    let spec = FlightSpec::load(&repo("examples/fighter.toml")).unwrap();
    let (setup, _) = setup_flight(&spec).unwrap();
    // R2 with the command noise on: the replay must regenerate the seeded noise too.
    let script = PilotScript::load(&repo("examples/fighter_r2.csv")).unwrap();
    let flown = run_script(&setup, &script);
    assert!(flown.exit.is_none());
    assert!(flown.samples.iter().any(|s| s.noise_deg != 0.0));
    let path = tmp("r2.csv");
    write_recording(&path, &spec, &flown.samples).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let rec = parse_recording(&text, "r2.csv").unwrap();
    assert_eq!(rec.rows.len(), flown.samples.len());
    // Bit-for-bit: the shortest round-trip decimal form of every value reads back exactly, and
    // the re-simulation performs the same arithmetic.
    let r = replay_recording(&setup, &rec);
    assert_eq!(r.max_deviation(), 0.0, "{:?}", r.deviations);
    assert_eq!(r.samples, flown.samples);

    // Edit one θ value by +0.5°: the replay shows exactly that column and that amount.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let row = lines.iter().position(|l| l.starts_with("400,")).unwrap();
    let mut f: Vec<String> = lines[row].split(',').map(String::from).collect();
    let col = odsmc_cli::fly::record::COLUMNS.iter().position(|c| *c == "theta_deg").unwrap();
    let v: f64 = f[col].parse().unwrap();
    f[col] = format!("{}", v + 0.5);
    lines[row] = f.join(",");
    let edited = tmp("r2-edited.csv");
    std::fs::write(&edited, lines.join("\n") + "\n").unwrap();
    let r = replay_recording(&setup, &parse_recording(&std::fs::read_to_string(&edited).unwrap(), "e").unwrap());
    for d in &r.deviations {
        if d.column == "theta_deg" {
            // |(v + 0.5) − v| rounds to 0.5 within one ulp of v (θ ≈ 40° here).
            assert!((d.max_abs - 0.5).abs() < 1e-13, "{d:?}");
        } else {
            assert_eq!(d.max_abs, 0.0, "{d:?}");
        }
    }
    // The command line: exit 0 for the exact recording, 1 for the edited one.
    let (code, out, _) = odsmc(&["replay", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{out}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["max_deviation"], 0.0);
    assert!(j["model"].as_str().unwrap().contains("stand-in"));
    let (code, _, err) = odsmc(&["replay", edited.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("deviates from the recording by up to 5e-1"), "{err}");
    for p in [path, edited] {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn the_shipped_r1_to_r3_scripts_fly_and_r2_recovers_like_the_thesis() {
    // Table 7.5.1 R1–R3 as scripted pilot input (examples/fighter_r*.csv). R2 (+30° then −10°,
    // noise on) leaves D1 and D2 briefly and recovers within 2 s — what §7.5.2 reports for the
    // HIRM ("exceeds the 10° maximum ... recovers ... within 2 seconds"); R1 and R3 stay inside.
    for (name, inside) in [("r1", true), ("r2", false), ("r3", true)] {
        let script = repo(&format!("examples/fighter_{name}.csv"));
        let out_csv = tmp(&format!("{name}-out.csv"));
        let (code, out, err) =
            odsmc(&["replay", script.to_str().unwrap(), "--csv", out_csv.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{name}: {err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(j["kind"], "script");
        assert!(j["exit"].is_null(), "{name}: {}", j["exit"]);
        assert_eq!(j["envelope"]["acceptable"], true, "{name}: {}", j["envelope"]);
        let d1 = j["envelope"]["d1"].as_str().unwrap();
        let d2 = j["envelope"]["d2"].as_str().unwrap();
        if inside {
            assert_eq!((d1, d2), ("inside", "inside"), "{name}");
        } else {
            assert!(d1.starts_with("recovered") && d2.starts_with("recovered"), "{name}: {d1}; {d2}");
        }
        // θ follows the demand: within 1.5° of the largest demand.
        let demand = j["demand_range_deg"][1].as_f64().unwrap();
        let theta = j["theta_dev_range_deg"][1].as_f64().unwrap();
        assert!(theta > demand - 1.5, "{name}: θ {theta} demand {demand}");
        // The written flight is a recording that replays exactly.
        let (code, out, err) = odsmc(&["replay", out_csv.to_str().unwrap()]);
        assert_eq!(code, 0, "{name}: {err}");
        assert!(out.contains("max deviation    0e0"), "{out}");
        let _ = std::fs::remove_file(out_csv);
    }
    // A script without a spec line and without --spec is refused with a fix.
    let bare = tmp("bare.csv");
    std::fs::write(&bare, "t,stick\n0,0\n1,0.2\n").unwrap();
    let (code, _, err) = odsmc(&["replay", bare.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("--spec"), "{err}");
    let spec = repo("examples/fighter.toml");
    let (code, out, err) = odsmc(&["replay", bare.to_str().unwrap(), "--spec", spec.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("samples          41"), "{out}");
    let _ = std::fs::remove_file(bare);
}
