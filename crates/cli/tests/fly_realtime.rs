//! The piloted real-time loop on a short loopback run: a client on 127.0.0.1 plays the cockpit
//! (posts the stick, polls the state), the loop runs at τ = 0.025 s, and the timing figures
//! (mean and max step time, deadline misses) are reported and consistent. The recording of the
//! real-time flight replays exactly. (F-16 model: the public stand-in for the HIRM.)

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use odsmc_cli::fly::design::setup_flight;
use odsmc_cli::fly::realtime::{RealtimeOptions, StopReason, fly_realtime};
use odsmc_cli::fly::record::{parse_recording, replay_recording};
use odsmc_cli::fly::server::http_request;
use odsmc_cli::fly::spec::FlightSpec;

fn spec() -> FlightSpec {
    FlightSpec::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fighter.toml")).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("odsmc-fly-rt-{}-{name}", std::process::id()))
}

fn json(addr: SocketAddr, method: &str, path: &str, body: &str) -> Option<serde_json::Value> {
    let (status, body) = http_request(addr, method, path, body.as_bytes()).ok()?;
    assert_eq!(status, 200, "{method} {path}: {}", String::from_utf8_lossy(&body));
    serde_json::from_slice(&body).ok()
}

#[test]
fn loopback_flight_timing_recording_and_exact_replay() {
    let (setup, _) = setup_flight(&spec()).unwrap();
    let record = tmp("flight.csv");
    let (tx, rx) = mpsc::channel();
    let mut opts = RealtimeOptions::new(record.clone());
    opts.duration_s = Some(2.0);
    opts.linger = Duration::from_secs(1);
    opts.on_ready = Some(Box::new(move |a| tx.send(a).unwrap()));
    // The cockpit stand-in: stick to 0.5 at once, then poll the state every 20 ms.
    let client = std::thread::spawn(move || {
        let addr: SocketAddr = rx.recv().unwrap();
        let info = json(addr, "GET", "/api/info", "").unwrap();
        assert!(info["model"].as_str().unwrap().contains("stand-in for the thesis's HIRM"));
        let ack = json(addr, "POST", "/api/input", r#"{"stick": 0.5, "noise_on": false}"#).unwrap();
        assert_eq!(ack["stick"], 0.5);
        let (mut ks, mut next, mut polls) = (Vec::new(), 0u64, 0);
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(6) {
            let Some(s) = json(addr, "GET", &format!("/api/state?since={next}"), "") else { break };
            polls += 1;
            for row in s["samples"].as_array().unwrap() {
                ks.push(row[0].as_u64().unwrap());
            }
            next = s["next"].as_u64().unwrap();
            if s["status"] == "finished" {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        (ks, polls)
    });
    let summary = fly_realtime(&setup, opts).unwrap();
    let (ks, polls) = client.join().unwrap();
    let t = summary.timing;
    println!(
        "real-time loopback run: {} steps of τ = {} s, step time mean {:.1} µs / max {:.1} µs, {} deadline misses, \
         {} resyncs, wall {:.3} s for {:.3} s simulated, {polls} state polls",
        t.steps,
        t.sample_time_s,
        t.mean_step_us,
        t.max_step_us,
        t.deadline_misses,
        t.resyncs,
        t.wall_time_s,
        t.sim_time_s
    );
    assert_eq!(summary.stopped, StopReason::Duration);
    // Samples k = 0 … 80 for 2 s at τ = 0.025 s.
    assert_eq!(t.steps, 81);
    assert!(t.mean_step_us > 0.0 && t.mean_step_us <= t.max_step_us);
    assert!(t.deadline_misses <= t.steps);
    // Paced by the wall clock: step 80 is not started before 80 τ = 2 s; a loaded machine may
    // be late, so only a generous upper bound (a timing *goal* belongs in a benchmark).
    assert!(t.wall_time_s >= 2.0 - 1e-3 && t.wall_time_s < 2.0 + 2.0, "{}", t.wall_time_s);
    // The client saw every sample exactly once, in order.
    assert_eq!(ks, (0..81).collect::<Vec<u64>>());
    // The recording: every sample with its timing, the pilot's stick from the client.
    let text = std::fs::read_to_string(&record).unwrap();
    let rec = parse_recording(&text, "flight.csv").unwrap();
    assert_eq!(rec.rows.len(), 81);
    assert!(!rec.truncated && rec.rows.iter().all(|(_, timing)| timing.is_some()));
    let late = rec.rows.iter().filter(|(_, timing)| timing.unwrap().late).count() as u64;
    assert_eq!(late, t.deadline_misses);
    assert!(rec.rows.iter().filter(|(v, _)| v[2] == 0.5).count() > 60, "the stick input reached the loop");
    // A real-time flight replays exactly offline.
    let r = replay_recording(&setup, &rec);
    assert_eq!(r.max_deviation(), 0.0, "{:?}", r.deviations);
    let _ = std::fs::remove_file(&record);
}

#[test]
fn the_cockpit_stop_button_ends_the_flight() {
    let (setup, _) = setup_flight(&spec()).unwrap();
    let record = tmp("stopped.csv");
    let (tx, rx) = mpsc::channel();
    let mut opts = RealtimeOptions::new(record.clone());
    opts.linger = Duration::from_millis(100);
    opts.on_ready = Some(Box::new(move |a| tx.send(a).unwrap()));
    let client = std::thread::spawn(move || {
        let addr: SocketAddr = rx.recv().unwrap();
        std::thread::sleep(Duration::from_millis(500));
        assert_eq!(http_request(addr, "GET", "/nowhere", b"").unwrap().0, 404);
        assert_eq!(http_request(addr, "POST", "/api/input", b"not json").unwrap().0, 400);
        json(addr, "POST", "/api/stop", "{}").unwrap();
    });
    let summary = fly_realtime(&setup, opts).unwrap();
    client.join().unwrap();
    assert_eq!(summary.stopped, StopReason::Cockpit);
    // About 0.5 s / 0.025 s = 20 samples; the bounds allow for a slow start of the client.
    assert!((10..200).contains(&summary.timing.steps), "{}", summary.timing.steps);
    let rec = parse_recording(&std::fs::read_to_string(&record).unwrap(), "stopped.csv").unwrap();
    assert_eq!(rec.rows.len() as u64, summary.timing.steps);
    let _ = std::fs::remove_file(&record);
}
