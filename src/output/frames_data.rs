//! `frames.csv` and `frames.json`: every frame's time, pose, per-wheel results, margins,
//! warnings and the safety events that fire at that frame ([`crate::events`]), straight from
//! the solver's [`PoseResult`]. In `frames.csv` the events are their kinds joined by `|`.
//! Both are streamed to temporary files (memory stays flat however long the video) and
//! renamed into place by [`FrameData::finish`].

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{io_err, temp_path, OutputError};
use crate::events::{Event, EventKind};
use crate::physics::{PoseResult, WheelResult};

#[derive(Debug, Clone, Serialize)]
pub struct WheelRecord {
    pub id: &'static str,
    pub normal_load_n: f64,
    pub in_contact: bool,
    pub mode_used: &'static str,
    pub mode_predicted: &'static str,
    pub deflection_m: f64,
    pub sinkage_m: f64,
    pub contact_width_m: f64,
    pub contact_length_m: f64,
    pub ground_pressure_pa: f64,
    pub rolling_resistance_n: f64,
    pub rolling_resistance_coefficient: f64,
    pub immobilised: bool,
}

impl From<&WheelResult> for WheelRecord {
    fn from(w: &WheelResult) -> Self {
        let t = &w.tire;
        Self {
            id: w.id.name(),
            normal_load_n: w.normal_load_n,
            in_contact: w.in_contact,
            mode_used: t.mode_used.name(),
            mode_predicted: t.mode_predicted.name(),
            deflection_m: t.deflection_m,
            sinkage_m: t.sinkage_m,
            contact_width_m: t.contact_width_m,
            contact_length_m: t.contact_length_m,
            ground_pressure_pa: t.ground_pressure_pa,
            rolling_resistance_n: t.rolling_resistance_n,
            rolling_resistance_coefficient: t.rolling_resistance_coefficient,
            immobilised: t.immobilised,
        }
    }
}

/// One frame, as written.
#[derive(Debug, Clone, Serialize)]
pub struct FrameRecord {
    pub frame: usize,
    pub time_s: f64,
    pub theta1_deg: f64,
    pub theta2_deg: f64,
    pub theta3_deg: f64,
    pub theta4_deg: f64,
    pub ext_m: f64,
    pub wheels: Vec<WheelRecord>,
    pub cog_in_truck_m: [f64; 3],
    pub weight_point_in_truck_m: [f64; 2],
    pub stability_margin_m: f64,
    pub tipping_edge: String,
    pub moment_ratio: Option<f64>,
    pub rollover: bool,
    pub longitudinal_margin: Option<f64>,
    pub lateral_margin: Option<f64>,
    pub total_rolling_resistance_n: f64,
    pub warnings: Vec<String>,
    /// The events that fire at this frame.
    pub events: Vec<EventRecord>,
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
        let p = &r.pose;
        Self {
            frame,
            time_s,
            theta1_deg: p.theta1_rad.to_degrees(),
            theta2_deg: p.theta2_rad.to_degrees(),
            theta3_deg: p.theta3_rad.to_degrees(),
            theta4_deg: p.theta4_rad.to_degrees(),
            ext_m: p.ext_m,
            wheels: r.wheels.iter().map(WheelRecord::from).collect(),
            cog_in_truck_m: r.cog_in_truck.to_array(),
            weight_point_in_truck_m: r.weight_point_in_truck.to_array(),
            stability_margin_m: r.stability.margin_m,
            tipping_edge: r.stability.tipping_edge.describe(),
            moment_ratio: r.stability.moment_ratio,
            rollover: r.rollover,
            longitudinal_margin: r.longitudinal_margin,
            lateral_margin: r.lateral_margin,
            total_rolling_resistance_n: r.total_rolling_resistance_n,
            warnings: r.warnings.iter().map(ToString::to_string).collect(),
            events: Vec::new(),
        }
    }

    pub fn with_events(mut self, events: &[Event]) -> Self {
        self.events = events.iter().cloned().map(EventRecord::from).collect();
        self
    }
}

const WHEEL_COLUMNS: [&str; 11] = [
    "load_n",
    "in_contact",
    "mode",
    "deflection_m",
    "sinkage_m",
    "contact_width_m",
    "contact_length_m",
    "ground_pressure_pa",
    "rolling_resistance_n",
    "f",
    "immobilised",
];

fn csv_header() -> String {
    let mut cols: Vec<String> = [
        "frame",
        "time_s",
        "theta1_deg",
        "theta2_deg",
        "theta3_deg",
        "theta4_deg",
        "ext_m",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for w in crate::physics::WheelId::ALL {
        cols.extend(WHEEL_COLUMNS.iter().map(|c| format!("{}_{c}", w.name())));
    }
    cols.extend(
        [
            "cog_x_m",
            "cog_y_m",
            "cog_z_m",
            "stability_margin_m",
            "tipping_edge",
            "moment_ratio",
            "rollover",
            "longitudinal_margin",
            "lateral_margin",
            "total_rolling_resistance_n",
            "warnings",
            "events",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    cols.join(",")
}

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

fn csv_row(r: &FrameRecord) -> String {
    let mut cells = vec![
        r.frame.to_string(),
        r.time_s.to_string(),
        r.theta1_deg.to_string(),
        r.theta2_deg.to_string(),
        r.theta3_deg.to_string(),
        r.theta4_deg.to_string(),
        r.ext_m.to_string(),
    ];
    for w in &r.wheels {
        cells.extend([
            w.normal_load_n.to_string(),
            w.in_contact.to_string(),
            w.mode_used.to_string(),
            w.deflection_m.to_string(),
            w.sinkage_m.to_string(),
            w.contact_width_m.to_string(),
            w.contact_length_m.to_string(),
            w.ground_pressure_pa.to_string(),
            w.rolling_resistance_n.to_string(),
            w.rolling_resistance_coefficient.to_string(),
            w.immobilised.to_string(),
        ]);
    }
    cells.extend([
        r.cog_in_truck_m[0].to_string(),
        r.cog_in_truck_m[1].to_string(),
        r.cog_in_truck_m[2].to_string(),
        r.stability_margin_m.to_string(),
        quote(&r.tipping_edge),
        opt(r.moment_ratio),
        r.rollover.to_string(),
        opt(r.longitudinal_margin),
        opt(r.lateral_margin),
        r.total_rolling_resistance_n.to_string(),
        quote(&r.warnings.join(" | ")),
        quote(
            &r.events
                .iter()
                .map(|e| kind_name(e.event.kind))
                .collect::<Vec<_>>()
                .join("|"),
        ),
    ]);
    cells.join(",")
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
    json: Stream,
    rows: usize,
}

impl FrameData {
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        let mut csv = Stream::create(dir.join("frames.csv"))?;
        csv.write(&csv_header())?;
        csv.write("\n")?;
        let mut json = Stream::create(dir.join("frames.json"))?;
        json.write("[\n")?;
        Ok(Self { csv, json, rows: 0 })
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
        self.csv.write(&csv_row(r))?;
        self.csv.write("\n")?;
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
        bad.wheels[2].sinkage_m = f64::NAN;
        let e = data.push(&bad).unwrap_err().to_string();
        assert!(e.contains("[1].wheels[2].sinkage_m"), "{e}");
        assert!(e.contains("frames.json"), "{e}");
        drop(data);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn header_names_every_column_once_per_wheel() {
        let header = csv_header();
        let n = header.split(',').count();
        assert_eq!(n, 7 + 4 * WHEEL_COLUMNS.len() + 12);
        assert!(header.ends_with(",warnings,events"));
        assert!(header.contains("rear_right_rolling_resistance_n"));
    }
}
