//! Fuzz target: arbitrary bytes as a spec file through load → analyze → design.
//!
//! Every input must end in `Ok` or a typed `Err`; a panic, an abort or a hang is a bug. The
//! seeds are the shipped thesis specs (`fuzz/seeds.sh` copies them into the corpus).
#![no_main]

use libfuzzer_sys::fuzz_target;
use odsmc_cli::commands::design::request;
use odsmc_cli::spec::parse;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(loaded) = parse(text, "fuzz.toml") else { return };
    // Keep plants small: the fuzzer is after panics in parsing and validation, not after
    // the cost of an n = 500 semidefinite program.
    if loaded.plant.nstates() > 12 {
        return;
    }
    let _ = odsmc::existence::analyse(&loaded.plant);
    if let Ok(req) = request(&loaded) {
        let _ = odsmc::design::design(&loaded.plant, &req);
    }
});
