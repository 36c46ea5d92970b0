//! A `[route]` section in, a scenario and route records or an error out, never a panic: the
//! paper preset with the fuzzed section appended goes through the loader, and an accepted route
//! is solved at three distances through the library's `solve --at-m`
//! (`report::drive::solve_at`), at most 9 steps each whatever the length; every record must be
//! finite. The first byte picks how the rest is read: 0 to 127, as the section's TOML text;
//! otherwise as numbers (waypoints, speed, start time, corner radius, f64 little-endian), so
//! that the fuzzer reaches long, tiny, reversed and non-finite geometry without writing TOML.
//! Run with `cargo +nightly fuzz run route_load` from the repository root (docs/scenario.md).
#![no_main]

use libfuzzer_sys::fuzz_target;

const PAPER: &str = include_str!("../../assets/scenarios/paper-fig4.toml");

/// A float as TOML writes it (`nan`, `inf`, `-inf`, or Rust's shortest round trip).
fn toml_f64(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

/// The section from numbers: up to 12 waypoints, then speed, start time and corner radius.
fn section_from_numbers(bytes: &[u8]) -> String {
    let mut xs = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()));
    let mut take = || xs.next().unwrap_or(1.0);
    let n = 2 + (bytes.first().copied().unwrap_or(0) % 11) as usize;
    let points: Vec<String> = (0..n)
        .map(|_| format!("[{}, {}]", toml_f64(take()), toml_f64(take())))
        .collect();
    let speed = toml_f64(take());
    let start = toml_f64(take());
    let radius = take();
    let mut s = format!(
        "[route]\nwaypoints_m = [{}]\nspeed_m_per_s = {speed}\nstart_time_s = {start}\n",
        points.join(", ")
    );
    if radius.to_bits() & 1 == 1 {
        s.push_str(&format!("corner_radius_m = {}\n", toml_f64(radius)));
    }
    s
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let section = if mode < 128 {
        match std::str::from_utf8(rest) {
            Ok(t) => t.to_string(),
            Err(_) => return,
        }
    } else {
        section_from_numbers(rest)
    };
    let text = format!("{PAPER}\n{section}");
    let s = match boomsim::scenario::from_text("fuzz.toml", &text, &[]) {
        Ok(s) => s,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    if s.route.is_none() {
        return;
    }
    let length_m = match boomsim::report::drive::route_of(&s) {
        Ok(r) => r.length_m(),
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    assert!(
        length_m.is_finite() && length_m > 0.0,
        "route length {length_m}"
    );
    let step_m = (length_m / 8.0).max(1e-3);
    for frac in [0.0, 0.5, 1.0] {
        match boomsim::report::drive::solve_at(&s, step_m, frac * length_m) {
            Ok(rec) => {
                if let Err(e) = boomsim::report::ensure_finite(&rec) {
                    panic!("non-finite route record: {e}");
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
