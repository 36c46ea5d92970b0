//! Bytes in, a scenario or an error out, never a panic: the loader (size and UTF-8 checks,
//! TOML, `--set`-free deserialisation, ranges, geometry) and, for an accepted scenario, one
//! solve at its pose. Run with `cargo +nightly fuzz run scenario_load` from the repository
//! root (docs/scenario.md).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match boomsim::scenario::from_bytes("fuzz.toml", data, &[]) {
        Ok(s) => {
            if let Err(e) = boomsim::physics::solve_pose(&s.machine, &s.pose) {
                assert!(!e.to_string().is_empty());
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
