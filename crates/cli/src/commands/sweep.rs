//! `odsmc sweep SPEC… [options]` and `odsmc sweep merge FILES…`: Monte Carlo verification of the
//! robustness bound ρ₁ (see [`crate::sweep`] and `docs/sweep.md`).
//!
//! Exit codes: 0 when the theory held (no instability below ρ₁), 1 when a sample contradicted it
//! (a bug: the violations are printed to stderr), 2 for errors (bad specs or options, I/O, shards
//! that do not belong together or do not cover the work).

use crate::exit;
use crate::report::write_atomic;
use crate::sweep::sim::{ALL_KINDS, Kind};
use crate::sweep::work::{CaseId, Config, Shard, fnv1a_hex};
use crate::sweep::{self, SweepFile, family};
use anyhow::{Context, bail};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// The default grid, in multiples of ρ₁: dense around ρ₁, then out to 8 ρ₁ to find where
/// instability starts.
pub const DEFAULT_RELATIVE_GRID: [f64; 14] = [0.25, 0.5, 0.75, 0.9, 0.99, 1.1, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0, 8.0];

/// Arguments of `odsmc sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    /// `merge`: join shard outputs.
    #[command(subcommand)]
    pub sub: Option<Sub>,
    /// Spec files (TOML with `[plant]` and `[design]`); each is a case, a plant family (a spec with a
    /// `[parameters]` table) is one case per --param value.
    #[arg(value_name = "SPEC", required = true)]
    pub specs: Vec<PathBuf>,
    /// Levels ρ, comma-separated (absolute unless --relative).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_negative_numbers = false,
        conflicts_with = "rho_range"
    )]
    pub rho: Option<Vec<f64>>,
    /// Levels ρ as `a:b:n`: n evenly spaced values from a to b inclusive.
    #[arg(long, value_name = "A:B:N")]
    pub rho_range: Option<String>,
    /// The levels are multiples of each case's ρ₁ (the default grid always is).
    #[arg(long)]
    pub relative: bool,
    /// Samples per (case, ρ, class).
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub samples: u64,
    /// Seed of all random draws.
    #[arg(long, default_value_t = 0, value_name = "S")]
    pub seed: u64,
    /// Run only shard i of N (0-based, i = 0…N−1); needs --out; join the shards with `odsmc sweep merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Write the result (JSON) to FILE.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Sweep a family parameter: `KEY=v1,v2,…` (repeat for a Cartesian product).
    #[arg(long, value_name = "KEY=V1,V2,…")]
    pub param: Vec<String>,
    /// Uncertainty classes, comma-separated (default all): random, sphere, lyapunov, lti-random,
    /// lti-worst, param-matched, param-unmatched.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub kinds: Option<Vec<String>>,
    /// Horizon K of the stability criterion, in samples.
    #[arg(long, default_value_t = 5000, value_name = "K")]
    pub horizon: u64,
    /// Decay fraction ε: stable when ‖x(k)‖ ≤ ε‖x(0)‖ within the horizon, unstable when ‖x(k)‖ ≥ ‖x(0)‖/ε.
    #[arg(long, default_value_t = 1e-6, value_name = "EPS")]
    pub eps: f64,
    /// Samples per chunk (the unit of parallel and sharded work; results do not depend on it).
    #[arg(long, default_value_t = 25, value_name = "N")]
    pub chunk_size: u64,
    /// Worker threads (default: all cores; results do not depend on it).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print the result JSON on stdout instead of the report.
    #[arg(long)]
    pub json: bool,
}

/// Subcommands of `odsmc sweep`.
#[derive(Debug, clap::Subcommand)]
pub enum Sub {
    /// Join shard outputs into the result of one run (checks that they belong together and cover all chunks).
    Merge(MergeArgs),
}

/// Arguments of `odsmc sweep merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard result files written by `odsmc sweep --shard i/N --out FILE`.
    #[arg(value_name = "FILES", required = true)]
    pub files: Vec<PathBuf>,
    /// Write the merged result to FILE.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the merged JSON on stdout instead of the report.
    #[arg(long)]
    pub json: bool,
}

