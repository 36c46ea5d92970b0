//! Figures: the CSV behind each figure is what the solver gives at the same points, the SVG
//! carries the series and the axis labels, the PNG is a real picture, bad ranges fail early.
//!
//! The machine is built by hand here (a truck of the reference study's size) so these tests do
//! not depend on the scenario presets. Set `BOOMSIM_KEEP_FIGURES=DIR` to keep the drawn files
//! for a person to look at.

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use boomsim::output::figure::{
    self, canvas,
    loads::{self, LoadsPlot},
    margins,
    range::{Grid, Sweep},
    reference,
    resistance::{self, ResistancePlot, SinkagePlot, TireCurves},
};
use boomsim::physics::{
    self, terra, Boom, DeflectionModel, Ground, Joint, Link, Machine, ModeSetting, ModelOptions,
    Pose, PoseLimits, PoseVar, ShapeKind, Solid, Tire, TireMode, Wheel, WheelId,
};
use glam::{DVec2, DVec3};

fn solid(name: &str, mass_kg: f64, com: DVec3, half: DVec3) -> Solid {
    Solid {
        name: name.into(),
        mass_kg,
        com,
        box_min: com - half,
        box_max: com + half,
        shape: ShapeKind::Box,
        color_rgb: [0.8, 0.8, 0.8],
    }
}

fn tire(name: &str, dual: bool, mode: ModeSetting) -> Tire {
    Tire {
        name: name.into(),
        diameter_m: 0.8128,
        single_section_width_m: 0.2261,
        section_height_m: 0.1575,
        inflation_pressure_pa: 524e3,
        carcass_pressure_pa: 0.0,
        k_e: 7.0,
        dual,
        mode,
        deflection: DeflectionModel::Wong,
        vertical_stiffness_n_per_m: 8e5,
    }
}

fn wheel(id: WheelId, x: f64, y: f64, tire: usize, driven: bool) -> Wheel {
    Wheel {
        id,
        contact_in_truck: DVec2::new(x, y),
        tire,
        suspension_stiffness_n_per_m: 3e5,
        unsprung_mass_kg: 150.0,
        driven,
    }
}

fn revolute(axis: DVec3, var: PoseVar) -> Joint {
    Joint::Revolute {
        axis,
        var,
        offset_rad: 0.0,
    }
}

/// A bucket truck of the reference study's size: 4.3 m wheelbase, a boom that reaches about
/// 9 m, heavy enough to lift a front wheel when it points sideways.
fn machine(mode: ModeSetting) -> Machine {
    let link = |joint, origin: DVec3, s: Solid, payload| Link {
        joint,
        origin_in_parent: origin,
        solid: s,
        carries_payload: payload,
    };
    Machine {
        wheels: [
            wheel(WheelId::FrontLeft, 4.3, 0.87, 0, false),
            wheel(WheelId::FrontRight, 4.3, -0.87, 0, false),
            wheel(WheelId::RearLeft, 0.0, 0.85, 1, true),
            wheel(WheelId::RearRight, 0.0, -0.85, 1, true),
        ],
        tires: vec![
            tire("front 225/70R19.5", false, mode),
            tire("rear 225/70R19.5 dual", true, mode),
        ],
        parts: vec![
            solid(
                "chassis and body",
                4300.0,
                DVec3::new(2.2, 0.0, 0.95),
                DVec3::new(2.6, 1.0, 0.5),
            ),
            solid(
                "cab",
                600.0,
                DVec3::new(4.6, 0.0, 1.6),
                DVec3::new(0.8, 1.0, 0.6),
            ),
        ],
        boom: Boom {
            mount_in_truck: DVec3::new(0.4, 0.0, 1.5),
            links: vec![
                link(
                    revolute(DVec3::Z, PoseVar::Theta1),
                    DVec3::ZERO,
                    solid(
                        "turntable",
                        350.0,
                        DVec3::new(0.0, 0.0, 0.2),
                        DVec3::splat(0.3),
                    ),
                    false,
                ),
                link(
                    revolute(DVec3::NEG_Y, PoseVar::Theta2),
                    DVec3::new(0.0, 0.0, 0.4),
                    solid(
                        "riser",
                        150.0,
                        DVec3::new(0.5, 0.0, 0.0),
                        DVec3::new(0.5, 0.1, 0.1),
                    ),
                    false,
                ),
                link(
                    revolute(DVec3::NEG_Y, PoseVar::Theta3),
                    DVec3::new(1.0, 0.0, 0.0),
                    solid(
                        "lower boom",
                        400.0,
                        DVec3::new(2.0, 0.0, 0.0),
                        DVec3::new(2.0, 0.12, 0.12),
                    ),
                    false,
                ),
                link(
                    Joint::Prismatic {
                        axis: DVec3::X,
                        var: PoseVar::Ext,
                    },
                    DVec3::new(0.5, 0.0, 0.0),
                    solid(
                        "upper boom",
                        250.0,
                        DVec3::new(2.0, 0.0, 0.0),
                        DVec3::new(2.0, 0.1, 0.1),
                    ),
                    false,
                ),
                link(
                    revolute(DVec3::NEG_Y, PoseVar::Theta4),
                    DVec3::new(4.0, 0.0, 0.0),
                    solid(
                        "bucket",
                        150.0,
                        DVec3::new(0.3, 0.0, -0.4),
                        DVec3::splat(0.35),
                    ),
                    true,
                ),
            ],
            payload_kg: 136.0,
            rated_platform_load_kg: 159.0,
            limits: PoseLimits {
                theta1_rad: [(-15f64).to_radians(), 370f64.to_radians()],
                theta2_rad: [15f64.to_radians(), 15f64.to_radians()],
                theta3_rad: [(-13.5f64).to_radians(), 80f64.to_radians()],
                theta4_rad: [0.0, 76f64.to_radians()],
                ext_m: [0.0, 3.683],
            },
        },
        ground_clearance_m: 0.22,
        soil: boomsim::physics::reference::medium_mineral_soil(),
        ground: Ground::default(),
        options: ModelOptions::default(),
    }
}

