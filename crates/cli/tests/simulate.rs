//! `odsmc simulate` end to end: the CSV column contract of issue 5 (checked against an
//! independent re-simulation from the CSV's own columns), the coordinates of V and s for every
//! design method, the file rules, and one clear, exit-code-2 message per malformed scenario.

use odsmc_cli::commands::simulate::{design_quantities, design_spec, run_spec_scenario, scenarios};
use odsmc_cli::spec;
use odsmc_sim::StateLayout;
use std::path::{Path, PathBuf};
use std::process::Command;

fn odsmc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_odsmc"))
}

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odsmc-simulate-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// (header, rows) of a CSV file.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect()).collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// The contract snippet of issue 5 item 4 on the §5.5.2 DC motor (3 states).
const MOTOR: &str = r#"
[plant]
sample_time = 0.03
G = [[1.0, 0.0646, 0.0065], [0.0, 0.6282, 0.0791], [0.0, -0.3591, -0.043]]
H = [[0.0405], [1.106], [1.5651]]
C = [[1.0, 0.0, 0.0]]

[design]
method = "static-integral"
K = [[-1.2]]
"#;

const CONTRACT: &str = r#"
[[scenario]]
name = "step"
duration = 5.0                                  # seconds
initial_state = [0.0, 0.0, 0.0]                 # plant state, physical coordinates (default zeros)
reference = { steps = [[0.5, [1.0]]] }          # (time, value) pairs, piecewise constant, r = 0 before
disturbance = { sine = { amplitude = 0.05, omega = 5.0 } }   # matched ξ(k) = a·sin(ω·kτ)
"#;

#[test]
fn csv_contract_and_an_independent_resimulation_from_its_columns() {
    let dir = tmp_dir("contract");
    let spec =
        write(&dir, "motor.toml", &format!("{MOTOR}{}", CONTRACT.replace("[0.0, 0.0, 0.0]", "[0.1, -0.2, 0.05]")));
    let out_csv = dir.join("run.csv");
    let out = odsmc().arg("simulate").arg(&spec).arg("--csv").arg(&out_csv).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (h, rows) = csv(&out_csv);
    // The column order of issue 5: t, r_*, y_*, u_*, x_*, s_*, V, dV, then xc_*, xi_*.
    assert_eq!(h.join(","), "t,r_1,y_1,u_1,x_1,x_2,x_3,s_1,V,dV,xc_1,xi_1");
    // One row per sample k = 0 … ⌊5/0.03⌋ = 166, t = kτ.
    assert_eq!(rows.len(), 167);
    let (g, hh, ts) =
        ([[1.0, 0.0646, 0.0065], [0.0, 0.6282, 0.0791], [0.0, -0.3591, -0.043]], [0.0405, 1.106, 1.5651], 0.03);
    let (it, ir, iy, iu, ix, ixi, ixc) = (
        col(&h, "t"),
        col(&h, "r_1"),
        col(&h, "y_1"),
        col(&h, "u_1"),
        col(&h, "x_1"),
        col(&h, "xi_1"),
        col(&h, "xc_1"),
    );
    assert_eq!(&rows[0][ix..ix + 3], &[0.1, -0.2, 0.05]);
    // Tolerance: the CSV prints each f64 in its shortest round-trip form, so the recursion holds to
    // rounding of a few operations on O(1) numbers.
    let tol = 1e-12;
    for (k, row) in rows.iter().enumerate() {
        assert!((row[it] - k as f64 * ts).abs() < 1e-12, "t at k = {k}");
        // A step applies for kτ ≥ its time (0.5 s ↔ k = 17 since 16·0.03 = 0.48 < 0.5 ≤ 0.51).
        assert_eq!(row[ir], if k >= 17 { 1.0 } else { 0.0 }, "r at k = {k}");
        assert!((row[iy] - row[ix]).abs() < tol, "y = C x at k = {k}");
        assert!((row[ixi] - 0.05 * (5.0 * k as f64 * ts).sin()).abs() < tol, "ξ at k = {k}");
        if k + 1 < rows.len() {
            // x(k+1) = G x(k) + H (u(k) + ξ(k)): u(k) is applied from sample k.
            let nx = &rows[k + 1][ix..ix + 3];
            for i in 0..3 {
                let want = (0..3).map(|j| g[i][j] * row[ix + j]).sum::<f64>() + hh[i] * (row[iu] + row[ixi]);
                assert!((nx[i] - want).abs() < tol, "x_{} at k = {}", i + 1, k + 1);
            }
            // Integrator x_r(k+1) = x_r + τ (r − y) (5.2.4).
            let want = row[ixc] + ts * (row[ir] - row[iy]);
            assert!((rows[k + 1][ixc] - want).abs() < tol, "x_r at k = {}", k + 1);
            // ΔV(k) = V(k+1) − V(k).
            assert!((row[col(&h, "dV")] - (rows[k + 1][col(&h, "V")] - row[col(&h, "V")])).abs() < 1e-12);
        }
    }
    // The printed law of §5.5.2: u = 0.7538 x_r − 0.6675 y + 0.0226 r (4 decimals).
    let k = 100;
    let u = 0.7538 * rows[k][ixc] - 0.6675 * rows[k][iy] + 0.0226 * rows[k][ir];
    assert!((rows[k][iu] - u).abs() < 1e-3 * (1.0 + u.abs()), "{} vs {u}", rows[k][iu]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("scenario \"step\"") && stdout.contains("CSV written to"), "{stdout}");
}