fn parse_range(s: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        bail!("--rho-range must be a:b:n (e.g. 0.1:2:20), got \"{s}\"");
    }
    let a: f64 = parts[0].trim().parse().with_context(|| format!("--rho-range: \"{}\" is not a number", parts[0]))?;
    let b: f64 = parts[1].trim().parse().with_context(|| format!("--rho-range: \"{}\" is not a number", parts[1]))?;
    let n: usize = parts[2].trim().parse().with_context(|| format!("--rho-range: \"{}\" is not a count", parts[2]))?;
    if n == 0 {
        bail!("--rho-range: n must be at least 1");
    }
    if n == 1 {
        return Ok(vec![a]);
    }
    Ok((0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect())
}

fn parse_param(s: &str) -> anyhow::Result<(String, Vec<f64>)> {
    let (k, v) = s.split_once('=').ok_or_else(|| anyhow::anyhow!("--param must be KEY=v1,v2,…, got \"{s}\""))?;
    let vals = v
        .split(',')
        .map(|x| x.trim().parse::<f64>().with_context(|| format!("--param {k}: \"{x}\" is not a number")))
        .collect::<anyhow::Result<Vec<f64>>>()?;
    if vals.is_empty() || vals.iter().any(|x| !x.is_finite()) {
        bail!("--param {k}: give finite numbers");
    }
    Ok((k.trim().to_string(), vals))
}

fn product(params: &[(String, Vec<f64>)]) -> Vec<BTreeMap<String, f64>> {
    let mut out = vec![BTreeMap::new()];
    for (k, vals) in params {
        out = out
            .into_iter()
            .flat_map(|m| {
                vals.iter().map(move |v| {
                    let mut m = m.clone();
                    m.insert(k.clone(), *v);
                    m
                })
            })
            .collect();
    }
    out
}

/// Validated sweep options (everything but the specs).
struct Options {
    grid: Vec<f64>,
    relative: bool,
    kinds: Vec<Kind>,
}

fn options(a: &Args) -> anyhow::Result<Options> {
    let (grid, relative) = match (&a.rho, &a.rho_range) {
        (Some(v), None) => (v.clone(), a.relative),
        (None, Some(r)) => (parse_range(r)?, a.relative),
        (None, None) => (DEFAULT_RELATIVE_GRID.to_vec(), true),
        (Some(_), Some(_)) => bail!("give either --rho or --rho-range"),
    };
    if grid.is_empty() || grid.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
        bail!("ρ levels must be finite and non-negative");
    }
    let kinds = match &a.kinds {
        None => ALL_KINDS.to_vec(),
        Some(list) => list
            .iter()
            .map(|s| {
                Kind::parse(s.trim()).ok_or_else(|| {
                    anyhow::anyhow!(
                        "unknown class \"{s}\" in --kinds; known: {}",
                        ALL_KINDS.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
                    )
                })
            })
            .collect::<anyhow::Result<Vec<Kind>>>()?,
    };
    if kinds.is_empty() {
        bail!("--kinds: give at least one class");
    }
    if a.samples == 0 || a.chunk_size == 0 || a.horizon == 0 {
        bail!("--samples, --chunk-size and --horizon must be positive");
    }
    if !(a.eps > 0.0 && a.eps < 1.0) {
        bail!("--eps must be in (0, 1), got {}", a.eps);
    }
    Ok(Options { grid, relative, kinds })
}

