//! Flight recordings, pilot scripts and deterministic replay.
//!
//! # Recording (CSV)
//! ```text
//! # odsmc flight recording v1 — F-16 longitudinal model (Stevens & Lewis), the public stand-in for the thesis's HIRM
//! # spec: {"name":"fighter", …}                       ← the complete flight spec as one JSON line
//! # units: angles deg, rates deg/s, V_t m/s, h m; step_us/late: real-time loop timing (not simulated)
//! k,t,stick,noise_on,demand_deg,noise_deg,command_deg,theta_deg,theta_dev_deg,alpha_deg,q_deg_s,vt_m_s,h_m,power_pct,elevator_deg,elevator_dev_deg,elevator_cmd_deg,throttle,xr,xc1,xc2,d1_ok,d2_ok,step_us,late
//! 0,0,0,0,0,…
//! ```
//! One row per controller sample; numbers are written in Rust's shortest round-trip form, so a
//! value read back is bit-for-bit the value written. The pilot input is `stick` and `noise_on`;
//! everything else follows from them and the spec, which is why [`replay_recording`] reproduces a flight
//! exactly (same binary, same arithmetic; the noise generator is seeded by the spec).
//!
//! # Pilot script (CSV)
//! ```text
//! # spec: fighter.toml            ← optional; relative to the script's folder
//! t,stick,noise_on                ← noise_on is optional (default 0)
//! 0,0,0
//! 1.0,0.27,0
//! ```
//! The stick is interpolated linearly between breakpoints (a pilot moves a stick gradually;
//! two breakpoints close together make a step) and held after the last; `noise_on` holds the
//! last breakpoint's value. A script runs until its last breakpoint time.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::FlyError;
use super::closed_loop::{FlightSetup, PilotCommand, Sample, stick_to_demand_rad};
use super::spec::FlightSpec;

/// First line of every recording.
pub const MAGIC: &str = "# odsmc flight recording v1";

/// Column names of a recording, in order.
pub const COLUMNS: [&str; 25] = [
    "k",
    "t",
    "stick",
    "noise_on",
    "demand_deg",
    "noise_deg",
    "command_deg",
    "theta_deg",
    "theta_dev_deg",
    "alpha_deg",
    "q_deg_s",
    "vt_m_s",
    "h_m",
    "power_pct",
    "elevator_deg",
    "elevator_dev_deg",
    "elevator_cmd_deg",
    "throttle",
    "xr",
    "xc1",
    "xc2",
    "d1_ok",
    "d2_ok",
    "step_us",
    "late",
];

/// Number of simulated columns (everything before `step_us`).
const SIMULATED: usize = 23;

/// Timing of one real-time step (absent for offline runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTiming {
    /// Computation time of the step (µs).
    pub step_us: f64,
    /// The step finished after its deadline.
    pub late: bool,
}

/// The header lines of a recording of `spec` (with trailing newline).
pub fn header(spec: &FlightSpec) -> String {
    let mut s = String::new();
    let _ =
        writeln!(s, "{MAGIC} — F-16 longitudinal model (Stevens & Lewis), the public stand-in for the thesis's HIRM");
    let _ = writeln!(s, "# spec: {}", serde_json::to_string(spec).unwrap_or_default());
    let _ = writeln!(
        s,
        "# units: angles deg, rates deg/s, V_t m/s, h m; step_us/late: real-time loop timing (not simulated)"
    );
    let _ = writeln!(s, "{}", COLUMNS.join(","));
    s
}

fn values(s: &Sample) -> [f64; SIMULATED] {
    [
        s.k as f64,
        s.t,
        s.stick,
        f64::from(u8::from(s.noise_on)),
        s.demand_deg,
        s.noise_deg,
        s.command_deg,
        s.theta_deg,
        s.theta_dev_deg,
        s.alpha_deg,
        s.q_deg_s,
        s.vt_m_s,
        s.h_m,
        s.power_pct,
        s.elevator_deg,
        s.elevator_dev_deg,
        s.elevator_cmd_deg,
        s.throttle,
        s.xc[0],
        s.xc[1],
        s.xc[2],
        f64::from(u8::from(s.d1_ok)),
        f64::from(u8::from(s.d2_ok)),
    ]
}

/// One CSV row (with trailing newline) for a sample and its optional timing.
pub fn row(s: &Sample, timing: Option<StepTiming>) -> String {
    let mut out = String::with_capacity(400);
    for (i, v) in values(s).iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        if i == 0 || i == 3 || i >= 21 {
            let _ = write!(out, "{}", *v as u64);
        } else {
            let _ = write!(out, "{v}");
        }
    }
    match timing {
        Some(t) => {
            let _ = writeln!(out, ",{},{}", t.step_us, u8::from(t.late));
        }
        None => out.push_str(",,\n"),
    }
    out
}

