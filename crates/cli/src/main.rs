//! `odsmc`: discrete-time output-feedback sliding mode control from the command line.
//!
//! The binary only parses arguments and dispatches to `odsmc_cli::commands`; every error is
//! printed once, as `odsmc: error: <cause chain>`, and mapped to an exit code by
//! [`odsmc_cli::exit::code_for`].

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "odsmc",
    version,
    about = "Design, analyse, simulate and deploy discrete-time output-feedback sliding mode controllers",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<ExitCode> = match cli.command {};
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("odsmc: error: {e:#}");
            ExitCode::from(odsmc_cli::exit::code_for(&e))
        }
    }
}
