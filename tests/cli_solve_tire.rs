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
    assert!(lines[0].starts_with("name,normal_load_n,"));
    assert_eq!(lines.len(), 1 + 3, "9, 16, 23 kN");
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
