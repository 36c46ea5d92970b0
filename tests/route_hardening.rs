//! Routes against a hostile user (issue 20: items 1, 5, 6, 11, 12): work bounds counted before
//! any work, the record interval apart from the solve step (events and extremes caught at every
//! step), the outputs checked first, a scenario never overwritten by its own drive, the
//! temporary files of killed runs removed, and a footing beyond the model's attitude refused at
//! its route distance.

mod cli_support;

use std::path::Path;

use cli_support::boomsim;

const RIGHT_OF_WAY: &str = include_str!("../assets/scenarios/right-of-way.toml");
const PAPER: &str = include_str!("../assets/scenarios/paper-fig4.toml");
const WAYPOINTS: &str = "waypoints_m = [[0.0, 10.0], [13.0, 10.0], [13.0, 40.0], [26.0, 40.0], [30.0, 26.0], [42.0, 23.8]]";

/// The right-of-way preset with its waypoints line replaced, written to `dir/name`.
fn right_of_way_with(dir: &Path, name: &str, waypoints: &str) -> String {
    assert!(RIGHT_OF_WAY.contains(WAYPOINTS));
    let path = dir.join(name);
    std::fs::write(&path, RIGHT_OF_WAY.replace(WAYPOINTS, waypoints)).unwrap();
    path.display().to_string()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &std::process::Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

/// A route of 1e7 m at the default 1 cm step is 1e9 steps: `drive`, `solve --at-m` and
/// `figure route` refuse it at once with the count, the limit and the flags, and write nothing.
#[test]
fn a_huge_route_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let sc = right_of_way_with(
        dir.path(),
        "long.toml",
        "waypoints_m = [[0.0, 10.0], [1e7, 10.0]]",
    );
    // The scenario itself is legal.
    ok(&boomsim(&["solve", &sc]));
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for args in [
        vec!["drive", &sc, "--out", out],
        vec!["solve", &sc, "--at-m", "9e6"],
        vec!["figure", "route", &sc, "--out", out],
    ] {
        let run = boomsim(&args);
        assert!(!run.status.success(), "{args:?}");
        let e = stderr(&run);
        assert!(
            e.contains("steps of 0.01 m, above the limit of 10000000 steps")
                && e.contains("--step-m")
                && e.contains("--max-steps"),
            "{args:?}: {e}"
        );
        assert_eq!(e.matches("above the limit").count(), 1, "said once: {e}");
    }
    assert!(
        stderr(&boomsim(&["drive", &sc, "--out", out])).contains("1000000001 steps"),
        "the count"
    );
    assert!(!Path::new(out).join("route.csv").exists());
    // A lower limit refuses an ordinary drive the same way; the suggested step fits it.
    let e = stderr(&boomsim(&[
        "drive",
        "right-of-way",
        "--max-steps",
        "100",
        "--out",
        out,
    ]));
    assert!(
        e.contains("7796 steps") && e.contains("a step of 0.788 m or more fits"),
        "{e}"
    );
    ok(&boomsim(&[
        "drive",
        "right-of-way",
        "--max-steps",
        "100",
        "--step-m",
        "0.788",
        "--out",
        out,
    ]));
}

/// The rut field stops at its tile limit, naming the route distance and the flag.
#[test]
fn a_rut_field_over_its_tile_limit_stops_the_drive_at_a_distance() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let run = boomsim(&[
        "drive",
        "right-of-way",
        "--step-m",
        "0.1",
        "--max-rut-tiles",
        "40",
        "--out",
        out,
    ]);
    assert!(!run.status.success());
    let e = stderr(&run);
    assert!(
        e.contains("at route distance")
            && e.contains("more than 40 tiles")
            && e.contains("--max-rut-tiles"),
        "{e}"
    );
    assert!(!dir.path().join("route.csv").exists(), "no partial output");
    // The default limit holds the preset.
    ok(&boomsim(&[
        "drive",
        "right-of-way",
        "--step-m",
        "0.1",
        "--out",
        out,
    ]));
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A column of a CSV file as numbers.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = header.iter().position(|c| *c == name).unwrap();
    lines
        .map(|l| l.split(',').nth(at).unwrap().parse().unwrap())
        .collect()
}