/// The Fig. 4 pose: boom fully extended, riser 15 deg, elevation and bucket at 0.
fn fig4_pose() -> Pose {
    Pose {
        theta1_rad: 0.0,
        theta2_rad: 15f64.to_radians(),
        theta3_rad: 0.0,
        theta4_rad: 0.0,
        ext_m: 3.683,
    }
}

fn keep_dir() -> Option<PathBuf> {
    std::env::var_os("BOOMSIM_KEEP_FIGURES").map(PathBuf::from)
}

fn out_dir(name: &str) -> (PathBuf, Option<tempfile::TempDir>) {
    match keep_dir() {
        Some(d) => (d, None),
        None => {
            let t = tempfile::tempdir().unwrap();
            (t.path().join(name), Some(t))
        }
    }
}

/// A figure's CSV read back through the column table's reader: the header and every row's
/// cells as text (quotes removed).
fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let t = boomsim::output::columns::ReadTable::parse("figure.csv", text).unwrap();
    let rows = t
        .rows()
        .iter()
        .map(|r| {
            (0..t.columns().len())
                .map(|i| t.text(r, i).to_string())
                .collect()
        })
        .collect();
    (t.columns().to_vec(), rows)
}

fn fig4_series(step_deg: f64) -> loads::LoadsSeries {
    let sweep = Sweep::parse(&format!("theta1=-15:370:{step_deg}")).unwrap();
    loads::sweep_loads(&machine(ModeSetting::Elastic), &fig4_pose(), &sweep, &|| {}).unwrap()
}

#[test]
fn loads_csv_equals_solve_pose_at_the_same_poses() {
    let m = machine(ModeSetting::Elastic);
    let series = fig4_series(5.0);
    let csv = series.to_csv().unwrap();
    let (header, rows) = parse_csv(&csv);
    // The swept value, then the `solve --json` record through the column table.
    assert_eq!(
        header[..3],
        ["theta1_deg", "pose_theta1_deg", "pose_theta2_deg"]
    );
    assert!(header.contains(&"front_left_normal_load_n".to_string()));
    assert_eq!(rows.len(), 78);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut lifted = 0;
    for row in &rows {
        let theta1_deg: f64 = row[0].parse().unwrap();
        let mut pose = fig4_pose();
        pose.theta1_rad = theta1_deg.to_radians();
        let r = physics::solve_pose(&m, &pose).unwrap();
        for w in WheelId::ALL {
            let load: f64 = row[col(&format!("{}_normal_load_n", w.name()))]
                .parse()
                .unwrap();
            assert_eq!(
                load,
                r.wheels[w.index()].normal_load_n,
                "{theta1_deg} {w:?}"
            );
            let contact = &row[col(&format!("{}_in_contact", w.name()))];
            assert_eq!(contact == "true", r.wheels[w.index()].in_contact);
            lifted += usize::from(contact == "false");
        }
        assert_eq!(row[col("rollover")] == "true", r.rollover);
        let margin: f64 = row[col("stability_margin_m")].parse().unwrap();
        assert_eq!(margin, r.stability.margin_m);
    }
    // The test machine is built to lift a front wheel with the boom over the side; a sweep
    // that never lifts one would not test the contact columns.
    assert!(lifted > 0, "no lift-off anywhere in the sweep");
}

