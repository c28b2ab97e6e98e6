//! `odsmc example NAME | --all | --list [--out DIR]`: reproduces the thesis's simulations.
//!
//! Each example designs its controller from the thesis's data, runs its scenarios and writes
//! PNG plots, CSV files and a `summary.md` into `DIR/NAME/` (default `out/`), refreshes
//! `DIR/index.md`, and prints its key figures and the thesis claims it checks
//! ([`crate::examples`]). Nothing is written outside `DIR`. `--list` prints one name per line.
//!
//! Exit codes: 0 when every requested example ran, 2 for an unknown name, a failed example or
//! an I/O error (with `--all` the other examples still run).

use crate::examples::{self, registry};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Writes a line to stdout, ignoring a closed pipe.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

/// Arguments of `odsmc example`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("which").required(true).args(["name", "all", "list"])))]
pub struct Args {
    /// Example to run (see --list).
    pub name: Option<String>,
    /// Run every example.
    #[arg(long)]
    pub all: bool,
    /// Print the example names, one per line.
    #[arg(long)]
    pub list: bool,
    /// Output folder (created if missing); each example writes into DIR/NAME/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// Runs `odsmc example`.
///
/// # Errors
/// Unknown example name; an example failing (design, simulation, I/O).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.list {
        for e in registry() {
            say!("{}", e.name);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let chosen = if args.all {
        registry()
    } else {
        let name = args.name.as_deref().unwrap_or_default();
        let e = examples::find(name).ok_or_else(|| {
            anyhow::anyhow!(
                "unknown example `{name}`; available: {} (or --all)",
                registry().iter().map(|e| e.name).collect::<Vec<_>>().join(", ")
            )
        })?;
        vec![e]
    };
    let mut failed = Vec::new();
    for e in &chosen {
        let start = Instant::now();
        match examples::run_example(e, &args.out) {
            Ok(rep) => {
                say!("{}", rep.text().trim_end());
                say!(
                    "  files: {}/ ({} files, {:.1} s)\n",
                    args.out.join(e.name).display(),
                    rep.files.len(),
                    start.elapsed().as_secs_f64()
                );
            }
            Err(err) => {
                eprintln!("odsmc: error: {err:#}");
                failed.push(e.name);
            }
        }
    }
    if failed.is_empty() {
        say!("index: {}", args.out.join("index.md").display());
        Ok(ExitCode::SUCCESS)
    } else {
        Err(anyhow::anyhow!("{} example(s) failed: {}", failed.len(), failed.join(", ")))
    }
}
