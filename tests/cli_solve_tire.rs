//! The `solve` and `tire` commands as a user runs them: keys, units, exit codes.

mod cli_support;
use cli_support::{boomsim, json};

const WHEEL_KEYS: &[&str] = &[
    "name",
    "normal_load_n",
    "in_contact",
    "mode_predicted",
    "mode_used",
    "deflection_m",
    "contact_width_m",
    "contact_length_m",
    "ground_pressure_pa",
    "sinkage_m",
    "compaction_resistance_n",
    "flexing_resistance_n",
    "bulldozing_resistance_n",
    "rolling_resistance_n",
    "rolling_resistance_coefficient",
];

#[test]
fn solve_json_has_the_documented_keys_and_agrees_with_the_library() {
    let v = json(&[
        "solve",
        "paper-fig4",
        "--json",
        "--set",
        "pose.theta1_deg=90",
    ]);
    for k in [
        "wheels",
        "total_rolling_resistance_n",
        "rollover",
        "stability_margin_m",
        "longitudinal_margin",
        "lateral_margin",
        "warnings",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    let wheels = v["wheels"].as_array().unwrap();
    let names: Vec<&str> = wheels.iter().map(|w| w["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["front_left", "front_right", "rear_left", "rear_right"]
    );
    for w in wheels {
        for k in WHEEL_KEYS {
            assert!(w.get(*k).is_some(), "wheel missing {k}");
        }
        assert!(["rigid", "elastic"].contains(&w["mode_used"].as_str().unwrap()));
    }
    // Same numbers as the library.
    let s = boomsim::scenario::load("paper-fig4", &["pose.theta1_deg=90".into()]).unwrap();
    let r = boomsim::physics::solve_pose(&s.machine, &s.pose).unwrap();
    let total = v["total_rolling_resistance_n"].as_f64().unwrap();
    assert!((total - r.total_rolling_resistance_n).abs() < 1e-9 * total);
    let fl = wheels[0]["normal_load_n"].as_f64().unwrap();
    assert!((fl - r.wheels[0].normal_load_n).abs() < 1e-9 * fl);
    // Boom over the left side: the left wheels carry more.
    assert!(wheels[0]["normal_load_n"].as_f64() > wheels[1]["normal_load_n"].as_f64());
    assert!(v["lateral_margin"].is_null(), "level ground: no side force");
}

#[test]
fn solve_table_is_readable() {
    let out = boomsim(&["solve", "paper-fig4"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "front_left",
        "rear_right",
        "total rolling resistance",
        "stability margin",
        "R_x N",
    ] {
        assert!(text.contains(needle), "missing {needle}:\n{text}");
    }
}

#[test]
fn tire_rows_follow_the_loads_and_match_the_model_md_values() {
    let v = json(&[
        "tire",
        "paper-fig4",
        "--tire",
        "front",
        "--loads-kn",
        "11,10,8",
        "--json",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let loads: Vec<f64> = rows
        .iter()
        .map(|r| r["normal_load_n"].as_f64().unwrap())
        .collect();
    assert_eq!(loads, [11e3, 10e3, 8e3]);
    assert_eq!(rows[0]["name"], "front");
    let rx = rows[0]["rolling_resistance_n"].as_f64().unwrap();
    assert!((rx - 1476.0).abs() < 1.5, "{rx}");
    for k in WHEEL_KEYS {
        assert!(rows[0].get(*k).is_some(), "row missing {k}");
    }
}

#[test]
fn tire_csv_has_a_header_and_one_row_per_load() {
    let out = boomsim(&[
        "tire",
        "paper-fig4",
        "--tire",
        "rear",
        "--loads-kn",
        "9:23:7",
        "--csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 3, "9, 16, 23 kN");
    // The columns are `tire --json`'s keys (serde_json sorts them), and the cells its values.
    let json = boomsim(&[
        "tire",
        "paper-fig4",
        "--tire",
        "rear",
        "--loads-kn",
        "9:23:7",
        "--json",
    ]);
    assert!(json.status.success());
    let rows: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let first = rows[0].as_object().unwrap();
    let keys: Vec<&str> = first.keys().map(String::as_str).collect();
    let mut columns: Vec<&str> = lines[0].split(',').collect();
    let cells: Vec<&str> = lines[1].split(',').collect();
    let column = |name: &str| columns.iter().position(|k| *k == name).unwrap();
    let at = column("rolling_resistance_n");
    assert_eq!(cells[column("name")], "\"rear\"");
    columns.sort_unstable();
    assert_eq!(columns, keys);
    let want = first["rolling_resistance_n"].as_f64().unwrap();
    assert_eq!(cells[at].parse::<f64>().unwrap(), want);
}

#[test]
fn bad_input_exits_non_zero_with_the_field_named() {
    let out = boomsim(&["solve", "paper-fig4", "--set", "soil.n=-1"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("soil.n") && err.contains("[0.05, 2]"), "{err}");
    let out = boomsim(&["tire", "paper-fig4", "--tire", "middle", "--loads-kn", "5"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("front") && err.contains("rear"), "{err}");
}

/// The warnings of `solve --json` as `(code, wheel, message)`.
fn warnings_of(v: &serde_json::Value) -> Vec<(String, Option<String>, String)> {
    v["warnings"]
        .as_array()
        .expect("warnings is a list")
        .iter()
        .map(|w| {
            let keys: Vec<&str> = w.as_object().unwrap().keys().map(|k| k.as_str()).collect();
            assert_eq!(keys.len(), 3, "{w}");
            (
                w["code"].as_str().expect("code is text").to_string(),
                w["wheel"].as_str().map(str::to_string),
                w["message"].as_str().expect("message is text").to_string(),
            )
        })
        .collect()
}

#[test]
fn solve_json_warnings_carry_a_code_the_wheel_and_the_message() {
    // The boom over the left side with a payload: one wheel lifts (300 kg) or the truck tips
    // (800 kg); the paper preset forces elastic mode where eq. 1 predicts rigid and has
    // bulldozing off.
    for payload in ["300", "800"] {
        let sets = [
            "pose.theta1_deg=90".to_string(),
            format!("boom.payload_kg={payload}"),
        ];
        let v = json(&[
            "solve",
            "paper-fig4",
            "--json",
            "--set",
            &sets[0],
            "--set",
            &sets[1],
        ]);
        let got = warnings_of(&v);
        let s = boomsim::scenario::load("paper-fig4", &sets).unwrap();
        let r = boomsim::physics::solve_pose(&s.machine, &s.pose).unwrap();
        let want: Vec<(String, Option<String>, String)> = r
            .warnings
            .iter()
            .map(|w| {
                (
                    w.code().to_string(),
                    w.wheel.map(|id| id.name().to_string()),
                    w.to_string(),
                )
            })
            .collect();
        assert_eq!(got, want, "payload {payload}");
        let codes: Vec<&str> = got.iter().map(|w| w.0.as_str()).collect();
        assert!(codes.contains(&"mode_forced"), "{codes:?}");
        assert!(codes.contains(&"bulldozing_ignored"), "{codes:?}");
        // Each tire warning names its wheel, in the field and at the head of the message.
        for (code, wheel, message) in &got {
            if code == "mode_forced" || code == "bulldozing_ignored" {
                let wheel = wheel.as_deref().expect("a tire warning has a wheel");
                assert!(
                    message.starts_with(&format!("{wheel}: tire `")),
                    "{message}"
                );
            }
        }
        let rollover: Vec<_> = got.iter().filter(|w| w.0 == "rollover").collect();
        let lifted: Vec<_> = got.iter().filter(|w| w.0 == "wheel_lifted_off").collect();
        if payload == "300" {
            assert_eq!(v["rollover"], false);
            assert!(rollover.is_empty(), "{got:?}");
            assert_eq!(lifted.len(), 1, "{got:?}");
            // Boom over the left: a right-hand wheel lifts.
            let wheel = lifted[0].1.as_deref().unwrap();
            assert!(wheel.ends_with("_right"), "{wheel}");
            assert!(
                lifted[0]
                    .2
                    .starts_with(&format!("{wheel} wheel lifted off (")),
                "{}",
                lifted[0].2
            );
        } else {
            assert_eq!(v["rollover"], true);
            assert_eq!(rollover.len(), 1, "{got:?}");
            assert_eq!(
                rollover[0].1, None,
                "a rollover is the pose's, not a wheel's"
            );
            assert!(
                rollover[0].2.starts_with("ROLLOVER: ") && rollover[0].2.contains("left side"),
                "{}",
                rollover[0].2
            );
        }
        // The table prints the same messages.
        let table = boomsim(&["solve", "paper-fig4", "--set", &sets[0], "--set", &sets[1]]);
        let text = String::from_utf8_lossy(&table.stdout);
        for (_, _, message) in &got {
            assert!(
                text.contains(&format!("  - {message}\n")),
                "{message}\n{text}"
            );
        }
    }
}

#[test]
fn tire_json_rows_carry_the_tires_warnings() {
    // The paper preset forces the front tire elastic; eq. 1 predicts rigid at these loads.
    let v = json(&[
        "tire",
        "paper-fig4",
        "--tire",
        "front",
        "--loads-kn",
        "11,14",
        "--json",
    ]);
    for row in v.as_array().unwrap() {
        let w = row["warnings"].as_array().expect("a warnings list per row");
        let forced = w
            .iter()
            .find(|w| w["code"] == "mode_forced")
            .unwrap_or_else(|| panic!("{row}"));
        assert!(forced["wheel"].is_null(), "{forced}");
        let kn = row["normal_load_n"].as_f64().unwrap() / 1e3;
        let m = forced["message"].as_str().unwrap();
        assert!(
            m.starts_with(&format!(
                "tire `front` at {kn:.1} kN: mode forced to elastic"
            )),
            "{m}"
        );
    }
}
