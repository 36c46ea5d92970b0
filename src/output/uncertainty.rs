//! The files of an uncertainty study (`boomsim uncertainty`, `uncertainty merge`):
//! `summary.json` (the [`Summary`], every pose), `poses.csv` (one row per pose, through the
//! column table [`super::columns`]), `shard-i-of-N.json` (the mergeable [`StudyState`]), for a
//! pose grid the probability maps (PNG heat maps, [`super::figure::heatmap`]), for the Fig. 4
//! sweep or a route the figure with Wilson bands (`uncertainty_theta1` or `uncertainty_route`,
//! `.png` and `.svg`, [`super::figure::uncertainty`]). The study computes
//! ([`crate::uncertainty::files`]); this module draws and writes. Every file is written whole or
//! not at all ([`super::write_atomic`]).

use std::path::{Path, PathBuf};

use super::{finite_json, write_atomic, OutputError};
use crate::scenario::Scenario;
use crate::uncertainty::files::{
    merge_states, run_state, shard_file, FilesError, Progress, RunOptions,
};
use crate::uncertainty::report::{summarise, Summary};
use crate::uncertainty::state::{Over, StudyState};
use crate::uncertainty::study::maps;

/// Why an uncertainty study's files could not be made.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyOutputError {
    /// The study could not run, or its shards not be read or merged.
    #[error(transparent)]
    Study(#[from] FilesError),
    /// Writing a file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn; the figure's message.
    #[error("{0}")]
    Figure(String),
}

/// Runs and writes: a shard writes only its shard file (`None`); a whole run writes every
/// output and returns the summary.
pub fn run_study(
    sc: &Scenario,
    o: &RunOptions,
    dir: &Path,
    progress: Progress,
) -> Result<Option<Summary>, UncertaintyOutputError> {
    let shard_path = dir.join(shard_file(o.shard.0, o.shard.1));
    crate::output::preflight(std::slice::from_ref(&shard_path))?;
    let s = run_state(sc, o, progress)?;
    if o.shard.1 > 1 {
        write_json(&shard_path, &s)?;
        return Ok(None);
    }
    write_all(&s, o.half_width, dir).map(Some)
}

fn write_json(path: &Path, v: &impl serde::Serialize) -> Result<(), UncertaintyOutputError> {
    let text = finite_json(path, v)?;
    write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// Writes every output of a whole state to `dir`.
pub(crate) fn write_all(
    s: &StudyState,
    half_width: f64,
    dir: &Path,
) -> Result<Summary, UncertaintyOutputError> {
    let summary = summarise(s, half_width);
    let csv = crate::output::columns::to_csv(&summary.poses)
        .map_err(|e| UncertaintyOutputError::Figure(format!("poses.csv: {e}")))?;
    let mut pngs = Vec::new();
    if let Some((t1, t3)) = &s.grid_deg {
        for m in maps(&summary, t1, t3) {
            let map = crate::output::figure::heatmap::HeatMap::new(&m)
                .map_err(|e| UncertaintyOutputError::Figure(e.to_string()))?;
            let png = crate::output::figure::canvas::to_png_at(&map, 1.0, 1)
                .map_err(|e| UncertaintyOutputError::Figure(e.to_string()))?;
            pngs.push((m.file.to_string(), png));
        }
    }
    let mut svg = None;
    let stem = if s.over == Over::Route {
        crate::output::figure::uncertainty::ROUTE_STEM
    } else {
        crate::output::figure::uncertainty::STEM
    };
    if s.over != Over::PoseGrid && summary.poses.len() > 1 {
        let r = crate::output::figure::render(&crate::output::figure::uncertainty::BandsPlot {
            summary: &summary,
        })
        .map_err(|e| UncertaintyOutputError::Figure(e.to_string()))?;
        pngs.push((format!("{stem}.png"), r.png));
        svg = Some(r.svg);
    }
    let mut targets: Vec<PathBuf> = ["summary.json", "poses.csv", &shard_file(0, 1)]
        .iter()
        .map(|f| dir.join(f))
        .collect();
    targets.extend(pngs.iter().map(|(f, _)| dir.join(f)));
    let svg_path = dir.join(format!("{stem}.svg"));
    if svg.is_some() {
        targets.push(svg_path.clone());
    }
    crate::output::preflight(&targets)?;
    write_json(&dir.join("summary.json"), &summary)?;
    write_atomic(&dir.join("poses.csv"), csv.as_bytes())?;
    write_json(&dir.join(shard_file(0, 1)), s)?;
    for (f, png) in &pngs {
        write_atomic(&dir.join(f), png)?;
    }
    if let Some(svg) = svg {
        write_atomic(&svg_path, svg.as_bytes())?;
    }
    Ok(summary)
}

/// Merges shard files and writes every output (to `out`, default the first file's folder).
pub fn merge_files(
    files: &[PathBuf],
    out: Option<&Path>,
    half_width: f64,
) -> Result<Summary, UncertaintyOutputError> {
    let merged = merge_states(files)?;
    let dir = out
        .map(Path::to_path_buf)
        .or_else(|| {
            files
                .first()
                .and_then(|f| f.parent())
                .map(Path::to_path_buf)
        })
        .unwrap_or_default();
    write_all(&merged, half_width, &dir)
}
