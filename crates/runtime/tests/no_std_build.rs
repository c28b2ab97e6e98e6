//! The `no_std` check: builds the runtime and a `#![no_std]` program using it for the host with
//! `-C panic=abort` and proves, at link time, that no panic path survives (see
//! `tests/no_std/panic_free.rs`). Only the host toolchain exists on the build machines, so this
//! stands in for `cargo build --target thumbv7em-none-eabihf`: the crate source is compiled as a
//! `#![no_std]` library (the `cfg_attr(not(test), no_std)` is active), so any use of `std` would
//! fail to compile, and the program links only `core` and `compiler_builtins` — plus the host C
//! library for process start-up and `memcpy`, which a bare-metal target gets from its runtime.

use std::path::{Path, PathBuf};
use std::process::Command;

fn rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string())
}

fn run(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().expect("rustc runs");
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Builds the runtime rlib and links the checker at one optimisation level; returns the binary.
fn build(opt: &str, dir: &Path) -> PathBuf {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(dir).unwrap();
    let common = ["--edition", "2024", "-C", "panic=abort", "-C", &format!("opt-level={opt}")];
    run(Command::new(rustc())
        .args(common)
        .args(["--crate-type", "rlib", "--crate-name", "odsmc_runtime", "-D", "warnings"])
        .arg(crate_dir.join("src/lib.rs"))
        .arg("--out-dir")
        .arg(dir));
    let bin = dir.join("panic_free");
    run(Command::new(rustc())
        .args(common)
        .args(["--crate-type", "bin", "-D", "warnings", "-C", "link-arg=-lc", "--extern"])
        .arg(format!("odsmc_runtime={}", dir.join("libodsmc_runtime.rlib").display()))
        .arg(crate_dir.join("tests/no_std/panic_free.rs"))
        .arg("-o")
        .arg(&bin));
    bin
}

#[test]
fn runtime_builds_and_links_without_std_and_without_panic_paths() {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("odsmc_runtime_no_std");
    // opt-level 3 (host release) and "s" (the usual size-optimised embedded profile).
    for opt in ["3", "s"] {
        let bin = build(opt, &base.join(format!("opt-{opt}")));
        // The program runs (all-zero controllers and saturation at ±1: a finite result, exit 0).
        let status = Command::new(&bin).status().expect("checker runs");
        assert!(status.success(), "opt-level {opt}: checker exited with {status}");
    }
}