#[test]
fn sweep_outside_the_joint_limits_fails_before_any_pose_is_solved() {
    let m = machine(ModeSetting::Elastic);
    let solved = AtomicUsize::new(0);
    let count = || {
        solved.fetch_add(1, Ordering::Relaxed);
    };
    let sweep = Sweep::parse("theta1=-20:370:1").unwrap();
    let e = loads::sweep_loads(&m, &fig4_pose(), &sweep, &count)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--sweep") && e.contains("theta1_deg"), "{e}");
    assert!(e.contains("-15") && e.contains("370"), "{e}");
    let sweep = Sweep::parse("ext=0:4:0.5").unwrap();
    let e = loads::sweep_loads(&m, &fig4_pose(), &sweep, &count)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ext_m") && e.contains("3.683") && e.contains(" m"),
        "{e}"
    );
    // A base pose variable outside its limits is named as coming from [pose].
    let mut bad = fig4_pose();
    bad.theta4_rad = 80f64.to_radians();
    let sweep = Sweep::parse("theta1=0:90:1").unwrap();
    let e = loads::sweep_loads(&m, &bad, &sweep, &count)
        .unwrap_err()
        .to_string();
    assert!(e.contains("[pose]") && e.contains("theta4_deg"), "{e}");
    assert_eq!(solved.load(Ordering::Relaxed), 0);
}

#[test]
fn loads_svg_has_four_series_and_axis_labels() {
    let series = fig4_series(1.0);
    let plot = LoadsPlot::new(&series, "test-truck", &fig4_pose());
    let svg = canvas::to_svg(&plot).unwrap();
    for color in canvas::WHEEL_COLORS {
        let stroke = format!("stroke=\"#{:02X}{:02X}{:02X}\"", color.0, color.1, color.2);
        let sizes: Vec<usize> = svg
            .split("<polyline")
            .skip(1)
            .filter_map(|p| p.split("/>").next())
            .filter(|p| p.contains(&stroke))
            .map(|p| {
                let points = p.split("points=\"").nth(1).unwrap_or("");
                points
                    .split('"')
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .count()
            })
            .collect();
        if color == canvas::WHEEL_COLORS[0] || color == canvas::WHEEL_COLORS[2] {
            // Left wheels: the series itself (one point per pose) and the legend's sample.
            let series = sizes.iter().filter(|&&n| n >= 386).count();
            assert_eq!(series, 1, "{stroke}: polylines of {sizes:?} points");
        } else {
            // Right wheels are dashed: many short polylines along the whole sweep.
            assert!(sizes.len() > 40, "{stroke}: only {} dashes", sizes.len());
        }
    }
    for label in [
        "turntable rotation θ1 (deg)",
        "normal load (kN)",
        "front left",
        "front right",
        "rear left",
        "rear right",
        "lift-off",
        "total weight, normal",
        "Static wheel loads against turntable rotation θ1",
    ] {
        assert!(svg.contains(label), "SVG lacks `{label}`");
    }
}

#[test]
fn loads_png_is_a_real_picture_at_print_resolution() {
    let series = fig4_series(1.0);
    let plot = LoadsPlot::new(&series, "test-truck", &fig4_pose());
    let (dir, _guard) = out_dir("figs");
    let files =
        figure::write_figure(&dir, "loads_theta1", &plot, &series.to_csv().unwrap()).unwrap();
    let img = image::open(&files.png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (2400, 1500));
    let colors: HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colors.len() > 200, "only {} colours", colors.len());
    let non_white = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    let frac = non_white as f64 / (2400.0 * 1500.0);
    assert!(frac > 0.02 && frac < 0.6, "non-white fraction {frac}");
    for c in canvas::WHEEL_COLORS {
        let n = img.pixels().filter(|p| p.0 == [c.0, c.1, c.2]).count();
        assert!(n > 2000, "wheel colour {c:?} has {n} pixels");
    }
    // The lift-off band is drawn (its blend with white is a colour of its own).
    assert!(series.lift_off().iter().any(|&l| l));
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(svg.starts_with("<svg"));
    let csv = std::fs::read_to_string(&files.csv).unwrap();
    assert_eq!(csv.lines().count(), 387);
}

fn curves(mode: ModeSetting, loads_kn: &str) -> TireCurves {
    let m = machine(mode);
    let grid = Grid::parse("--loads-kn", loads_kn).unwrap();
    TireCurves {
        curves: resistance::tire_curves(&m, &grid, &|| {}).unwrap(),
        reference: reference::published_rows().unwrap(),
        reference_label: format!("published: {}", reference::TABLE4_SOURCE),
    }
}