/// The steps between rows are solved: the summary's extremes and the events are the same at
/// a 20 m record interval as with every step (0.1 m) a row, and are the extremes of the every-step
/// table.
#[test]
fn events_and_extremes_are_caught_at_every_step_whatever_the_record_interval() {
    let dir = tempfile::tempdir().unwrap();
    let (all, sparse) = (dir.path().join("all"), dir.path().join("sparse"));
    for (out, every) in [(&all, "0.1"), (&sparse, "20")] {
        ok(&boomsim(&[
            "drive",
            "right-of-way",
            "--step-m",
            "0.1",
            "--record-every-m",
            every,
            "--out",
            out.to_str().unwrap(),
        ]));
    }
    let (a, s) = (
        read_json(&all.join("route.json")),
        read_json(&sparse.join("route.json")),
    );
    assert_eq!(a["events"], s["events"]);
    assert_eq!(a["events"].as_array().unwrap().len(), 2, "{}", a["events"]);
    let (mut sa, mut ss) = (a["summary"].clone(), s["summary"].clone());
    assert_eq!(sa["rows"], sa["steps"]);
    let steps = ss["steps"].as_u64().unwrap() as usize;
    let length_m = ss["route_length_m"].as_f64().unwrap();
    // 0, 20, 40, 60 m and the end.
    assert_eq!(ss["rows"], 5);
    assert_eq!(ss["record_every_m"], 20.0);
    for s in [&mut sa, &mut ss] {
        let o = s.as_object_mut().unwrap();
        o.remove("rows");
        o.remove("record_every_m");
    }
    assert_eq!(sa, ss, "the same summary");
    let every = std::fs::read_to_string(all.join("route.csv")).unwrap();
    let rx = column(&every, "total_rolling_resistance_n");
    assert_eq!(rx.len(), steps);
    let max_rx = rx.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(ss["max_total_rolling_resistance_n"]["value"], max_rx);
    let margin = column(&every, "stability_margin_m");
    let low = margin.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(ss["lowest_stability_margin_m"]["value"], low);
    let few = std::fs::read_to_string(sparse.join("route.csv")).unwrap();
    assert_eq!(
        column(&few, "route_distance_m"),
        vec![0.0, 20.0, 40.0, 60.0, length_m]
    );
    // A row's events are those since the row before: both events are in the 40 m row.
    let events: Vec<String> = few
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().trim_matches('"').to_string())
        .collect();
    assert_eq!(
        events,
        [
            "",
            "",
            "longitudinal_mobility_lost|longitudinal_mobility_regained",
            "",
            ""
        ]
    );
    // An interval of 0 is refused.
    let e = stderr(&boomsim(&[
        "drive",
        "right-of-way",
        "--record-every-m",
        "0",
    ]));
    assert!(e.contains("--record-every-m 0 m"), "{e}");
}

/// `drive` removes the temporary files of dead runs from its folder, and keeps a live run's.
#[test]
fn drive_removes_the_partial_files_of_killed_runs() {
    let dir = tempfile::tempdir().unwrap();
    let dead = dir.path().join(".route.csv.2147483646.partial");
    let live = dir
        .path()
        .join(format!(".route.json.{}.partial", std::process::id()));
    let other = dir.path().join("notes.partial");
    for p in [&dead, &live, &other] {
        std::fs::write(p, "x").unwrap();
    }
    ok(&boomsim(&[
        "drive",
        "right-of-way",
        "--step-m",
        "0.5",
        "--out",
        dir.path().to_str().unwrap(),
    ]));
    assert!(!dead.exists(), "a dead run's file is removed");
    assert!(
        live.exists() && other.exists(),
        "a live run's and other files stay"
    );
}

