//! Render one still of a preset's pose (no render job, no video) to a PNG.
//!
//! `cargo run --example render_still [OUT_DIR]` (default: a new temporary folder, kept).
//! Writes `OUT_DIR/still.png` (320 x 180) and prints its path. Uses the GPU when there is
//! one, else the software adapter (`BOOMSIM_FORCE_CPU=1` picks the software one).

use std::path::PathBuf;

use boomsim::output::still::render_still;
use boomsim::render::AdapterChoice;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = match std::env::args().nth(1) {
        Some(d) => PathBuf::from(d),
        None => tempfile::tempdir()?.keep(),
    };
    let overrides = [
        "render.width_px=320".to_string(),
        "render.height_px=180".into(),
    ];
    let sc = boomsim::scenario::load("paper-fig4", &overrides)?;
    let img = render_still(&sc, &sc.pose, sc.render.camera(), AdapterChoice::Auto)?;
    std::fs::create_dir_all(&out_dir)?;
    let path = out_dir.join("still.png");
    boomsim::output::png::write_frame(&path, &img)?;
    println!("{}", path.display());
    Ok(())
}