/// Writes a complete recording.
///
/// # Errors
/// [`FlyError::Io`] if the file cannot be written.
pub fn write_recording(path: &Path, spec: &FlightSpec, samples: &[Sample]) -> Result<(), FlyError> {
    let mut text = header(spec);
    for s in samples {
        text.push_str(&row(s, None));
    }
    write_file(path, text.as_bytes())
}

pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FlyError> {
    let io = |e: std::io::Error| FlyError::Io { path: path.display().to_string(), reason: e.to_string() };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut f = std::fs::File::create(path).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    Ok(())
}

/// A recording read back.
#[derive(Debug, Clone)]
pub struct Recording {
    /// The spec it was flown with.
    pub spec: FlightSpec,
    /// Every row: the 23 simulated values (in [`COLUMNS`] order) and the timing if recorded.
    pub rows: Vec<([f64; SIMULATED], Option<StepTiming>)>,
    /// `true` when the last line was incomplete and skipped (a flight killed mid-write).
    pub truncated: bool,
}

impl Recording {
    /// The pilot input of row `i`.
    pub fn pilot(&self, i: usize) -> (f64, bool) {
        let r = &self.rows[i].0;
        (r[2], r[3] != 0.0)
    }
}

fn record_err(path: &str, line: usize, reason: impl Into<String>) -> FlyError {
    FlyError::Record { path: path.into(), line, reason: reason.into() }
}

/// Parses a recording.
///
/// # Errors
/// [`FlyError::Record`] naming the line for a missing header, an unreadable spec, a wrong
/// column set or a malformed number (an incomplete *last* line is skipped and flagged instead).
pub fn parse_recording(text: &str, path: &str) -> Result<Recording, FlyError> {
    let mut lines = text.lines().enumerate().peekable();
    match lines.next() {
        Some((_, l)) if l.starts_with(MAGIC) => {}
        _ => {
            return Err(record_err(
                path,
                1,
                format!("not a flight recording (the first line must start with `{MAGIC}`)"),
            ));
        }
    }
    let mut spec = None;
    let mut columns_seen = false;
    let mut rows = Vec::new();
    let mut truncated = false;
    while let Some((i, line)) = lines.next() {
        let ln = i + 1;
        if let Some(rest) = line.strip_prefix("# spec:") {
            let s: FlightSpec = serde_json::from_str(rest.trim())
                .map_err(|e| record_err(path, ln, format!("the embedded spec is not valid: {e}")))?;
            s.validate(path)?;
            spec = Some(s);
            continue;
        }
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        if !columns_seen {
            let names: Vec<&str> = line.split(',').map(str::trim).collect();
            if names != COLUMNS {
                return Err(record_err(path, ln, format!("expected the columns {}", COLUMNS.join(","))));
            }
            columns_seen = true;
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        let last = lines.peek().is_none();
        if fields.len() != COLUMNS.len() {
            if last {
                truncated = true;
                break;
            }
            return Err(record_err(path, ln, format!("{} fields, expected {}", fields.len(), COLUMNS.len())));
        }
        let mut v = [0.0; SIMULATED];
        for (j, f) in fields.iter().take(SIMULATED).enumerate() {
            match f.trim().parse::<f64>() {
                Ok(x) => v[j] = x,
                Err(_) if last => {
                    truncated = true;
                    break;
                }
                Err(_) => {
                    return Err(record_err(path, ln, format!("`{f}` in column `{}` is not a number", COLUMNS[j])));
                }
            }
        }
        if truncated {
            break;
        }
        let timing = match (fields[SIMULATED].trim(), fields[SIMULATED + 1].trim()) {
            ("", "") => None,
            (a, b) => match (a.parse::<f64>(), b.parse::<u8>()) {
                (Ok(us), Ok(l)) => Some(StepTiming { step_us: us, late: l != 0 }),
                _ if last => {
                    truncated = true;
                    break;
                }
                _ => return Err(record_err(path, ln, "malformed step_us/late")),
            },
        };
        if v[0] != rows.len() as f64 {
            return Err(record_err(
                path,
                ln,
                format!("sample index {} out of sequence (expected {})", v[0], rows.len()),
            ));
        }
        rows.push((v, timing));
    }
    let spec = spec.ok_or_else(|| record_err(path, 0, "no `# spec:` line"))?;
    if !columns_seen {
        return Err(record_err(path, 0, "no column header"));
    }
    Ok(Recording { spec, rows, truncated })
}

/// A scripted pilot input (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct PilotScript {
    /// Breakpoint times (s), strictly increasing, the first ≥ 0.
    pub t: Vec<f64>,
    /// Stick positions at the breakpoints, in [−1, 1].
    pub stick: Vec<f64>,
    /// Noise switch at the breakpoints.
    pub noise_on: Vec<bool>,
    /// The spec named by a `# spec:` line, resolved against the script's folder.
    pub spec_path: Option<PathBuf>,
}