/// Runs `odsmc sweep`.
///
/// # Errors
/// Bad options or specs (exit 2); a theory violation returns exit code 1 after writing the result.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(Sub::Merge(m)) = args.sub {
        return run_merge(m);
    }
    let o = options(&args)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(|e| anyhow::anyhow!(e))?;
    if shard.is_some() && args.out.is_none() {
        bail!("--shard needs --out FILE: the shard's result is the input of `odsmc sweep merge`");
    }
    let params = args.param.iter().map(|p| parse_param(p)).collect::<anyhow::Result<Vec<_>>>()?;
    let combos = product(&params);
    // Cases: every spec × every parameter combination.
    let mut ids = Vec::new();
    let mut prepared = Vec::new();
    for path in &args.specs {
        let fam = family::read(path)?;
        if !params.is_empty() && !fam.is_family() {
            bail!("{}: --param needs a plant-family spec (a [parameters] table)", path.display());
        }
        for values in &combos {
            let loaded = fam.instantiate(values);
            // Parameter errors (unknown name) are errors of the command, not of one case.
            if let Err(e @ crate::spec::SpecError::Invalid { .. }) = &loaded
                && e.to_string().contains("--param")
            {
                bail!("{e}");
            }
            let base = match &loaded {
                Ok(l) => l.name(),
                Err(_) => path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            };
            let name = if values.is_empty() {
                base
            } else {
                let kv: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v}")).collect();
                format!("{base}[{}]", kv.join(","))
            };
            ids.push(CaseId { name: name.clone(), spec_hash: fnv1a_hex(fam.text.as_bytes()), params: values.clone() });
            prepared.push(sweep::prepare_case(&name, loaded.map_err(anyhow::Error::new), &o.grid, o.relative));
        }
    }
    let cfg = Config {
        cases: ids,
        rho: o.grid.clone(),
        relative: o.relative,
        kinds: o.kinds.clone(),
        samples: args.samples,
        chunk_size: args.chunk_size,
        seed: args.seed,
        horizon: args.horizon,
        eps: args.eps,
    };
    for c in &prepared {
        if let Some(e) = &c.info.error {
            eprintln!("odsmc: warning: case {}: not simulated: {e}", c.info.name);
        }
    }
    let total = sweep::shard_samples(&cfg, shard);
    let show = !args.quiet && std::io::stderr().is_terminal();
    let bar = if show {
        let b = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} sweep [{elapsed_precise}] {wide_bar} {pos}/{len} samples ({eta} left)",
        ) {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    let tick = |n: u64| bar.inc(n);
    let chunks = match args.threads {
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t.max(1)).build().context("thread pool")?;
            pool.install(|| sweep::run_shard(&cfg, &prepared, shard, &tick))?
        }
        None => sweep::run_shard(&cfg, &prepared, shard, &tick)?,
    };
    bar.finish_and_clear();
    let infos = prepared.into_iter().map(|c| c.info).collect();
    let file = sweep::assemble(&cfg, infos, shard, chunks);
    if !args.quiet {
        eprintln!(
            "odsmc sweep: {total} samples in {:.2} s{}",
            start.elapsed().as_secs_f64(),
            shard.map(|s| format!(" (shard {}/{})", s.index, s.count)).unwrap_or_default()
        );
    }
    finish(&file, args.out.as_ref(), args.json)
}

