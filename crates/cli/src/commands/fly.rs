//! `odsmc fly SPEC`: the piloted real-time simulator of the flight case study (thesis §7.5, on
//! the F-16 longitudinal model — the public stand-in for the HIRM).
//!
//! Designs the pitch ODSMC of the spec, trims the aircraft, serves the cockpit page on
//! `http://127.0.0.1:PORT/`, opens it in the default browser (unless `--no-browser`) and flies
//! in real time at the controller's sample time until the duration is reached, the script ends,
//! the cockpit's stop button is pressed or Enter is pressed on the terminal. Every flight is
//! recorded to CSV (`--record`, default `flight-<unix time>.csv`); `odsmc replay` re-simulates
//! it. The cockpit's address is printed on stderr as `odsmc fly: cockpit at URL`; the summary
//! (timing, deadline misses, D1/D2) goes to stdout, as JSON with `--json`.
//!
//! Exit codes: 0 the flight ran (whatever the pilot did), 2 bad spec, port in use or I/O error.

use std::io::BufRead as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::time::Duration;

use crate::fly::design::setup_flight;
use crate::fly::realtime::{FlightSummary, RealtimeOptions, StopReason, fly_realtime};
use crate::fly::record::PilotScript;
use crate::fly::spec::FlightSpec;

/// Arguments of `odsmc fly`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The flight spec (TOML), e.g. examples/fighter.toml.
    pub spec: PathBuf,
    /// TCP port of the cockpit on 127.0.0.1 (0: any free port).
    #[arg(long, value_name = "P", default_value_t = 8765)]
    pub port: u16,
    /// Stop after S seconds of flight (default: until stopped).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// The recording (CSV); default `flight-<unix time>.csv` in the current folder.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Do not open a browser; only print the cockpit's address.
    #[arg(long)]
    pub no_browser: bool,
    /// Fly a pilot script (CSV `t,stick[,noise_on]`) instead of the cockpit's stick.
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Runs a flight.
///
/// # Errors
/// Spec, design, script, port and recording errors (exit code 2).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(d) = args.duration {
        anyhow::ensure!(d.is_finite() && d > 0.0, "--duration must be a positive number of seconds, got {d}");
    }
    let spec = FlightSpec::load(&args.spec)?;
    let script = args.script.as_deref().map(PilotScript::load).transpose()?;
    let (setup, _design) = setup_flight(&spec)?;
    let record = args.record.clone().unwrap_or_else(|| {
        let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        PathBuf::from(format!("flight-{secs}.csv"))
    });
    let mut opts = RealtimeOptions::new(record.clone());
    opts.port = args.port;
    opts.duration_s = args.duration;
    opts.script = script;
    opts.linger = Duration::from_millis(1500);
    let stop = opts.stop.clone();
    let open_browser = !args.no_browser;
    opts.on_ready = Some(Box::new(move |addr| {
        let url = format!("http://{addr}/");
        eprintln!(
            "odsmc fly: cockpit at {url} (recording {}); stop with the cockpit's button or Enter",
            record.display()
        );
        eprintln!("odsmc fly: F-16 longitudinal model — the public stand-in for the thesis's HIRM");
        if open_browser {
            // Best effort: a missing opener only means the user opens the address by hand.
            let _ = std::process::Command::new("xdg-open")
                .arg(&url)
                .stdin(std::process::Stdio::null())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn();
        }
        // Enter on the terminal stops the flight; a closed stdin (EOF) does not.
        let _ = std::thread::Builder::new().name("stdin-stop".into()).spawn(move || {
            let mut line = String::new();
            if let Ok(n) = std::io::stdin().lock().read_line(&mut line) {
                if n > 0 {
                    stop.store(true, Ordering::Relaxed);
                }
            }
        });
    }));
    let summary = fly_realtime(&setup, opts)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", text(&summary));
    }
    Ok(ExitCode::SUCCESS)
}

/// The human-readable flight summary.
pub fn text(s: &FlightSummary) -> String {
    let t = &s.timing;
    let why = match &s.stopped {
        StopReason::Duration => "duration reached".to_string(),
        StopReason::ScriptEnd => "script ended".to_string(),
        StopReason::Cockpit => "stopped from the cockpit".to_string(),
        StopReason::External => "stopped from the terminal".to_string(),
        StopReason::LeftEnvelope(r) => format!("the aircraft left the model's range: {r}"),
    };
    format!(
        "flight (F-16 longitudinal model, the public stand-in for the thesis's HIRM): {why}\n  \
         recording        {}\n  \
         steps            {} × τ = {} s ({:.2} s simulated, {:.2} s wall clock)\n  \
         step time        mean {:.1} µs, max {:.1} µs\n  \
         deadline misses  {} ({} resynchronisations)\n  \
         D1 (alpha)       {}\n  \
         D2 (tailplane)   {}\n  \
         elevator at stop {:.2} s\n",
        s.record.display(),
        t.steps,
        t.sample_time_s,
        t.sim_time_s,
        t.wall_time_s,
        t.mean_step_us,
        t.max_step_us,
        t.deadline_misses,
        t.resyncs,
        s.envelope.d1.summary(),
        s.envelope.d2.summary(),
        s.envelope.saturated_s,
    )
}