impl PilotScript {
    /// Parses a script (`dir` resolves a relative `# spec:` path).
    ///
    /// # Errors
    /// [`FlyError::Record`] with the line for a missing `t`/`stick` column, non-increasing
    /// times, a stick outside [−1, 1] or a malformed number.
    pub fn parse(text: &str, path: &str, dir: Option<&Path>) -> Result<Self, FlyError> {
        let mut spec_path = None;
        let mut cols: Option<(usize, usize, Option<usize>, usize)> = None;
        let (mut t, mut stick, mut noise) = (Vec::new(), Vec::new(), Vec::new());
        for (i, line) in text.lines().enumerate() {
            let ln = i + 1;
            if let Some(rest) = line.strip_prefix("# spec:") {
                let p = PathBuf::from(rest.trim());
                spec_path = Some(match dir {
                    Some(d) if p.is_relative() => d.join(p),
                    _ => p,
                });
                continue;
            }
            if line.starts_with('#') || line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let Some((ct, cs, cn, width)) = cols else {
                let find = |n: &str| fields.iter().position(|f| *f == n);
                let (Some(ct), Some(cs)) = (find("t"), find("stick")) else {
                    return Err(record_err(path, ln, "a pilot script needs the columns `t` and `stick`"));
                };
                cols = Some((ct, cs, find("noise_on"), fields.len()));
                continue;
            };
            if fields.len() != width {
                return Err(record_err(path, ln, format!("{} fields, the header has {width}", fields.len())));
            }
            let num = |j: usize| {
                fields[j].parse::<f64>().map_err(|_| record_err(path, ln, format!("`{}` is not a number", fields[j])))
            };
            let (tv, sv) = (num(ct)?, num(cs)?);
            if !(tv.is_finite() && tv >= 0.0) || t.last().is_some_and(|&p| tv <= p) {
                return Err(record_err(path, ln, format!("times must be ≥ 0 and strictly increasing, got {tv}")));
            }
            if !(-1.0..=1.0).contains(&sv) {
                return Err(record_err(path, ln, format!("the stick must be in [−1, 1], got {sv}")));
            }
            t.push(tv);
            stick.push(sv);
            noise.push(match cn {
                Some(j) => num(j)? != 0.0,
                None => false,
            });
        }
        if t.is_empty() {
            return Err(record_err(path, 0, "the script has no breakpoints"));
        }
        Ok(Self { t, stick, noise_on: noise, spec_path })
    }

    /// Reads a script file.
    ///
    /// # Errors
    /// [`FlyError::Io`] if unreadable, otherwise as [`PilotScript::parse`].
    pub fn load(path: &Path) -> Result<Self, FlyError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FlyError::Io { path: path.display().to_string(), reason: e.to_string() })?;
        Self::parse(&text, &path.display().to_string(), path.parent())
    }

    /// Last breakpoint time (s).
    pub fn duration(&self) -> f64 {
        *self.t.last().unwrap_or(&0.0)
    }

    /// Stick and noise switch at time `t` (linear interpolation of the stick).
    pub fn at(&self, t: f64) -> (f64, bool) {
        let i = self.t.partition_point(|&ti| ti <= t);
        if i == 0 {
            return (self.stick[0], self.noise_on[0]);
        }
        let j = i - 1;
        if j + 1 == self.t.len() {
            return (self.stick[j], self.noise_on[j]);
        }
        let th = (t - self.t[j]) / (self.t[j + 1] - self.t[j]);
        (self.stick[j] + th * (self.stick[j + 1] - self.stick[j]), self.noise_on[j])
    }
}

/// The largest difference between a re-simulated column and the recorded one.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnDeviation {
    /// The column.
    pub column: &'static str,
    /// max_k |simulated − recorded| (NaN counts as equal to NaN).
    pub max_abs: f64,
}

/// The result of a replay.
#[derive(Debug, Clone)]
pub struct Replay {
    /// The re-simulated samples.
    pub samples: Vec<Sample>,
    /// Per-column deviation from the recording (empty for a script).
    pub deviations: Vec<ColumnDeviation>,
    /// Why the run stopped early (the aircraft left the model's range), if it did.
    pub exit: Option<String>,
}

