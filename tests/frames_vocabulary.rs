//! One output vocabulary: a `frames.json` frame is `{ frame, time_s, <solve --json>, events }`
//! with exactly `solve --json`'s keys, and `frames.csv`'s header is those keys flattened by the
//! column rules (docs/rendering.md). Fed straight from the library (no rendering).

mod cli_support;

use std::collections::BTreeSet;

use boomsim::output::frames_data::{FrameData, FrameRecord};
use serde_json::Value;

/// Every key path of `v` (`pose.theta1_deg`, `wheels[].normal_load_n`, `cog_m[]`).
fn key_paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(p.clone());
                key_paths(x, &p, out);
            }
        }
        Value::Array(items) => {
            for x in items {
                key_paths(x, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

/// The columns `solve --json`'s record gives by the documented rules, worked out here from
/// the JSON itself: nested keys joined by `_`, wheels by their name, vectors by axis before
/// the unit, lists of strings in one cell.
fn expected_columns(solve: &Value) -> BTreeSet<String> {
    let mut cols = BTreeSet::new();
    for (k, v) in solve.as_object().unwrap() {
        match (k.as_str(), v) {
            ("wheels", Value::Array(ws)) => {
                for w in ws {
                    let name = w["name"].as_str().unwrap();
                    for key in w.as_object().unwrap().keys().filter(|k| *k != "name") {
                        cols.insert(format!("{name}_{key}"));
                    }
                }
            }
            (_, Value::Object(m)) => {
                for key in m.keys() {
                    cols.insert(format!("{k}_{key}"));
                }
            }
            (_, Value::Array(xs)) if !xs.is_empty() && xs.iter().all(Value::is_number) => {
                // The unit is the last word, or a rate's `a_per_b` (docs/figures.md).
                let (stem, unit) = match k.split_once("_per_") {
                    Some((before, after)) => {
                        let (stem, first) = before.rsplit_once('_').unwrap();
                        (stem.to_string(), format!("{first}_per_{after}"))
                    }
                    None => {
                        let (stem, unit) = k.rsplit_once('_').unwrap();
                        (stem.to_string(), unit.to_string())
                    }
                };
                for axis in ["x", "y", "z"].iter().take(xs.len()) {
                    cols.insert(format!("{stem}_{axis}_{unit}"));
                }
            }
            _ => {
                cols.insert(k.clone());
            }
        }
    }
    cols
}

/// One CSV line's cells, honouring double quotes.
fn cells(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

#[test]
fn frames_json_and_csv_speak_solve_json_s_vocabulary() {
    // A pose on a side slope, so that the side-force margin and the moment ratio are numbers.
    let set = "ground.side_tilt_deg=8";
    let mut solve = cli_support::json(&["solve", "paper-fig4", "--set", set, "--json"]);
    // `solve`'s own analysis of the pose (docs/json.md): not a quantity of the pose's solve,
    // so frames do not carry it (`figure swing-limit` maps it).
    let swing = solve
        .as_object_mut()
        .unwrap()
        .remove("max_safe_swing_rate_deg_s");
    assert!(swing.is_some_and(|v| v.is_number() || v.is_null()));
    let sc = boomsim::scenario::load("paper-fig4", &[set.to_string()]).unwrap();
    let r = boomsim::physics::solve_pose(&sc.machine, &sc.pose).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let mut data = FrameData::create(dir.path()).unwrap();
    data.push(&FrameRecord::new(0, 0.0, &r)).unwrap();
    data.push(&FrameRecord::new(1, 0.04, &r)).unwrap();
    data.finish().unwrap();

    // frames.json: each frame minus frame/time_s/events is `solve --json`, keys and values.
    let text = std::fs::read_to_string(dir.path().join("frames.json")).unwrap();
    let frames: Value = serde_json::from_str(&text).unwrap();
    let frames = frames.as_array().unwrap();
    assert_eq!(frames.len(), 2);
    let mut frame = frames[1].as_object().unwrap().clone();
    assert_eq!(frame.remove("frame"), Some(Value::from(1)));
    assert_eq!(frame.remove("time_s"), Some(Value::from(0.04)));
    assert_eq!(frame.remove("events"), Some(Value::Array(Vec::new())));
    let frame = Value::Object(frame);
    let (mut got, mut want) = (BTreeSet::new(), BTreeSet::new());
    key_paths(&frame, "", &mut got);
    key_paths(&solve, "", &mut want);
    assert_eq!(got, want, "frames.json's keys against solve --json's");
    for gone in [
        "moment_ratio",
        "cog_in_truck_m",
        "wheels[].id",
        "wheels[].mode",
    ] {
        assert!(!got.contains(gone), "old key `{gone}` in frames.json");
    }
    assert_eq!(frame, solve, "the same pose gives the same record");

    // frames.csv: the header is those keys flattened, once; rows follow it.
    let csv = std::fs::read_to_string(dir.path().join("frames.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    let header: Vec<&str> = lines[0].split(',').collect();
    let unique: BTreeSet<String> = header.iter().map(|c| c.to_string()).collect();
    assert_eq!(
        unique.len(),
        header.len(),
        "a repeated column: {}",
        lines[0]
    );
    let mut want = expected_columns(&solve);
    want.extend(["frame", "time_s", "events"].map(String::from));
    assert_eq!(
        unique, want,
        "frames.csv's header against the flattened keys"
    );
    assert_eq!(header[..3], ["frame", "time_s", "pose_theta1_deg"]);
    assert_eq!(header.last(), Some(&"events"));

    let row = cells(lines[2]);
    assert_eq!(row.len(), header.len());
    let cell = |name: &str| row[header.iter().position(|c| *c == name).unwrap()].clone();
    let wheels = solve["wheels"].as_array().unwrap();
    for w in wheels {
        let name = w["name"].as_str().unwrap();
        let load: f64 = cell(&format!("{name}_normal_load_n")).parse().unwrap();
        assert_eq!(Some(load), w["normal_load_n"].as_f64(), "{name}");
        assert_eq!(cell(&format!("{name}_mode_used")), w["mode_used"]);
    }
    let ratio: f64 = cell("stability_moment_ratio").parse().unwrap();
    assert_eq!(Some(ratio), solve["stability_moment_ratio"].as_f64());
    let cog_z: f64 = cell("cog_z_m").parse().unwrap();
    assert_eq!(Some(cog_z), solve["cog_m"][2].as_f64());
    assert_eq!(cell("rollover"), solve["rollover"].to_string());

    // The margins figure reads this file by the same names.
    let s = boomsim::output::figure::margins::parse_frames("frames.csv", &csv).unwrap();
    assert_eq!(s.time_s, vec![0.0, 0.04]);
    let moment = s.ratios[2]
        .as_ref()
        .expect("the moment ratio column is read");
    assert_eq!(moment[1], Some(ratio));
    assert!(s.stability_margin_m.is_some() && s.rollover.is_some());
}
