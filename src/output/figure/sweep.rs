//! A sweep's files: the shard file (JSON, the whole mergeable state), and for a whole (or
//! merged) sweep the summary (JSON), the Pareto front (CSV, through the column table) and the
//! four heat maps (PNG, drawn by [`super::heatmap`] on the figures' canvas). `sweep/` computes
//! the numbers ([`crate::sweep::report`]); this module draws and writes them, each file whole
//! or not at all ([`super::files::write_atomic`]).

use std::path::{Path, PathBuf};

use super::heatmap::HeatMap;
use super::FigureError;
use crate::scenario::Scenario;
use crate::sweep::grid::Shard;
use crate::sweep::report::{self, ShardFile, Summary, MAP_FILES};
use crate::sweep::run::SweepOptions;

/// A sweep that could not run, or whose files could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SweepJobError {
    /// The sweep failed.
    #[error("sweeping `{scenario}`: {source}")]
    Sweep {
        /// The scenario's name.
        scenario: String,
        /// What the sweep reported.
        #[source]
        source: crate::sweep::run::SweepError,
    },
    /// A shard file could not be read or merged.
    #[error("{}: does not merge with {}: {error}", path.display(), first.display())]
    Merge {
        /// The file.
        path: PathBuf,
        /// The first file, which the others are merged into.
        first: PathBuf,
        /// What the merge reported (in the message, not repeated as a cause).
        error: report::ReportError,
    },
    /// No shard file given.
    #[error("no shard files given; name the `shard-i-of-N.json` files to merge")]
    NoShards,
    /// The summary could not be made (a non-finite number).
    #[error(transparent)]
    Report(#[from] report::ReportError),
    /// A figure or CSV could not be written.
    #[error(transparent)]
    Files(#[from] FigureError),
}

/// Sweeps `scenario` (its whole pose space, or the shard `opts.shard`) into `dir`: checks the
/// output paths first, runs the sweep, and writes its files (`write_sweep`). Returns the
/// summary.
pub fn run_sweep(
    scenario: &Scenario,
    opts: SweepOptions,
    dir: &Path,
) -> Result<Summary, SweepJobError> {
    let shard = opts.shard;
    let whole = shard == Shard::WHOLE;
    let name = format!("{}.json", crate::sweep::reduce::shard_name(shard));
    prepare(dir, &name, whole)?;
    let out =
        crate::sweep::run::sweep(&scenario.machine, &scenario.pose, opts).map_err(|source| {
            SweepJobError::Sweep {
                scenario: scenario.name.clone(),
                source,
            }
        })?;
    let toml = scenario.resolved_toml();
    let file = ShardFile::new(out, &scenario.name, &scenario.origin, &toml, shard);
    Ok(write_sweep(&file, dir, &name, whole)?)
}

/// A merge of shard files: the merged summary, and whether the shards cover the whole grid
/// (else, the outer tuples they cover and how many there are).
#[derive(Debug, Clone)]
pub struct Merged {
    /// The merged summary.
    pub summary: Summary,
    /// `None` when complete; else the covered outer tuples and their total.
    pub partial: Option<(String, u64)>,
}

/// Merges the shard files `files` of one run and writes the merged result into `dir`
/// (default: the first file's folder) as `merged.json` with the whole sweep's files.
pub fn merge_shards(files: &[PathBuf], dir: Option<&Path>) -> Result<Merged, SweepJobError> {
    let (first, rest) = files.split_first().ok_or(SweepJobError::NoShards)?;
    let mut merged = ShardFile::read(first)?;
    for f in rest {
        let other = ShardFile::read(f)?;
        merged.merge(&other).map_err(|error| SweepJobError::Merge {
            path: f.clone(),
            first: first.clone(),
            error,
        })?;
    }
    let n_outer = merged.grid().n_outer();
    let partial = (!merged.accum.is_complete(n_outer))
        .then(|| (format!("{:?}", merged.accum.covered), n_outer));
    let dir = match dir {
        Some(d) => d.to_path_buf(),
        None => first
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    prepare(&dir, "merged.json", true)?;
    let summary = write_sweep(&merged, &dir, "merged.json", true)?;
    Ok(Merged { summary, partial })
}

/// The files a whole sweep writes besides the shard file, in the order the summary lists them.
pub(crate) const SWEEP_FILES: [&str; 6] = [
    "pareto_front.csv",
    MAP_FILES[0],
    MAP_FILES[1],
    MAP_FILES[2],
    MAP_FILES[3],
    "summary.json",
];

/// Before the sweep: every output path can be written (the shard file, and for a `whole` sweep
/// [`SWEEP_FILES`]), and earlier runs' temporary files in `dir` are gone.
pub(crate) fn prepare(dir: &Path, shard_file: &str, whole: bool) -> Result<(), FigureError> {
    let mut paths = vec![dir.join(shard_file)];
    if whole {
        paths.extend(SWEEP_FILES.iter().map(|n| dir.join(n)));
    }
    let map = |e: crate::output::OutputError| FigureError::Io {
        path: dir.to_path_buf(),
        error: std::io::Error::other(e.to_string()),
    };
    crate::output::preflight(&paths).map_err(map)?;
    crate::output::remove_stale_partials(dir).map_err(map)?;
    Ok(())
}

/// The heat maps of a sweep, drawn as PNG (at the canvas's logical size, 1200 x 750: flat
/// cells gain nothing from print resolution or supersampling), with their file names.
pub(crate) fn heat_map_pngs(f: &ShardFile) -> Result<Vec<(&'static str, Vec<u8>)>, FigureError> {
    report::maps(f)
        .iter()
        .map(|m| Ok((m.file, super::canvas::to_png_at(&HeatMap::new(m)?, 1.0, 1)?)))
        .collect()
}

/// The Pareto front as CSV (the columns of [`report::FrontRow`]), sorted by rolling resistance.
pub(crate) fn front_csv(f: &ShardFile) -> Result<String, FigureError> {
    Ok(crate::output::columns::to_csv(report::front_rows(f))?)
}

/// Writes the shard file `shard_file_name` into `dir` and, when `whole`, the summary, the
/// Pareto front and the heat maps too; returns the summary (listing the files written). The
/// summary is checked first, and the maps drawn before any file is written, so that a
/// non-finite number refuses the run with nothing half-written.
pub(crate) fn write_sweep(
    f: &ShardFile,
    dir: &Path,
    shard_file_name: &str,
    whole: bool,
) -> Result<Summary, FigureError> {
    let mut names = vec![shard_file_name];
    if whole {
        names.extend(SWEEP_FILES);
    }
    let files: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
    let s = report::summary(f, files.iter().map(|p| p.display().to_string()).collect());
    crate::report::ensure_finite(&s).map_err(report::ReportError::from)?;
    let put = |name: &str, bytes: &[u8]| super::files::write_atomic(&dir.join(name), bytes);
    if !whole {
        put(shard_file_name, f.to_json().as_bytes())?;
        return Ok(s);
    }
    let csv = front_csv(f)?;
    let pngs = heat_map_pngs(f)?;
    put(shard_file_name, f.to_json().as_bytes())?;
    put("pareto_front.csv", csv.as_bytes())?;
    for (name, png) in &pngs {
        put(name, png)?;
    }
    let json = serde_json::to_string_pretty(&s).map_err(|e| FigureError::Io {
        path: dir.join("summary.json"),
        error: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })?;
    put("summary.json", json.as_bytes())?;
    Ok(s)
}
