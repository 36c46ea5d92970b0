//! The files of `boomsim drive`: `route.csv` and `route.json`, one record per route step,
//! streamed while the truck drives (memory stays flat over a long route) and renamed into place
//! only when the whole route is done (no partial output).

use std::path::{Path, PathBuf};

use super::columns::{ColumnsError, CsvColumns};
use super::{OutputError, StreamedFile};
use crate::report::drive::{self, DriveRunError, DriveSummary};
use crate::report::ensure_finite;
use crate::report::finite::NonFiniteError;
use crate::scenario::Scenario;

/// Why the route files were not written.
#[derive(Debug, thiserror::Error)]
pub enum DriveFilesError {
    /// The scenario has no route, or the model refused a step (the message names the distance).
    #[error("driving the route of {name}: {source}")]
    Drive {
        /// The scenario's name.
        name: String,
        /// What the drive reported.
        #[source]
        source: DriveRunError,
    },
    /// Writing a file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A record held a NaN or an infinity (named by its key path); nothing was written.
    #[error("a route record is not finite: {0}")]
    NonFinite(#[from] NonFiniteError),
    /// `route.csv` could not be built.
    #[error("route.csv: {0}")]
    Columns(#[from] ColumnsError),
    /// `route.json` could not be serialised.
    #[error("route.json: {0}")]
    Json(#[from] serde_json::Error),
}

impl From<DriveRunError> for DriveFilesError {
    fn from(source: DriveRunError) -> Self {
        DriveFilesError::Drive {
            name: String::new(),
            source,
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

/// Drives `sc` along its route at `step_m` over virgin ground and writes `route.csv` (the
/// column table of frames.csv) and `route.json` (an array of the records) into `dir`.
pub fn write_drive(sc: &Scenario, step_m: f64, dir: &Path) -> Result<DriveFiles, DriveFilesError> {
    std::fs::create_dir_all(dir).map_err(super::io_err(dir))?;
    let mut csv = StreamedFile::create(dir.join("route.csv"))?;
    let mut json = StreamedFile::create(dir.join("route.json"))?;
    let mut columns = CsvColumns::new();
    json.write(b"[\n")?;
    let mut ruts = drive::virgin_ground().map_err(|source| DriveFilesError::Drive {
        name: sc.name.clone(),
        source,
    })?;
    let mut first = true;
    let summary = drive::drive_scenario(sc, step_m, &mut ruts, |rec| {
        ensure_finite(rec)?;
        csv.write(columns.lines(&rec.csv_row())?.as_bytes())?;
        if !first {
            json.write(b",\n")?;
        }
        first = false;
        json.write(serde_json::to_string(rec)?.as_bytes())?;
        Ok::<(), DriveFilesError>(())
    })
    .map_err(|e| match e {
        DriveFilesError::Drive { source, .. } => DriveFilesError::Drive {
            name: sc.name.clone(),
            source,
        },
        other => other,
    })?;
    json.write(b"\n]\n")?;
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
        let e = write_drive(&sc, 0.1, dir.path()).expect_err("no route");
        assert!(e.to_string().contains("no [route]"), "{e}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "files left behind: {left:?}");
    }
}