fn finish(file: &SweepFile, out: Option<&PathBuf>, json: bool) -> anyhow::Result<ExitCode> {
    let text = serde_json::to_string_pretty(file)? + "\n";
    if let Some(p) = out {
        write_atomic(p, text.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if json {
        print!("{text}");
    } else {
        print_report(file);
        if let Some(p) = out {
            println!("result written to {}", p.display());
        }
    }
    match &file.summary {
        Some(s) if s.violations > 0 => {
            eprintln!(
                "odsmc: error: THEORY VIOLATED: {} contradiction(s) of the robustness bound ρ₁ — this is a bug:",
                s.violations
            );
            for c in &s.cases {
                for v in &c.violations {
                    eprintln!(
                        "  {} at ρ = {:.6}{}: {}",
                        c.name,
                        v.rho,
                        v.kind.map(|k| format!(" ({})", k.name())).unwrap_or_default(),
                        v.what
                    );
                }
            }
            Ok(ExitCode::from(exit::NO_CONTROLLER))
        }
        _ => Ok(ExitCode::SUCCESS),
    }
}

fn run_merge(m: MergeArgs) -> anyhow::Result<ExitCode> {
    let mut files = Vec::new();
    for p in &m.files {
        let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        let f: SweepFile =
            serde_json::from_str(&text).with_context(|| format!("{}: not an odsmc sweep result", p.display()))?;
        files.push((p.display().to_string(), f));
    }
    let merged = sweep::merge(&files)?;
    finish(&merged, m.out.as_ref(), m.json)
}

/// "% stable" cell, rounded down (so 100% means every sample), `?` when some are undecided,
/// `—` for a class that does not apply.
fn pct(s: &crate::sweep::work::Stats) -> String {
    if s.skipped.is_some() {
        return "—".into();
    }
    if s.n == 0 {
        return String::new();
    }
    let mut t = format!("{}%", s.stable * 100 / s.n);
    if s.undecided > 0 {
        t.push('?');
    }
    t
}

/// Prints the human-readable report of a result file.
pub fn print_report(file: &SweepFile) {
    let cfg = &file.config;
    let Some(summary) = &file.summary else {
        let s = file.shard.map(|s| format!("{}/{}", s.index, s.count)).unwrap_or_default();
        println!(
            "shard {s}: {} of {} chunks computed; join all shards with `odsmc sweep merge`",
            file.chunks.len(),
            cfg.total_chunks()
        );
        return;
    };
    println!(
        "odsmc sweep: {} case(s), {} levels, {} samples per class and level, seed {}, horizon {} steps, ε = {:e}",
        file.cases.len(),
        cfg.rho.len(),
        cfg.samples,
        cfg.seed,
        cfg.horizon,
        cfg.eps
    );
    println!(
        "criterion: stable = ‖x(k)‖ ≤ ε‖x(0)‖ within the horizon, unstable = ‖x(k)‖ ≥ ‖x(0)‖/ε; cells are % stable, ? = some undecided"
    );
    for (info, cs) in file.cases.iter().zip(&summary.cases) {
        println!();
        println!("case {} ({})", info.name, info.method.as_deref().unwrap_or("no design"));
        if let Some(e) = &info.error {
            println!("  not simulated: {e}");
            continue;
        }
        match (info.mu, info.rho1, &info.certificate) {
            (Some(mu), Some(r1), Some(c)) => {
                println!(
                    "  μ = {mu:.6}, ρ₁ = 1/√μ = {r1:.6}; cone bound on z = {}",
                    info.bounded_state.as_deref().unwrap_or("?")
                );
                println!(
                    "  certificate on the simulated loop: ρ₁ = {:.6}, min-max cross term {:.1e}, λ_min(Q) = {:.3e}, κ(P) = {:.3e}: {}",
                    c.rho1_loop,
                    c.cross_term,
                    c.q_min,
                    c.kappa_p,
                    if c.ok { "holds" } else { "FAILS" }
                );
            }
            _ => println!("  no robustness bound: the theory check is skipped"),
        }
        if let Some(sg) = info.small_gain_radius {
            println!(
                "  small-gain radius 1/‖N(zI − A)⁻¹B‖∞ = {sg:.6}{}: no ξ with ‖ξ‖ ≤ ρ‖z‖ below it can destabilise the loop",
                info.rho1.map_or(String::new(), |r| format!(" = {:.6} ρ₁", sg / r))
            );
        }
        let mut header = format!("  {:>10} {:>7} {:>9}", "ρ", "ρ/ρ₁", "cert.steps");
        for k in &cfg.kinds {
            header.push_str(&format!(" {:>15}", k.name()));
        }
        header.push_str(&format!(" {:>10}", "in theory"));
        println!("{header}");
        for r in &cs.rows {
            let mut line = format!(
                "  {:>10.6} {:>7} {:>9}",
                r.rho,
                r.rel.map_or("".into(), |x| format!("{x:.3}")),
                r.certified_steps.map_or(if r.below_rho1 { "∞".into() } else { "".into() }, |k| k.to_string())
            );
            for kr in &r.kinds {
                line.push_str(&format!(" {:>15}", pct(&kr.stats)));
            }
            line.push_str(&format!(" {:>10}", pct(&r.in_theory)));
            println!("{line}");
        }
        for r in &cs.rows {
            for kr in &r.kinds {
                if kr.stats.disagree > 0 {
                    println!(
                        "  note: ρ = {:.6}, {}: {} verdict(s) contradict the exact spectral radius (horizon too short?)",
                        r.rho,
                        kr.kind.name(),
                        kr.stats.disagree
                    );
                }
            }
        }
        match (cs.first_unstable_rho, cs.conservatism) {
            (Some(u), Some(c)) => println!(
                "  first instability at ρ = {u:.6} = {c:.3} ρ₁ (conservatism ratio {c:.3}); largest level below it with every sample stable: {}",
                cs.last_all_stable_rho.map_or("none".into(), |x| format!("{x:.6}"))
            ),
            (Some(u), None) => println!("  first instability at ρ = {u:.6}"),
            (None, _) => println!(
                "  no instability found up to ρ = {:.6}{}",
                cs.rows.last().map_or(0.0, |r| r.rho),
                cs.rows
                    .last()
                    .and_then(|r| r.rel)
                    .map_or(String::new(), |x| format!(" = {x:.3} ρ₁ (conservatism ratio > {x:.3})"))
            ),
        }
        for n in &cs.inconclusive {
            println!("  inconclusive: {n}");
        }
        if cs.threshold.is_some() {
            if cs.violations.is_empty() {
                let n: u64 = cs.rows.iter().filter(|r| r.below_rho1).map(|r| r.in_theory.n).sum();
                println!("  theory check: OK — no instability below ρ₁ in {n} samples");
            } else {
                println!("  theory check: VIOLATED ({} contradictions, see stderr)", cs.violations.len());
            }
        }
    }
}
