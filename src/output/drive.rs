//! The files of `boomsim drive`: `route.csv` (one row per record interval, streamed while the
//! truck drives, so memory stays flat over a long route) and `route.json` (the events as they
//! fire, then the drive's summary), both renamed into place only when the whole route is done
//! (no partial output).
//!
//! Before any work the route and its step count are checked ([`DriveOptions::check`]), every
//! output path is checked (`output::preflight`), an output that is the scenario file itself is
//! refused, and the temporary files that killed runs left in the folder are removed
//! (`output::remove_stale_partials`).

use std::path::{Path, PathBuf};

use super::columns::{ColumnsError, CsvColumns};
use super::{OutputError, StreamedFile};
use crate::report::drive::{self, DriveOptions, DriveOutput, DriveRunError, DriveSummary};
use crate::report::ensure_finite;
use crate::report::finite::NonFiniteError;
use crate::scenario::Scenario;

/// Why the route files were not written. Each message is whole: none chains its cause again
/// (an `anyhow` chain printed with `{:#}` says it once).
#[derive(Debug, thiserror::Error)]
pub enum DriveFilesError {
    /// The scenario has no route, the drive is over a limit, or the model refused a step (the
    /// message names the distance).
    #[error("driving the route of {name}: {reason}")]
    Drive {
        /// The scenario's name.
        name: String,
        /// What the drive reported.
        reason: DriveRunError,
    },
    /// An output path is the scenario file being read.
    #[error("{path} is the scenario file being driven; writing route.csv and route.json there would replace it: choose another output folder (--out)")]
    OutputIsInput {
        /// The output path.
        path: PathBuf,
    },
    /// Writing a file failed.
    #[error("{0}")]
    Output(OutputError),
    /// A record held a NaN or an infinity (named by its key path); nothing was written.
    #[error("a route record is not finite: {0}")]
    NonFinite(NonFiniteError),
    /// `route.csv` could not be built.
    #[error("route.csv: {0}")]
    Columns(ColumnsError),
    /// `route.json` could not be serialised.
    #[error("route.json: {0}")]
    Json(serde_json::Error),
}

impl From<OutputError> for DriveFilesError {
    fn from(e: OutputError) -> Self {
        DriveFilesError::Output(e)
    }
}

impl From<NonFiniteError> for DriveFilesError {
    fn from(e: NonFiniteError) -> Self {
        DriveFilesError::NonFinite(e)
    }
}

impl From<ColumnsError> for DriveFilesError {
    fn from(e: ColumnsError) -> Self {
        DriveFilesError::Columns(e)
    }
}

impl From<serde_json::Error> for DriveFilesError {
    fn from(e: serde_json::Error) -> Self {
        DriveFilesError::Json(e)
    }
}

impl From<DriveRunError> for DriveFilesError {
    fn from(reason: DriveRunError) -> Self {
        DriveFilesError::Drive {
            name: String::new(),
            reason,
        }
    }
}

/// The two files written and the drive's summary.
#[derive(Debug)]
pub struct DriveFiles {
    /// `route.csv` as written.
    pub csv: PathBuf,
    /// `route.json` as written.
    pub json: PathBuf,
    /// The drive's summary.
    pub summary: DriveSummary,
}

/// The paths `write_drive` writes into `dir`.
pub fn output_paths(dir: &Path) -> [PathBuf; 2] {
    [dir.join("route.csv"), dir.join("route.json")]
}

/// Refuses an output path that is the scenario file `origin` (compared canonicalised: a
/// scenario saved as `route.csv` in the output folder, reached by another name).
fn refuse_own_input(origin: &str, outputs: &[PathBuf]) -> Result<(), DriveFilesError> {
    if origin.starts_with("preset:") {
        return Ok(());
    }
    let Ok(input) = std::fs::canonicalize(origin) else {
        return Ok(());
    };
    for path in outputs {
        if std::fs::canonicalize(path).is_ok_and(|p| p == input) {
            return Err(DriveFilesError::OutputIsInput { path: path.clone() });
        }
    }
    Ok(())
}

/// Drives `sc` along its route over virgin ground as `o` says and writes `route.csv` (the
/// column table of frames.csv, one row per record interval) and `route.json` (`events`, then
/// `summary`) into `dir`.
pub fn write_drive(
    sc: &Scenario,
    o: &DriveOptions,
    dir: &Path,
) -> Result<DriveFiles, DriveFilesError> {
    let named = |reason| DriveFilesError::Drive {
        name: sc.name.clone(),
        reason,
    };
    // The route and its work bound first: a refusal writes nothing.
    let route = drive::route_of(sc).map_err(named)?;
    o.check(route.length_m()).map_err(named)?;
    let [csv_path, json_path] = output_paths(dir);
    super::preflight(&[csv_path.clone(), json_path.clone()])?;
    refuse_own_input(&sc.origin, &[csv_path.clone(), json_path.clone()])?;
    super::remove_stale_partials(dir)?;
    let mut csv = StreamedFile::create(csv_path)?;
    let mut json = StreamedFile::create(json_path)?;
    let mut columns = CsvColumns::new();
    json.write(b"{\"events\": [")?;
    let mut ruts = o.virgin_ground().map_err(named)?;
    let mut first = true;
    let summary = drive::drive_scenario(sc, o, &mut ruts, |out| {
        match out {
            DriveOutput::Row(rec) => {
                ensure_finite(rec)?;
                csv.write(columns.lines(&rec.csv_row())?.as_bytes())?;
            }
            DriveOutput::Event(e) => {
                ensure_finite(e)?;
                json.write(if first { b"\n  " } else { b",\n  " })?;
                first = false;
                json.write(serde_json::to_string(e)?.as_bytes())?;
            }
        }
        Ok::<(), DriveFilesError>(())
    })
    .map_err(|e| match e {
        DriveFilesError::Drive { reason, .. } => named(reason),
        other => other,
    })?;
    ensure_finite(&summary)?;
    json.write(if first { b"],\n" } else { b"\n],\n" })?;
    json.write(b"\"summary\": ")?;
    json.write(serde_json::to_string_pretty(&summary)?.as_bytes())?;
    json.write(b"}\n")?;
    Ok(DriveFiles {
        csv: csv.finish()?,
        json: json.finish()?,
        summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario without a route writes nothing, not even a temporary file.
    #[test]
    fn no_route_leaves_no_file() {
        let sc = crate::scenario::load("paper-fig4", &[]).expect("preset");
        let dir = tempfile::tempdir().expect("temp dir");
        let e = write_drive(&sc, &DriveOptions::default(), dir.path()).expect_err("no route");
        assert!(e.to_string().contains("no [route]"), "{e}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "files left behind: {left:?}");
    }
}
