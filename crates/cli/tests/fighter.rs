//! The Ch. 7 case study on the F-16 (the public stand-in for the HIRM): `run_fighter` writes the
//! plots and the metrics table, and the measured facts it reports hold.

use odsmc_cli::fly::case_study::{STAND_IN, run_fighter};

#[test]
fn case_study_writes_plots_and_a_metrics_table_and_reports_what_it_measured() {
    let dir = std::env::temp_dir().join(format!("odsmc-fighter-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let rep = run_fighter(&dir).unwrap();
    // Files: six PNG figures (valid PNG signature), the Markdown table and the JSON.
    for name in ["N1", "N2", "N1b", "N2b", "N3", "N4"] {
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        assert!(png.len() > 10_000, "{name}.png is suspiciously small");
    }
    let md = std::fs::read_to_string(dir.join("metrics.md")).unwrap();
    assert_eq!(md, rep.markdown);
    assert!(md.contains(STAND_IN), "every report says the F-16 stands in for the HIRM");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["runs"].as_array().unwrap().len(), 12);
    // One table row per run: 6 manoeuvres × {raw, prefiltered}.
    let r = &rep.results;
    assert_eq!(r.runs.len(), 12);
    assert_eq!(md.matches("| N").count(), 12, "{md}");

    // Loop stability on the linearised full model with actuator: the chosen poles are stable at
    // both conditions; §7.3's poles are not at M0.8 (the reason for the choice, crate::fly).
    for l in &r.stability {
        let chosen = l.poles.starts_with("chosen");
        let unstable = !chosen && l.condition == "M0.8";
        assert_eq!(l.spectral_radius >= 1.0, unstable, "{l:?}");
    }
    // On the nonlinear model the §7.3 poles at M0.8 end in a sustained tailplane oscillation
    // (the linear instability bounded by the actuator's rate limit): over the last 3 s of N2 the
    // tailplane still swings by more than 10° peak to peak, against under 1° with the chosen poles.
    let n2 = r.runs.iter().find(|x| x.manoeuvre.name == "N2" && x.shaping != "raw").unwrap();
    assert!(r.thesis_poles_n2.residual_elevator_p2p_deg > 10.0, "{}", r.thesis_poles_n2.residual_elevator_p2p_deg);
    assert!(n2.residual_elevator_p2p_deg < 1.0, "{}", n2.residual_elevator_p2p_deg);

    // What metrics.md claims about D1/D2: every run is acceptable (excursions only with the raw
    // command, each recovered within 2 s); every prefiltered run stays strictly inside.
    for run in &r.runs {
        assert!(run.envelope.acceptable(), "{} {} {}", run.manoeuvre.name, run.shaping, run.envelope.d1.summary());
        assert!(run.exit.is_none());
        if run.shaping != "raw" {
            assert_eq!(run.envelope.d1.status, odsmc_cli::fly::limits::LimitStatus::Inside);
            assert_eq!(run.envelope.d2.status, odsmc_cli::fly::limits::LimitStatus::Inside);
            // Integral action: every prefiltered segment ends within 0.1° of its target.
            for s in &run.segments {
                assert!(s.final_error_deg.abs() < 0.1, "{} {:?}", run.manoeuvre.name, s);
            }
        }
    }
    // The prefilter's effect (measured, N1 at M0.3): it cuts the overshoot and the tailplane
    // excursion at least in half.
    let get = |name: &str, raw: bool| {
        r.runs.iter().find(|x| x.manoeuvre.name == name && (x.shaping == "raw") == raw).unwrap()
    };
    let (raw, lag) = (get("N1", true), get("N1", false));
    assert!(lag.segments[0].overshoot_deg < 0.5 * raw.segments[0].overshoot_deg);
    assert!(lag.max_elevator_dev_deg < 0.5 * raw.max_elevator_dev_deg);
    let _ = std::fs::remove_dir_all(&dir);
}
