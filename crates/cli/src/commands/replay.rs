//! `odsmc replay FILE [--csv OUT]`: re-simulates a flight recorded by `odsmc fly` from its
//! recorded pilot input (stick and noise switch) and the spec embedded in the recording, and
//! reports the largest deviation of every simulated column from the recording (0 when the
//! replay is exact, as it is with the same binary). `FILE` may also be a pilot script (CSV
//! `t,stick[,noise_on]`, e.g. `examples/fighter_r1.csv`), flown offline with the spec named by
//! its `# spec:` line or by `--spec`. `--csv OUT` writes the re-simulated flight as a recording.
//!
//! The aircraft is the F-16 longitudinal model — the public stand-in for the thesis's HIRM.
//!
//! Exit codes: 0 replayed exactly (or script flown), 1 the replay deviates from the recording,
//! 2 unreadable or malformed input.

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;

use crate::exit::NoController;
use crate::fly::closed_loop::Sample;
use crate::fly::design::setup_flight;
use crate::fly::limits::EnvelopeReport;
use crate::fly::record::{MAGIC, PilotScript, parse_recording, replay_recording, run_script, write_recording};
use crate::fly::spec::FlightSpec;

/// Arguments of `odsmc replay`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// A recording of `odsmc fly`, or a pilot script.
    pub file: PathBuf,
    /// Write the re-simulated flight to this CSV (recording format).
    #[arg(long, value_name = "OUT")]
    pub csv: Option<PathBuf>,
    /// The flight spec for a pilot script without a `# spec:` line (ignored for recordings,
    /// which carry their spec).
    #[arg(long, value_name = "SPEC")]
    pub spec: Option<PathBuf>,
    /// Print the result as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

fn envelope_json(e: &EnvelopeReport) -> serde_json::Value {
    json!({ "d1": e.d1.summary(), "d2": e.d2.summary(), "acceptable": e.acceptable(), "saturated_s": e.saturated_s,
            "alpha_range_deg": [e.d1.lowest_deg, e.d1.highest_deg],
            "tailplane_range_deg": [e.d2.lowest_deg, e.d2.highest_deg] })
}

fn envelope_of(setup: &crate::fly::closed_loop::FlightSetup, samples: &[Sample]) -> EnvelopeReport {
    let mut m = crate::fly::limits::EnvelopeMonitor::new(setup.envelope, setup.ts());
    for s in samples {
        m.update(s.t, s.alpha_deg, s.elevator_deg);
    }
    m.report()
}

/// Replays a recording or flies a script.
///
/// # Errors
/// [`NoController`] (exit code 1) when the replay deviates from the recording; other errors
/// (exit code 2) for unreadable or malformed files.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let path = args.file.display().to_string();
    let text = std::fs::read_to_string(&args.file).map_err(|e| anyhow::anyhow!("cannot read {path}: {e}"))?;
    if text.starts_with(MAGIC) {
        let rec = parse_recording(&text, &path)?;
        let (setup, _) = setup_flight(&rec.spec)?;
        let r = replay_recording(&setup, &rec);
        if let Some(out) = &args.csv {
            write_recording(out, &rec.spec, &r.samples)?;
        }
        let max = r.max_deviation();
        let envelope = envelope_of(&setup, &r.samples);
        if args.json {
            let dev: serde_json::Map<String, serde_json::Value> =
                r.deviations.iter().map(|d| (d.column.to_string(), json!(d.max_abs))).collect();
            println!(
                "{}",
                serde_json::to_string_pretty(&json!({
                    "file": path, "kind": "recording", "samples": r.samples.len(), "truncated_last_line": rec.truncated,
                    "max_deviation": max, "deviation": dev, "envelope": envelope_json(&envelope),
                    "model": "F-16 longitudinal (Stevens & Lewis), the public stand-in for the thesis's HIRM",
                }))?
            );
        } else {
            println!("replay of {path} (F-16 longitudinal model, the public stand-in for the thesis's HIRM)");
            println!(
                "  samples          {}{}",
                r.samples.len(),
                if rec.truncated { " (incomplete last line skipped)" } else { "" }
            );
            println!("  max deviation    {max:e} (largest over every simulated column)");
            for d in r.deviations.iter().filter(|d| d.max_abs > 0.0) {
                println!("    {:<18} {:e}", d.column, d.max_abs);
            }
            println!("  D1 (alpha)       {}", envelope.d1.summary());
            println!("  D2 (tailplane)   {}", envelope.d2.summary());
        }
        if max > 0.0 {
            return Err(anyhow::Error::new(NoController(format!(
                "the replay deviates from the recording by up to {max:e} (was it recorded by another version of odsmc, or edited?)"
            ))));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let script = PilotScript::parse(&text, &path, args.file.parent())?;
    let spec_path = args.spec.clone().or_else(|| script.spec_path.clone()).ok_or_else(|| {
        anyhow::anyhow!("{path} is a pilot script without a `# spec:` line: give the flight spec with --spec SPEC")
    })?;
    let spec = FlightSpec::load(&spec_path)?;
    let (setup, _) = setup_flight(&spec)?;
    let r = run_script(&setup, &script);
    if let Some(out) = &args.csv {
        write_recording(out, &spec, &r.samples)?;
    }
    let envelope = envelope_of(&setup, &r.samples);
    let peak = |f: &dyn Fn(&Sample) -> f64| r.samples.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    let trough = |f: &dyn Fn(&Sample) -> f64| r.samples.iter().map(f).fold(f64::INFINITY, f64::min);
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "file": path, "kind": "script", "spec": spec_path.display().to_string(), "samples": r.samples.len(),
                "exit": r.exit, "envelope": envelope_json(&envelope),
                "theta_dev_range_deg": [trough(&|s| s.theta_dev_deg), peak(&|s| s.theta_dev_deg)],
                "demand_range_deg": [trough(&|s| s.demand_deg), peak(&|s| s.demand_deg)],
                "model": "F-16 longitudinal (Stevens & Lewis), the public stand-in for the thesis's HIRM",
            }))?
        );
    } else {
        println!(
            "pilot script {path} flown offline with {} (F-16, the public stand-in for the thesis's HIRM)",
            spec_path.display()
        );
        println!("  samples          {}", r.samples.len());
        println!("  demand           {:.2}° … {:.2}°", trough(&|s| s.demand_deg), peak(&|s| s.demand_deg));
        println!("  θ − θ_trim       {:.2}° … {:.2}°", trough(&|s| s.theta_dev_deg), peak(&|s| s.theta_dev_deg));
        println!("  D1 (alpha)       {}", envelope.d1.summary());
        println!("  D2 (tailplane)   {}", envelope.d2.summary());
        if let Some(e) = &r.exit {
            println!("  stopped early    {e}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