#[test]
fn resistance_csv_equals_solve_tire_at_the_same_loads() {
    let m = machine(ModeSetting::Elastic);
    let d = curves(ModeSetting::Elastic, "2:24:0.5");
    let (header, rows) = parse_csv(&d.to_csv().unwrap());
    assert_eq!(header[..4], ["tire", "wheel", "name", "normal_load_n"]);
    assert_eq!(rows.len(), 2 * 45);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        let wheel = if row[col("tire")] == "front" {
            WheelId::FrontLeft
        } else {
            WheelId::RearLeft
        };
        assert_eq!(row[col("wheel")], wheel.name());
        assert_eq!(row[col("name")], m.tire_of(wheel).name);
        let load_n: f64 = row[col("normal_load_n")].parse().unwrap();
        let s = terra::solve_tire(
            m.tire_of(wheel),
            &m.soil,
            load_n,
            &m.options,
            m.ground_clearance_m,
        )
        .unwrap();
        let num = |name: &str| row[col(name)].parse::<f64>().unwrap();
        assert_eq!(num("rolling_resistance_n"), s.rolling_resistance_n);
        assert_eq!(
            num("rolling_resistance_coefficient"),
            s.rolling_resistance_coefficient
        );
        assert_eq!(num("sinkage_m"), s.sinkage_m);
        assert_eq!(num("contact_length_m"), s.contact_length_m);
        assert_eq!(row[col("mode_predicted")], s.mode_predicted.name());
        assert_eq!(row[col("mode_used")], "elastic");
    }
}

#[test]
fn mode_boundary_is_where_eq1_changes_its_prediction() {
    // A soft inflation pressure puts the eq. 1 boundary inside the load range.
    let mut m = machine(ModeSetting::Auto);
    for t in &mut m.tires {
        t.inflation_pressure_pa = 250e3;
    }
    let grid = Grid::parse("--loads-kn", "1:40:1").unwrap();
    let c = resistance::tire_curves(&m, &grid, &|| {}).unwrap();
    let mut found = 0;
    for curve in &c {
        let tire = m.tire_of(curve.wheel);
        for &(w, below, above) in &curve.mode_boundaries {
            assert_ne!(below, above);
            let predict = |w: f64| {
                let p = terra::mode::critical_pressure_pa(tire, &m.soil, w).unwrap();
                terra::mode::predict(tire, p)
            };
            assert_eq!(predict(w - 1.0), below, "{} at {w}", curve.tire_name);
            assert_eq!(predict(w + 1.0), above, "{} at {w}", curve.tire_name);
            found += 1;
        }
        // Along the whole axis the states agree with the boundaries found.
        let first = curve.states[0].mode_predicted;
        let switches = curve
            .states
            .windows(2)
            .filter(|p| p[0].mode_predicted != p[1].mode_predicted)
            .count();
        assert_eq!(switches, curve.mode_boundaries.len());
        if switches == 0 {
            assert!(curve.states.iter().all(|s| s.mode_predicted == first));
        }
    }
    assert!(found > 0, "no eq. 1 boundary in 1-40 kN at 250 kPa");
    let d = TireCurves {
        curves: c,
        reference: vec![],
        reference_label: String::new(),
    };
    let plot = ResistancePlot {
        data: &d,
        title: "Motion resistance against load (P0 = 250 kPa, auto mode)".into(),
        subtitle: resistance::tire_subtitle(&d.curves, "test-truck", "medium mineral"),
    };
    let svg = canvas::to_svg(&plot).unwrap();
    if let Some(dir) = keep_dir() {
        let csv = d.to_csv().unwrap();
        figure::write_figure(&dir, "resistance_boundary", &plot, &csv).unwrap();
    }
    assert!(
        svg.contains(">rigid <") || svg.contains("rigid "),
        "no mode label"
    );
    assert!(svg.contains("eq. 1 mode boundary"));
}