impl Replay {
    /// The largest deviation over every column (0 without a recording).
    pub fn max_deviation(&self) -> f64 {
        self.deviations.iter().map(|d| d.max_abs).fold(0.0, f64::max)
    }
}

fn pilot_command(setup: &FlightSetup, stick: f64, noise_on: bool) -> PilotCommand {
    PilotCommand { stick, demand_rad: stick_to_demand_rad(&setup.spec.pilot, stick), noise_on }
}

/// Re-simulates a recording from its pilot input and compares every simulated column.
pub fn replay_recording(setup: &FlightSetup, rec: &Recording) -> Replay {
    let mut sim = setup.start();
    let mut samples = Vec::with_capacity(rec.rows.len());
    let mut dev = [0.0f64; SIMULATED];
    for (i, (recorded, _)) in rec.rows.iter().enumerate() {
        let (stick, noise) = rec.pilot(i);
        let s = sim.step(pilot_command(setup, stick, noise));
        for (j, (a, b)) in values(&s).iter().zip(recorded).enumerate() {
            let d = if a.is_nan() && b.is_nan() { 0.0 } else { (a - b).abs() };
            dev[j] = if d.is_nan() { f64::INFINITY } else { dev[j].max(d) };
        }
        samples.push(s);
    }
    let deviations = COLUMNS.iter().zip(dev).map(|(c, d)| ColumnDeviation { column: c, max_abs: d }).collect();
    Replay { samples, deviations, exit: sim.exit_reason().map(String::from) }
}

/// Flies a pilot script offline (as fast as possible), stopping early if the aircraft leaves the
/// model's range.
pub fn run_script(setup: &FlightSetup, script: &PilotScript) -> Replay {
    let ts = setup.ts();
    let n = (script.duration() / ts * (1.0 + 1e-12)).floor() as u64;
    let mut sim = setup.start();
    let mut samples = Vec::with_capacity(n as usize + 1);
    for k in 0..=n {
        let (stick, noise) = script.at(k as f64 * ts);
        samples.push(sim.step(pilot_command(setup, stick, noise)));
        if sim.exit_reason().is_some() {
            break;
        }
    }
    Replay { samples, deviations: Vec::new(), exit: sim.exit_reason().map(String::from) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_interpolates_and_holds() {
        let s =
            PilotScript::parse("# spec: a.toml\nt,stick\n0,0\n1,0.5\n3,0.5\n3.1,-0.2\n", "s.csv", Some(Path::new("d")))
                .unwrap();
        assert_eq!(s.spec_path, Some(PathBuf::from("d/a.toml")));
        assert_eq!(s.at(0.0), (0.0, false));
        assert!((s.at(0.5).0 - 0.25).abs() < 1e-15);
        assert_eq!(s.at(2.0).0, 0.5);
        assert!((s.at(3.05).0 - 0.15).abs() < 1e-12);
        assert_eq!(s.at(10.0).0, -0.2);
        assert_eq!(s.duration(), 3.1);
        for (text, what) in [
            ("t,x\n0,0\n", "columns"),
            ("t,stick\n0,0\n0,1\n", "increasing"),
            ("t,stick\n0,2\n", "[−1, 1]"),
            ("t,stick\n0,a\n", "not a number"),
            ("t,stick\n", "no breakpoints"),
        ] {
            let e = PilotScript::parse(text, "s.csv", None).unwrap_err().to_string();
            assert!(e.contains(what), "{text}: {e}");
        }
    }

    #[test]
    fn recording_header_and_bad_files() {
        let h = header(&FlightSpec::default());
        let rec = parse_recording(&h, "r.csv").unwrap();
        assert!(rec.rows.is_empty() && !rec.truncated);
        assert_eq!(rec.spec, FlightSpec::default());
        assert!(parse_recording("k,t\n", "r.csv").unwrap_err().to_string().contains("not a flight recording"));
        let no_spec = format!("{MAGIC}\n{}\n", COLUMNS.join(","));
        assert!(parse_recording(&no_spec, "r.csv").unwrap_err().to_string().contains("spec"));
        let bad_row = format!("{h}0,0\n1,2\n");
        assert!(parse_recording(&bad_row, "r.csv").unwrap_err().to_string().contains("r.csv:5"));
        // An incomplete last line (a flight killed mid-write) is skipped and flagged.
        let cut = format!("{h}0,0,0");
        let rec = parse_recording(&cut, "r.csv").unwrap();
        assert!(rec.truncated && rec.rows.is_empty());
    }
}