/// Every output is checked before the drive: `route.json` a folder fails at once, saying so
/// once, and leaves no `route.csv`.
#[test]
fn drive_checks_its_outputs_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("route.json")).unwrap();
    let run = boomsim(&[
        "drive",
        "right-of-way",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let e = stderr(&run);
    assert!(e.contains("route.json is a directory"), "{e}");
    assert_eq!(e.matches("is a directory").count(), 1, "{e}");
    assert!(!dir.path().join("route.csv").exists());
    assert!(
        run.stdout.is_empty(),
        "no drive: {}",
        String::from_utf8_lossy(&run.stdout)
    );
}

/// A scenario saved as `route.csv` in the output folder is not replaced by its own drive,
/// however the path is spelt.
#[test]
fn drive_refuses_to_overwrite_its_own_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let sc = right_of_way_with(dir.path(), "route.csv", WAYPOINTS);
    for out in [
        dir.path().to_path_buf(),
        dir.path()
            .join(".")
            .join("..")
            .join(dir.path().file_name().unwrap()),
    ] {
        let run = boomsim(&["drive", &sc, "--out", out.to_str().unwrap()]);
        assert!(!run.status.success());
        let e = stderr(&run);
        assert!(e.contains("is the scenario file being driven"), "{e}");
    }
    assert_eq!(
        std::fs::read_to_string(&sc).unwrap(),
        RIGHT_OF_WAY,
        "the scenario is untouched"
    );
    assert!(!dir.path().join("route.json").exists());
}

/// Two legal planes (100 % up to the east and to the north) tilt a truck driving south-east
/// 54.7 deg to its side: refused at the route distance, beyond the model's 45 deg.
#[test]
fn a_footing_beyond_the_models_attitude_is_refused_at_its_distance() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("steep.toml");
    let plane = |heading: f64| {
        format!("[[terrain.features]]\nkind = \"plane\"\nheading_deg = {heading:.1}\ngrade_percent = 100.0\n")
    };
    std::fs::write(
        &sc,
        format!(
            "{PAPER}\n{}{}\n[route]\nwaypoints_m = [[0.0, 0.0], [10.0, -10.0]]\nspeed_m_per_s = 1.0\n",
            plane(0.0),
            plane(90.0)
        ),
    )
    .unwrap();
    let sc = sc.to_str().unwrap();
    let out = dir.path().join("out");
    for args in [
        vec!["drive", sc, "--out", out.to_str().unwrap()],
        vec!["solve", sc, "--at-m", "5"],
    ] {
        let run = boomsim(&args);
        assert!(!run.status.success(), "{args:?}");
        let e = stderr(&run);
        assert!(
            e.contains("route at 0.00 m: roll -54.7 deg exceeds the model's 45 deg"),
            "{args:?}: {e}"
        );
        assert_eq!(e.matches("exceeds").count(), 1, "{e}");
    }
}

/// Route geometry is refused when the scenario loads: `solve FILE` fails too, at the waypoint's
/// line, once, and `drive` says the same.
#[test]
fn route_geometry_is_refused_when_the_scenario_loads() {
    let dir = tempfile::tempdir().unwrap();
    let sc = right_of_way_with(
        dir.path(),
        "u.toml",
        "waypoints_m = [[0.0, 10.0], [13.0, 10.0], [5.0, 10.0]]",
    );
    let line = RIGHT_OF_WAY
        .lines()
        .position(|l| l.starts_with("waypoints_m"))
        .unwrap()
        + 1;
    for cmd in ["solve", "drive"] {
        let run = boomsim(&[cmd, &sc]);
        assert!(!run.status.success(), "{cmd}");
        let e = stderr(&run);
        let head = format!("{sc}:{line}: field `route.waypoints_m[1]`");
        assert!(e.contains(&head) && e.contains("U-turn"), "{cmd}: {e}");
        assert_eq!(e.matches("U-turn").count(), 1, "said once: {e}");
    }
}