#[test]
fn resistance_and_sinkage_figures_draw_with_reference_points() {
    let d = curves(ModeSetting::Elastic, "2:24:0.5");
    let (dir, _guard) = out_dir("figs");
    let csv = d.to_csv().unwrap();
    let r = ResistancePlot {
        data: &d,
        title: "Motion resistance against load".into(),
        subtitle: resistance::tire_subtitle(&d.curves, "test-truck", "medium mineral"),
    };
    let svg = canvas::to_svg(&r).unwrap();
    for label in [
        "motion resistance R_x (kN)",
        "rolling resistance coefficient f = R_x / W",
        "normal load W (kN)",
        "published:",
        "Patel",
        "Whitson",
        "Table 4",
    ] {
        assert!(svg.contains(label), "SVG lacks `{label}`");
    }
    assert!(!svg.contains("MODEL.md"), "users do not have MODEL.md");
    // The ten rows of Table 4 (five front, five rear), each on an R_x and an f panel.
    assert_eq!(
        svg.matches("<circle").count(),
        20 + 1,
        "20 points and a legend marker"
    );
    let files = figure::write_figure(&dir, "resistance", &r, &csv).unwrap();
    assert!(image::open(&files.png).is_ok());
    let s = SinkagePlot {
        data: &d,
        title: "Sinkage and contact patch against load".into(),
        subtitle: resistance::tire_subtitle(&d.curves, "test-truck", "medium mineral"),
    };
    let svg = canvas::to_svg(&s).unwrap();
    for label in ["sinkage z0", "contact length l", "length (mm)"] {
        assert!(svg.contains(label), "SVG lacks `{label}`");
    }
    // Every one of the ten rows shows in the sinkage figure too.
    let printed: Vec<f64> = d.reference.iter().filter_map(|r| r.sinkage_m).collect();
    assert_eq!(printed.len(), 10);
    // Four quantities (z0, l, b, delta) per row, and the legend marker.
    assert_eq!(svg.matches("<circle").count(), 4 * 10 + 1);
    let files = figure::write_figure(&dir, "sinkage", &s, &csv).unwrap();
    let img = image::open(&files.png).unwrap().to_rgb8();
    let colors: HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colors.len() > 100, "only {} colours", colors.len());
}

#[test]
fn negative_loads_are_refused_naming_the_option() {
    let m = machine(ModeSetting::Elastic);
    let grid = Grid::parse("--loads-kn", "-2:10:1").unwrap();
    let e = resistance::tire_curves(&m, &grid, &|| {})
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("--loads-kn:") && e.contains(">= 0"), "{e}");
}

#[test]
fn forced_elastic_tire_that_eq1_calls_rigid_says_so_in_the_subtitle() {
    // MODEL.md section 3: eq. 1 predicts rigid for the reference tire, whose study forces
    // elastic. The figure must say both, and draw no boundary.
    let d = curves(ModeSetting::Elastic, "2:24:1");
    let sub = resistance::tire_subtitle(&d.curves, "test-truck", "medium mineral");
    assert_eq!(sub.lines().count(), 3, "{sub}");
    for c in &d.curves {
        assert!(c.mode_boundaries.is_empty());
        assert!(c.states.iter().all(|s| s.mode_used == TireMode::Elastic));
    }
    assert!(
        sub.lines()
            .skip(1)
            .all(|l| l.ends_with("runs elastic; eq. 1 predicts rigid throughout")),
        "{sub}"
    );
    let svg = canvas::to_svg(&ResistancePlot {
        data: &d,
        title: "t".into(),
        subtitle: sub,
    })
    .unwrap();
    assert!(!svg.contains("eq. 1 mode boundary"));
    assert!(svg.contains("predicts rigid throughout"));
}

// ---- The paper preset and the command line -------------------------------------------------

#[test]
fn paper_fig4_csv_equals_solve_pose_at_all_386_poses() {
    let sc = boomsim::scenario::load("paper-fig4", &[]).unwrap();
    let sweep = Sweep::parse("theta1=-15:370:1").unwrap();
    let series = loads::sweep_loads(&sc.machine, &sc.pose, &sweep, &|| {}).unwrap();
    let (header, rows) = parse_csv(&series.to_csv().unwrap());
    assert_eq!(rows.len(), 386);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        let mut pose = sc.pose;
        pose.theta1_rad = row[col("theta1_deg")].parse::<f64>().unwrap().to_radians();
        let r = physics::solve_pose(&sc.machine, &pose).unwrap();
        for w in WheelId::ALL {
            let cell = |key: &str| &row[col(&format!("{}_{key}", w.name()))];
            let load: f64 = cell("normal_load_n").parse().unwrap();
            assert_eq!(load, r.wheels[w.index()].normal_load_n);
            assert_eq!(cell("in_contact") == "true", r.wheels[w.index()].in_contact);
        }
        assert_eq!(row[col("rollover")] == "true", r.rollover);
        assert_eq!(
            row[col("normal_weight_n")].parse::<f64>().unwrap(),
            r.normal_weight_n
        );
    }
}

