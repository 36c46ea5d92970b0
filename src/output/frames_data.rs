//! `frames.csv` and `frames.json`: every frame's time, pose, per-wheel results, margins,
//! warnings and the safety events that fire at that frame ([`crate::events`]), straight from
//! the solver's [`PoseResult`]. A frame is `{ frame, time_s, <solve --json's record>, events }`
//! ([`FrameRecord`], [`SolveRecord`] flattened): one vocabulary with `solve --json`.
//! `frames.csv` is the same record through the column table of [`super::columns`]
//! (`pose_theta1_deg`, `front_left_normal_load_n`, `cog_x_m`, ...), its header from the first
//! frame; the events there are their kinds joined by `|`.
//! Both are streamed to temporary files (memory stays flat however long the video) and
//! renamed into place by [`FrameData::finish`].

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::columns::CsvColumns;
use super::{io_err, temp_path, OutputError};
use crate::events::{Event, EventKind};
use crate::physics::PoseResult;
use crate::report::SolveRecord;

/// One frame, as written to `frames.json`: its index and time, then exactly the keys of
/// `solve --json` ([`SolveRecord`], flattened), then the events that fire at this frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameRecord {
    pub frame: usize,
    pub time_s: f64,
    #[serde(flatten)]
    pub solve: SolveRecord,
    /// The events that fire at this frame.
    pub events: Vec<EventRecord>,
}

/// One frame as a `frames.csv` row: the same keys as [`FrameRecord`], the events as their
/// kinds (joined by `|` in the cell, by the rule of [`super::columns`]).
#[derive(Serialize)]
struct CsvFrame<'a> {
    frame: usize,
    time_s: f64,
    #[serde(flatten)]
    solve: &'a SolveRecord,
    events: Vec<String>,
}

impl<'a> From<&'a FrameRecord> for CsvFrame<'a> {
    fn from(r: &'a FrameRecord) -> Self {
        Self {
            frame: r.frame,
            time_s: r.time_s,
            solve: &r.solve,
            events: r.events.iter().map(|e| kind_name(e.event.kind)).collect(),
        }
    }
}

/// An event as written to `frames.json` and `events.json`: the detector's fields and whether
/// it is a hazard ([`EventKind::is_hazard`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventRecord {
    #[serde(flatten)]
    pub event: Event,
    pub hazard: bool,
}

impl From<Event> for EventRecord {
    fn from(event: Event) -> Self {
        let hazard = event.kind.is_hazard();
        Self { event, hazard }
    }
}

