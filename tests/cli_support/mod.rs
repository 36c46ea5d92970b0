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

/// Whether the CPU (software) adapter opens. Without one a render test skips (returns false,
/// saying why), unless `BOOMSIM_REQUIRE_ADAPTER` is set (as `scripts/test` sets it, so that CI
/// cannot pass without rendering): then it fails, naming the packages to install.
pub fn has_cpu_adapter() -> bool {
    match boomsim::render::Renderer::new(boomsim::render::RenderOptions {
        width_px: 16,
        height_px: 16,
        msaa: 1,
        adapter: boomsim::render::AdapterChoice::Cpu,
    }) {
        Ok(_) => true,
        Err(e) => {
            let required = std::env::var_os("BOOMSIM_REQUIRE_ADAPTER")
                .is_some_and(|v| !v.is_empty() && v != "0");
            assert!(
                !required,
                "no graphics adapter ({e}), and BOOMSIM_REQUIRE_ADAPTER is set (scripts/test sets \
                 it): install the Debian packages libvulkan1 mesa-vulkan-drivers (Mesa's lavapipe), \
                 or run with BOOMSIM_REQUIRE_ADAPTER=0 to skip the render tests"
            );
            eprintln!("SKIPPED: {e}");
            false
        }
    }
}
