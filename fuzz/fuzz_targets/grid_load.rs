//! Grid file bytes in, a scenario or an error out, never a panic: the bytes are written to a
//! file beside a scenario (the paper preset) that reads them as its height grid (ESRI ASCII
//! `.asc` or a 16-bit PNG) or its soil map's label grid, chosen by the first byte; an accepted
//! scenario drives a short route over the grid through the library's `solve --at-m`
//! (`report::drive::solve_at`), and every record must be finite. Run with
//! `cargo +nightly fuzz run grid_load` from the repository root (docs/scenario.md).
#![no_main]

use std::path::PathBuf;

use libfuzzer_sys::fuzz_target;

const PAPER: &str = include_str!("../../assets/scenarios/paper-fig4.toml");

/// A short route over the grids' usual place (the first quadrant, near the origin).
const ROUTE: &str = "[route]\nwaypoints_m = [[6.0, 6.0], [12.0, 7.0]]\nspeed_m_per_s = 1.0\n";

/// This process's folder for the grid file (one fuzzing process writes one file at a time).
fn dir() -> &'static PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("boomsim-fuzz-grid-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("a temporary folder");
        d
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, bytes)) = data.split_first() else {
        return;
    };
    let (file, section) = match mode % 3 {
        0 => ("g.asc", "[terrain]\nfile = \"g.asc\"\n".to_string()),
        1 => (
            "g.png",
            "[terrain]\nfile = \"g.png\"\nvertical_scale_m = 0.0001\ncell_m = 0.5\n".to_string(),
        ),
        _ => (
            "labels.asc",
            "[soil_map]\nfile = \"labels.asc\"\nlegend = { 1 = \"dry-sand\", 2 = \"lean-clay-32\" }\n"
                .to_string(),
        ),
    };
    let d = dir();
    std::fs::write(d.join(file), bytes).expect("write the grid");
    let origin = d.join("fuzz.toml").display().to_string();
    let text = format!("{PAPER}\n{section}\n{ROUTE}");
    let s = match boomsim::scenario::from_text(&origin, &text, &[]) {
        Ok(s) => s,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    for at_m in [0.0, 3.0] {
        match boomsim::report::drive::solve_at(&s, 1.0, at_m) {
            Ok(rec) => {
                if let Err(e) = boomsim::report::ensure_finite(&rec) {
                    panic!("non-finite route record: {e}");
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