/// An event kind as it is serialised (`lift_off`, `rollover`, ...).
pub fn kind_name(kind: EventKind) -> String {
    serde_json::to_value(kind)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

impl FrameRecord {
    pub fn new(frame: usize, time_s: f64, r: &PoseResult) -> Self {
        Self {
            frame,
            time_s,
            solve: SolveRecord::from(r),
            events: Vec::new(),
        }
    }

    pub fn with_events(mut self, events: &[Event]) -> Self {
        self.events = events.iter().cloned().map(EventRecord::from).collect();
        self
    }
}

struct Stream {
    path: PathBuf,
    tmp: PathBuf,
    out: BufWriter<File>,
}

impl Stream {
    fn create(path: PathBuf) -> Result<Self, OutputError> {
        let tmp = temp_path(&path);
        let f = File::create(&tmp).map_err(io_err(&tmp))?;
        Ok(Self {
            path,
            tmp,
            out: BufWriter::new(f),
        })
    }

    fn write(&mut self, s: &str) -> Result<(), OutputError> {
        self.out.write_all(s.as_bytes()).map_err(io_err(&self.tmp))
    }

    /// Flush, fsync, rename: the rule of [`super::write_atomic`], for a streamed file.
    fn finish(mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(io_err(&self.tmp))?;
        self.out.get_ref().sync_data().map_err(io_err(&self.tmp))?;
        std::fs::rename(&self.tmp, &self.path).map_err(io_err(&self.path))
    }
}

/// The two per-frame files being written.
pub struct FrameData {
    csv: Stream,
    columns: CsvColumns,
    json: Stream,
    rows: usize,
}

impl FrameData {
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        let csv = Stream::create(dir.join("frames.csv"))?;
        let mut json = Stream::create(dir.join("frames.json"))?;
        json.write("[\n")?;
        Ok(Self {
            csv,
            columns: CsvColumns::new(),
            json,
            rows: 0,
        })
    }

    /// Appends one frame to both files; a non-finite number in it is refused, named by its key
    /// path in `frames.json` (`[12].wheels[3].sinkage_m`), and nothing of the frame is written.
    pub fn push(&mut self, r: &FrameRecord) -> Result<(), OutputError> {
        crate::report::ensure_finite(r).map_err(|mut source| {
            source.path = format!("[{}].{}", self.rows, source.path);
            OutputError::NonFinite {
                path: self.json.path.clone(),
                source,
            }
        })?;
        // The header comes with the first row; a later row with other columns is refused.
        let lines = self.columns.lines(&CsvFrame::from(r)).map_err(|e| {
            let source = std::io::Error::new(std::io::ErrorKind::InvalidData, e);
            io_err(&self.csv.path)(source)
        })?;
        self.csv.write(&lines)?;
        if self.rows > 0 {
            self.json.write(",\n")?;
        }
        // Serialising plain numbers and strings cannot fail; every number is finite (above).
        let j = serde_json::to_string(r).unwrap_or_else(|_| "null".into());
        self.json.write(&j)?;
        self.rows += 1;
        Ok(())
    }

    pub fn finish(mut self) -> Result<(), OutputError> {
        self.json.write("\n]\n")?;
        self.csv.finish()?;
        self.json.finish()
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        // Unfinished (an error elsewhere): no partial file stays behind. After a finished
        // rename the temporary name no longer exists and this does nothing.
        let _ = std::fs::remove_file(&self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_in_a_frame_is_refused_with_its_key_path_and_nothing_is_left() {
        let m = crate::scenario::load("paper-fig4", &[]).unwrap();
        let r = crate::physics::solve_pose(&m.machine, &m.pose).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut data = FrameData::create(dir.path()).unwrap();
        data.push(&FrameRecord::new(0, 0.0, &r)).unwrap();
        let mut bad = FrameRecord::new(1, 0.1, &r);
        bad.solve.wheels[2].sinkage_m = f64::NAN;
        let e = data.push(&bad).unwrap_err().to_string();
        assert!(e.contains("[1].wheels[2].sinkage_m"), "{e}");
        assert!(e.contains("frames.json"), "{e}");
        drop(data);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn csv_header_is_the_flattened_frame_once_and_rows_follow_it() {
        let m = crate::scenario::load("paper-fig4", &[]).unwrap();
        let r = crate::physics::solve_pose(&m.machine, &m.pose).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut data = FrameData::create(dir.path()).unwrap();
        for i in 0..3 {
            data.push(&FrameRecord::new(i, i as f64 * 0.5, &r)).unwrap();
        }
        data.finish().unwrap();
        let csv = std::fs::read_to_string(dir.path().join("frames.csv")).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 4, "one header, three rows");
        let header = lines[0];
        assert!(
            header.starts_with("frame,time_s,pose_theta1_deg,"),
            "{header}"
        );
        assert!(header.ends_with(",warnings,events"), "{header}");
        for col in [
            "rear_right_rolling_resistance_n",
            "front_left_normal_load_n",
            "stability_moment_ratio",
            "cog_z_m",
            "weight_point_y_m",
        ] {
            assert_eq!(header.split(',').filter(|c| *c == col).count(), 1, "{col}");
        }
        assert!(lines[2].starts_with("1,0.5,"), "{}", lines[2]);
    }
}
