//! Shared by the tests that run the `boomsim` binary as a user would.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs `boomsim ARGS`, waiting for it.
pub fn boomsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_boomsim"))
        .args(args)
        .output()
        .expect("run boomsim")
}

/// Runs `boomsim ARGS`, which must succeed, and parses what it prints as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = boomsim(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// Whether the CPU (software) adapter opens; prints why not and returns false otherwise, so
/// that a render test can skip on a machine without one.
pub fn has_cpu_adapter() -> bool {
    match boomsim::render::Renderer::new(boomsim::render::RenderOptions {
        width_px: 16,
        height_px: 16,
        msaa: 1,
        adapter: boomsim::render::AdapterChoice::Cpu,
    }) {
        Ok(_) => true,
        Err(e) => {
            eprintln!("SKIPPED: {e}");
            false
        }
    }
}
