//! `odsmc export DESIGN.json --lang c|rust -o DIR [--name NAME]`: writes the designed controller
//! as a self-contained C99 module (`NAME.h`, `NAME.c`) or a Rust module on `odsmc-runtime`
//! (`NAME.rs`), with the matrices as constants and the design's provenance in comments. The
//! design-file keys and the generated C API are documented in [`crate::export`].

use crate::export::{self, Lang};
use anyhow::Context as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Writes a line to stdout, ignoring a closed pipe (`odsmc … | head` must not panic).
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

/// Arguments of `odsmc export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Design file written by `odsmc design --json` (or `-o FILE`).
    pub design: PathBuf,
    /// Language of the generated module.
    #[arg(long, value_enum)]
    pub lang: Lang,
    /// Output directory (created if missing).
    #[arg(short = 'o', long = "out-dir", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Module name: prefix of every C identifier and the file stem (a C identifier).
    #[arg(long, default_value = "odsmc")]
    pub name: String,
}

/// Runs `odsmc export`: reads and validates the design, generates the module, writes the files
/// atomically and prints their paths, one per line, on stdout.
///
/// # Errors
/// Unreadable or malformed design file, invalid `--name`, or a write failure (exit code 2).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    export::validate_name(&args.name, args.lang)?;
    let text = std::fs::read_to_string(&args.design)
        .with_context(|| format!("reading design file {}", args.design.display()))?;
    let design = export::parse_design(&text).with_context(|| format!("in design file {}", args.design.display()))?;
    let source = args.design.file_name().map(|s| s.to_string_lossy().into_owned());
    let files = export::generate(&design, args.lang, &args.name, source.as_deref())?;
    let written = export::write_atomically(&args.out_dir, &files)?;
    for p in written {
        say!("{}", p.display());
    }
    Ok(ExitCode::from(crate::exit::SUCCESS))
}