#[test]
fn continuous_specs_sample_exactly_like_the_discretised_model() {
    // §7.3 HIRM from its continuous A, B: the simulation runs the continuous plant under ZOH; its
    // samples must equal a hand loop on the ZOH-discretised model the controller was designed on.
    let l = spec::load(&examples().join("hirm_m03_tracking.toml")).unwrap();
    assert!(l.continuous.is_some());
    let d = design_spec(&l).unwrap();
    let q = design_quantities(&l.plant, &d).unwrap();
    let sc = scenarios(&l).unwrap().into_iter().find(|s| s.name == "L1").unwrap();
    let run = run_spec_scenario(&l, &d, &q, &sc).unwrap();
    let tr = &run.trajectory;
    let (g, h, c) = (l.plant.a(), l.plant.b(), l.plant.c());
    let ctrl = &d.controller;
    let (mut x, mut xc, mut u, mut scratch) =
        (vec![0.0; 3], vec![0.0; ctrl.order()], vec![0.0], vec![0.0; ctrl.order()]);
    let mut worst: f64 = 0.0;
    for k in 0..tr.len() {
        let y = [(0..3).map(|j| c[(0, j)] * x[j]).sum::<f64>()];
        let r = [tr.r.at(k, 0)];
        ctrl.step(&mut xc, &y, &r, &mut u, &mut scratch);
        worst = worst.max((tr.y.at(k, 0) - y[0]).abs()).max((tr.u.at(k, 0) - u[0]).abs());
        x = (0..3).map(|i| (0..3).map(|j| g[(i, j)] * x[j]).sum::<f64>() + h[(i, 0)] * u[0]).collect();
    }
    // Both propagate with the same ZOH matrices (e^{Aτ}); differences are rounding in 800 steps of
    // a loop with gains ~100: allow 1e-9 on signals of size ~1.
    assert!(worst < 1e-9, "{worst}");
    // The reference of L1: +5° from 2 s, −5° from 10 s (explicit reading, units = "deg").
    assert!((tr.r.at(tr.index_at(5.0), 0) - 5f64.to_radians()).abs() < 1e-15);
    assert!((tr.r.at(tr.index_at(15.0), 0) + 5f64.to_radians()).abs() < 1e-15);
}

/// Every method's V decreases along its nominal loop, and a wrong coordinate map is caught.
#[test]
fn lyapunov_function_decreases_for_every_method_in_col_xc_xp() {
    for (file, x0) in [
        ("sharav_schapiro_static.toml", vec![1.0, -0.5]),
        ("sharav_schapiro_integral.toml", vec![1.0, -0.5]),
        ("dc_motor.toml", vec![0.3, 0.0, 0.1]),
        ("hirm_m08_dynamic.toml", vec![0.0, 0.0, 0.1]),
        ("hirm_m03_tracking.toml", vec![0.05, 0.0, 0.1]),
    ] {
        let l = spec::load(&examples().join(file)).unwrap();
        let d = design_spec(&l).unwrap();
        let q = design_quantities(&l.plant, &d).unwrap();
        let (p, layout) = q.lyapunov.clone().unwrap_or_else(|| panic!("{file}: no P"));
        let expected = if d.controller.order() == 0 { StateLayout::Plant } else { StateLayout::ControllerPlant };
        assert_eq!(layout, expected, "{file}");
        let sc: odsmc_sim::scenario::Scenario =
            toml::from_str(&format!("name = \"x0\"\nduration = 5.0\ninitial_state = {x0:?}\n")).unwrap();
        let run = run_spec_scenario(&l, &d, &q, &sc).unwrap();
        let tr = &run.trajectory;
        // Nominal loop: ΔV = −zᵀQz ≤ 0 (3.2.6). Rounding of V ~ ‖P‖‖z‖²: allow 1e-10 relative.
        let vmax = tr.v.iter().fold(0.0_f64, |m, v| m.max(*v));
        assert!(tr.v[0] > 0.0, "{file}");
        for k in 0..tr.len() - 1 {
            assert!(tr.dv[k] <= 1e-10 * vmax, "{file}: ΔV({k}) = {} (V = {})", tr.dv[k], tr.v[k]);
        }
        // s = HᵀP z of the min-max surface: after the deadbeat reaching step(s) s(k) → 0 nominally.
        let s_end = tr.s.row(tr.len() - 1).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let s0 = tr.s.row(0).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(s_end <= 1e-6 * s0.max(1e-300) + 1e-12, "{file}: s(end) = {s_end}, s(0) = {s0}");
        // The failing twin: the same P read in the other order col(x_p, x_c) is not a Lyapunov
        // function of the loop (for designs with a controller state).
        if d.controller.order() > 0 {
            let mut wrong = q.clone();
            wrong.lyapunov = Some((p, StateLayout::PlantController));
            wrong.surface = None;
            let bad = run_spec_scenario(&l, &d, &wrong, &sc).unwrap().trajectory;
            let vmax = bad.v.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(bad.dv.iter().any(|dv| *dv > 1e-6 * vmax), "{file}: the wrong layout went unnoticed");
        }
    }
}