mod cli_support;
use cli_support::boomsim;

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn fails(out: &std::process::Output) -> String {
    assert!(!out.status.success(), "expected a failure");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn cli_loads_writes_png_svg_csv_for_a_sweep_with_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let stdout = ok(&boomsim(&[
        "figure",
        "loads",
        "paper-fig4",
        "--sweep",
        "theta3=-10:80:5",
        "--set",
        "pose.theta1_deg=90",
        "--out",
        out,
    ]));
    for ext in ["png", "svg", "csv"] {
        let p = dir.path().join(format!("loads_theta3.{ext}"));
        assert!(p.is_file(), "{} missing", p.display());
        assert!(stdout.contains(&p.display().to_string()), "{stdout}");
    }
    let csv = std::fs::read_to_string(dir.path().join("loads_theta3.csv")).unwrap();
    assert!(csv.starts_with("theta3_deg,pose_theta1_deg,"));
    assert_eq!(csv.lines().count(), 1 + 19);
    let svg = std::fs::read_to_string(dir.path().join("loads_theta3.svg")).unwrap();
    assert!(svg.contains("boom elevation θ3 (deg)"));
    assert!(
        svg.contains("theta1 = 90°"),
        "the override shows in the subtitle"
    );
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

#[test]
fn cli_sweep_outside_the_limits_names_the_variable_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let err = fails(&boomsim(&[
        "figure",
        "loads",
        "paper-fig4",
        "--sweep",
        "theta1=-30:10:1",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        err.contains("theta1_deg") && err.contains("[-15, 370]"),
        "{err}"
    );
    assert!(!out.exists());
    let err = fails(&boomsim(&[
        "figure",
        "loads",
        "paper-fig4",
        "--sweep",
        "theta1=10:0:1",
    ]));
    assert!(err.contains("--sweep") && err.contains("STOP"), "{err}");
}

#[test]
fn cli_resistance_uses_published_rows_only_for_the_paper_preset() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    ok(&boomsim(&[
        "figure",
        "resistance",
        "paper-fig4",
        "--loads-kn",
        "2:24:0.5",
        "--out",
        out.to_str().unwrap(),
    ]));
    let svg = std::fs::read_to_string(out.join("resistance.svg")).unwrap();
    assert!(
        svg.contains("Patel") && svg.contains("Table 4"),
        "the source is named"
    );
    assert!(!svg.contains("MODEL.md"));
    assert_eq!(svg.matches("<circle").count(), 20 + 1, "all ten rows drawn");
    let csv = std::fs::read_to_string(out.join("resistance.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 45);

    // The same scenario from a file is not the preset: no reference unless asked for.
    let file = dir.path().join("mine.toml");
    let preset = boomsim::scenario::PRESETS
        .iter()
        .find(|(n, _)| *n == "paper-fig4")
        .unwrap()
        .1;
    std::fs::write(&file, preset).unwrap();
    let out_b = dir.path().join("b");
    ok(&boomsim(&[
        "figure",
        "sinkage",
        file.to_str().unwrap(),
        "--out",
        out_b.to_str().unwrap(),
    ]));
    let svg = std::fs::read_to_string(out_b.join("sinkage.svg")).unwrap();
    assert!(!svg.contains("published"));
    let refs = dir.path().join("refs.csv");
    std::fs::write(&refs, "tire,load_kn,sinkage_m\nrear,15,0.07\n").unwrap();
    ok(&boomsim(&[
        "figure",
        "sinkage",
        file.to_str().unwrap(),
        "--reference",
        refs.to_str().unwrap(),
        "--out",
        out_b.to_str().unwrap(),
    ]));
    let svg = std::fs::read_to_string(out_b.join("sinkage.svg")).unwrap();
    assert!(svg.contains("reference (refs.csv)"));

    std::fs::write(&refs, "tire,load_kn\nrear,-3\n").unwrap();
    let err = fails(&boomsim(&[
        "figure",
        "resistance",
        "paper-fig4",
        "--reference",
        refs.to_str().unwrap(),
    ]));
    assert!(
        err.contains("refs.csv, line 2") && err.contains("load_kn"),
        "{err}"
    );
    let err = fails(&boomsim(&[
        "figure",
        "resistance",
        "paper-fig4",
        "--loads-kn",
        "2:24",
    ]));
    assert!(
        err.contains("--loads-kn") && err.contains("START:STOP:STEP"),
        "{err}"
    );
}

#[test]
fn cli_margins_reads_a_frames_csv() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames.csv");
    let mut text = String::from("frame,time_s,stability_margin_m,longitudinal_margin,rollover\n");
    for i in 0..50 {
        let t = i as f64 * 0.1;
        text.push_str(&format!("{i},{t},{},{},0\n", 0.8 - 0.01 * i as f64, 2.5));
    }
    std::fs::write(&frames, text).unwrap();
    let stdout = ok(&boomsim(&["figure", "margins", frames.to_str().unwrap()]));
    let png = dir.path().join("figures").join("margins.png");
    assert!(stdout.contains("margins.png"));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (2400, 1500));
    let err = fails(&boomsim(&["figure", "margins", "/nonexistent/frames.csv"]));
    assert!(err.contains("/nonexistent/frames.csv"), "{err}");
}

#[test]
fn reference_points_off_the_load_axis_are_left_out() {
    let mut d = curves(ModeSetting::Elastic, "2:24:0.5");
    d.reference = reference::parse(
        "far.csv",
        "tire,load_kn,rolling_resistance_kn,coefficient\nfront,50,9,0.3\nrear,12,1.6,0.133\n",
    )
    .unwrap();
    let svg = canvas::to_svg(&ResistancePlot {
        data: &d,
        title: "t".into(),
        subtitle: "s".into(),
    })
    .unwrap();
    // The rear point on its R_x and f panels, and the legend marker; not the 50 kN point.
    assert_eq!(svg.matches("<circle").count(), 2 + 1);
}

/// Equal up to serde_json's number parsing: without its `float_roundtrip` feature it may land
/// one ulp off the printed value (seen: 18590.841572804646 read back as ...65), so allow 2 ulp.
fn same_f64(a: f64, b: f64) -> bool {
    (a - b).abs() <= 2.0 * f64::EPSILON * a.abs().max(b.abs())
}

#[test]
fn cli_loads_csv_matches_boomsim_solve_json_at_the_same_poses() {
    let dir = tempfile::tempdir().unwrap();
    ok(&boomsim(&[
        "figure",
        "loads",
        "paper-fig4",
        "--sweep",
        "theta1=-15:345:45",
        "--out",
        dir.path().to_str().unwrap(),
    ]));
    let csv = std::fs::read_to_string(dir.path().join("loads_theta1.csv")).unwrap();
    let (header, rows) = parse_csv(&csv);
    assert_eq!(rows.len(), 9);
    for row in &rows {
        let set = format!("pose.theta1_deg={}", row[0]);
        let out = ok(&boomsim(&["solve", "paper-fig4", "--set", &set, "--json"]));
        let mut v: serde_json::Value = serde_json::from_str(&out).unwrap();
        // `solve`'s own analysis of the pose (docs/json.md), not a column of the figures.
        assert!(v
            .as_object_mut()
            .unwrap()
            .remove("max_safe_swing_rate_deg_s")
            .is_some());
        // Every key of `solve --json`, flattened by the column table's rules, is a column of
        // the CSV with the same value; the CSV has nothing else but the swept value.
        let solve = boomsim::output::columns::flatten(&v).unwrap();
        assert_eq!(solve.len() + 1, header.len(), "{header:?}");
        for (name, cell) in solve {
            let i = header.iter().position(|h| *h == name);
            let i = i.unwrap_or_else(|| panic!("no column `{name}` in {header:?}"));
            match cell {
                boomsim::output::columns::Cell::Number(json) => {
                    let (a, b): (f64, f64) = (row[i].parse().unwrap(), json.parse().unwrap());
                    assert!(same_f64(a, b), "{set} {name}: {a} vs {b}");
                }
                boomsim::output::columns::Cell::Text(json) if name == "warnings" => {
                    // Objects as compact JSON, joined by `|`: the parsed JSON's keys are
                    // sorted, the record's are in its own order, so compare them as values.
                    let items = |t: &str| -> Vec<serde_json::Value> {
                        t.split('|')
                            .filter(|i| !i.is_empty())
                            .map(|i| serde_json::from_str(i).unwrap())
                            .collect()
                    };
                    assert_eq!(items(&row[i]), items(&json), "{set} {name}");
                }
                boomsim::output::columns::Cell::Text(json) => {
                    assert_eq!(row[i], json, "{set} {name}")
                }
                other => assert_eq!(row[i], other.to_csv(), "{set} {name}"),
            }
        }
    }
}

#[test]
fn margins_along_an_animation_are_those_of_solve_pose() {
    let sc = boomsim::scenario::load("paper-fig4", &["ground.side_tilt_deg=12".into()]).unwrap();
    let samples: Vec<(f64, boomsim::physics::dynamics::profile::PoseState)> = (0..=60)
        .map(|i| {
            let t = i as f64 * 0.2;
            (t, sc.animation.state_at(t))
        })
        .collect();
    let s = margins::margins_along(&sc.machine, &samples, Some(0.15), &|| {}).unwrap();
    let (header, rows) = parse_csv(&s.to_csv().unwrap());
    assert_eq!(
        header,
        [
            "time_s",
            "stability_margin_m",
            "longitudinal_margin",
            "lateral_margin",
            "stability_moment_ratio",
            "rollover"
        ]
    );
    let mut rolled = 0;
    for (row, (t, pose)) in rows.iter().zip(&samples) {
        let r = physics::solve_pose(&sc.machine, &pose.q).unwrap();
        let cell = |i: usize| -> Option<f64> { row[i].parse().ok() };
        assert_eq!(cell(0), Some(*t));
        assert_eq!(cell(1), Some(r.stability.margin_m));
        assert_eq!(cell(2), r.longitudinal_margin);
        assert_eq!(cell(3), r.lateral_margin);
        assert_eq!(cell(4), r.stability.moment_ratio);
        assert_eq!(row[5] == "true", r.rollover);
        rolled += usize::from(r.rollover);
    }
    assert!(
        rolled > 0,
        "the 12 deg side tilt should roll the truck over somewhere"
    );
    let svg = canvas::to_svg(&margins::MarginsPlot {
        series: &s,
        title: "t".into(),
        subtitle: "s".into(),
    })
    .unwrap();
    assert!(svg.contains("event threshold 0.15 m") && svg.contains("(log scale)"));
}

#[test]
fn cli_margins_from_a_scenario_animation() {
    let dir = tempfile::tempdir().unwrap();
    ok(&boomsim(&[
        "figure",
        "margins",
        "paper-fig4",
        "--step-s",
        "0.5",
        "--out",
        dir.path().to_str().unwrap(),
    ]));
    let csv = std::fs::read_to_string(dir.path().join("margins.csv")).unwrap();
    assert!(csv.starts_with("time_s,stability_margin_m,"));
    assert_eq!(csv.lines().count(), 1 + 25, "12 s every 0.5 s");
    let err = fails(&boomsim(&[
        "figure",
        "margins",
        "paper-fig4",
        "--step-s",
        "-1",
    ]));
    assert!(err.contains("--step-s"), "{err}");
}

#[test]
fn cli_figures_bound_their_samples_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let o = out.to_str().unwrap();
    let started = std::time::Instant::now();
    // A joint limit of 1e7 deg: the default sweep would take ten million poses (issue 11: 1e7
    // exhausted the machine's memory). Refused (here or by the scenario's validation), quickly.
    let err = fails(&boomsim(&[
        "figure",
        "loads",
        "paper-fig4",
        "--set",
        "boom.limits.theta1_deg=[-15,1e7]",
        "--out",
        o,
    ]));
    assert!(err.contains("theta1"), "{err}");
    // Too fine a --sweep or --loads-kn: the count, the limit and a step that works.
    let err = fails(&boomsim(&[
        "figure",
        "loads",
        "paper-fig4",
        "--sweep",
        "theta1=-15:370:0.01",
        "--out",
        o,
    ]));
    assert!(
        err.contains("--sweep")
            && err.contains("38501 points")
            && err.contains("10000")
            && err.contains("STEP of at least 0.039"),
        "{err}"
    );
    let err = fails(&boomsim(&[
        "figure",
        "resistance",
        "paper-fig4",
        "--loads-kn",
        "0:1e300:1e-300",
        "--out",
        o,
    ]));
    assert!(
        err.contains("--loads-kn") && err.contains("more than"),
        "{err}"
    );
    let err = fails(&boomsim(&[
        "figure",
        "margins",
        "paper-fig4",
        "--step-s",
        "1e-9",
        "--out",
        o,
    ]));
    assert!(err.contains("--step-s") && err.contains("10000"), "{err}");
    assert!(!out.exists(), "nothing written");
    let took = started.elapsed().as_secs_f64();
    assert!(took < 20.0, "refusals took {took:.1} s");
}

#[test]
fn cli_figure_paths_that_are_directories_are_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    for (args, stem) in [
        (vec!["figure", "loads", "paper-fig4"], "loads_theta1"),
        (vec!["figure", "sinkage", "paper-fig4"], "sinkage"),
        (vec!["figure", "margins", "liftoff"], "margins"),
    ] {
        for ext in ["png", "svg", "csv"] {
            let target = out.join(format!("{stem}.{ext}"));
            std::fs::create_dir_all(&target).unwrap();
            let mut a = args.clone();
            a.extend(["--out", out.to_str().unwrap()]);
            let err = fails(&boomsim(&a));
            assert!(
                err.contains(&target.display().to_string()) && err.contains("is a directory"),
                "{a:?}: {err}"
            );
            std::fs::remove_dir(&target).unwrap();
            // Nothing else was written.
            let names: Vec<_> = std::fs::read_dir(out).unwrap().collect();
            assert!(names.is_empty(), "{a:?}: {names:?}");
        }
    }
}
