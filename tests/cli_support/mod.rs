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