/// `odsmc simulate SPEC --csv CSV --plot PLOT`.
fn simulate_csv_plot(spec: &Path, csv: &Path, plot: &Path) -> std::process::Output {
    odsmc().arg("simulate").arg(spec).arg("--csv").arg(csv).arg("--plot").arg(plot).output().unwrap()
}

#[test]
fn several_scenarios_write_one_file_each_and_plots_follow_the_extension() {
    let dir = tmp_dir("files");
    let spec = examples().join("sharav_schapiro_integral.toml");
    let out = simulate_csv_plot(&spec, &dir.join("ss.csv"), &dir.join("ss.svg"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let names: Vec<String> = scenarios(&spec::load(&spec).unwrap()).unwrap().into_iter().map(|s| s.name).collect();
    assert!(names.len() >= 2);
    for n in &names {
        let (h, rows) = csv(&dir.join(format!("ss-{n}.csv")));
        assert_eq!(h[0], "t");
        assert!(rows.len() > 10);
        let svg = std::fs::read_to_string(dir.join(format!("ss-{n}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{n}");
    }
    // One scenario: exactly the given file names; PNG by extension.
    let out = odsmc()
        .arg("simulate")
        .arg(&spec)
        .args(["--scenario", "sine-eta-0.01", "--json"])
        .arg("--csv")
        .arg(dir.join("one.csv"))
        .arg("--plot")
        .arg(dir.join("one.png"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let png = std::fs::read(dir.join("one.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &j["scenarios"][0];
    assert_eq!(s["name"], "sine-eta-0.01");
    assert_eq!(s["samples"], 201);
    assert!(s["law"].as_str().unwrap().contains("5.5.7"));
    // The measured maximum |Sx| of §5.5.1 with η = 0.01 (odsmc-sim's run: 0.154).
    assert!((s["max_abs_s"].as_f64().unwrap() - 0.154).abs() < 1e-3, "{s}");
    // No temporary files left behind.
    for e in std::fs::read_dir(&dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.starts_with('.'), "leftover {n}");
    }
}

#[test]
fn bad_scenarios_fail_with_exit_2_naming_the_key_and_write_nothing() {
    let dir = tmp_dir("errors");
    let good = "[[scenario]]\nname = \"s\"\nduration = 1.0\n";
    let cases: Vec<(&str, String, &str)> = vec![
        ("none", String::new(), "scenario"),
        ("unknown-key", good.replace("duration", "durations"), "durations"),
        ("wrong-type", good.replace("1.0", "\"long\""), "scenario[s]"),
        ("negative", good.replace("1.0", "-1.0"), "scenario[s].duration"),
        ("x0-length", format!("{good}initial_state = [1.0]\n"), "scenario[s].initial_state"),
        (
            "ref-width",
            format!("{good}reference = {{ steps = [[0.0, [1.0, 2.0]]] }}\n"),
            "scenario[s].reference.steps[0]",
        ),
        ("units", format!("{good}reference = {{ steps = [[0.0, 1.0]], units = \"grad\" }}\n"), "reference.units"),
        ("noise", format!("{good}noise = {{ std = 0.1, distribution = \"cauchy\" }}\n"), "noise.distribution"),
        ("integrator", format!("{good}integrator = {{ method = \"euler\" }}\n"), "integrator.method"),
        ("duplicate", format!("{good}{good}"), "duplicate scenario name"),
        ("eta-conflict", format!("{good}eta = 0.1\ncontroller = {{ eta = 0.2 }}\n"), "scenario[s].eta"),
        ("x0-nan", format!("{good}initial_state = [0.0, nan, 0.0]\n"), "scenario[s].initial_state[1]"),
        (
            "xc0-length",
            format!("{good}initial_controller_state = [0.0, 0.0]\n"),
            "scenario[s].initial_controller_state",
        ),
    ];
    for (name, scen, needle) in cases {
        let spec = write(&dir, &format!("{name}.toml"), &format!("{MOTOR}{scen}"));
        let csv_path = dir.join(format!("{name}.csv"));
        let out = odsmc().arg("simulate").arg(&spec).arg("--csv").arg(&csv_path).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("odsmc: error:"), "{name}: {err}");
        assert!(err.contains(needle), "{name}: expected `{needle}` in {err}");
        assert!(!csv_path.exists(), "{name}: a CSV was written");
    }
    // An unknown --scenario lists the available names.
    let spec = write(&dir, "ok.toml", &format!("{MOTOR}{good}"));
    let out = odsmc().arg("simulate").arg(&spec).args(["--scenario", "nope"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no scenario named `nope`") && err.contains("available: s"), "{err}");
    // η needs the design's P: without the robustness certificate the switched law is refused.
    let spec = write(&dir, "no-p.toml", &format!("{MOTOR}[robustness]\nenabled = false\n{good}eta = 0.01\n"));
    let out = odsmc().arg("simulate").arg(&spec).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("controller.eta"));
    // A plot with an unknown extension fails before anything is written.
    let out = odsmc()
        .arg("simulate")
        .arg(spec.with_file_name("ok.toml"))
        .arg("--plot")
        .arg(dir.join("p.gif"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(".png or .svg"));
    assert!(!dir.join("p.gif").exists());
}

#[test]
fn a_spec_without_a_controller_exits_1() {
    // An invariant zero at z = 1 makes integral action impossible (Lemma 5.3.1): exit 1, not 2.
    let dir = tmp_dir("nocontroller");
    let spec = write(
        &dir,
        "z1.toml",
        "[plant]\nsample_time = 0.1\nG = [[0.5, 1.0], [0.0, 0.3]]\nH = [[0.0], [1.0]]\nC = [[-1.0, 2.0]]\n\
         [design]\nmethod = \"static-integral\"\n[[scenario]]\nname = \"s\"\nduration = 1.0\n",
    );
    let out = odsmc().arg("simulate").arg(&spec).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_reference_for_a_regulator_design_is_refused() {
    // The static ODSMC is a regulator (no reference input): a reference used to be dropped silently.
    let dir = tmp_dir("regulator");
    let plant = "[plant]\nsample_time = 0.1\nG = [[0.0, 1.0], [0.24, 0.2]]\nH = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\n\
                 [design]\nmethod = \"static\"\n[[scenario]]\nname = \"s\"\nduration = 1.0\n";
    let spec = write(&dir, "reg.toml", &format!("{plant}reference = {{ steps = [[0.5, 1.0]] }}\n"));
    let csv_path = dir.join("reg.csv");
    let out = odsmc().arg("simulate").arg(&spec).arg("--csv").arg(&csv_path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("scenario[s].reference") && err.contains("no reference input"), "{err}");
    assert!(!csv_path.exists());
    // Without the reference it runs, with no r_* columns.
    let spec = write(&dir, "reg-ok.toml", plant);
    let out = odsmc().arg("simulate").arg(&spec).arg("--csv").arg(&csv_path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(csv(&csv_path).0.join(","), "t,y_1,u_1,x_1,x_2,s_1,V,dV,xi_1");
}

#[test]
fn an_unwritable_output_fails_before_any_file_is_written() {
    // Several scenarios, a good --csv folder and a missing --plot folder: no CSV may be left behind.
    let dir = tmp_dir("preflight");
    let spec = examples().join("sharav_schapiro_integral.toml");
    let out = simulate_csv_plot(&spec, &dir.join("ss.csv"), &dir.join("missing").join("ss.png"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("does not exist") && err.contains("missing"), "{err}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "files were written");
    // A folder as the target is refused as well.
    std::fs::create_dir(dir.join("taken.csv")).unwrap();
    let out = odsmc()
        .arg("simulate")
        .arg(&spec)
        .args(["--scenario", "step", "--csv"])
        .arg(dir.join("taken.csv"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("it is a folder"));
}
