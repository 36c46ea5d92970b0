//! `[terrain]`, `[soil_map]` and `[route]`: a good terrain scenario loads with its grid, features,
//! soil map and route; bad input is refused naming the scenario file and line, the field, the
//! grid file and the offending row, column or vertex.

use std::path::Path;

use boomsim::physics::terrain::Surface;
use boomsim::scenario::{self, Scenario};
use glam::DVec2;

const PAPER: &str = include_str!("../assets/scenarios/paper-fig4.toml");

/// A folder holding `scenario.toml` (the paper preset with `extra` appended) and `files`.
struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    fn new(extra: &str, files: &[(&str, &[u8])]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        for (name, bytes) in files {
            std::fs::write(dir.path().join(name), bytes).unwrap();
        }
        std::fs::write(
            dir.path().join("scenario.toml"),
            format!("{PAPER}\n{extra}"),
        )
        .unwrap();
        Self { dir }
    }

    fn path(&self) -> String {
        self.dir.path().join("scenario.toml").display().to_string()
    }

    fn load(&self) -> Result<Scenario, String> {
        scenario::load(&self.path(), &[]).map_err(|e| e.to_string())
    }

    fn err(&self) -> String {
        match self.load() {
            Ok(_) => panic!("expected a refusal"),
            Err(e) => e,
        }
    }

    /// `scenario.toml:LINE` of the first line containing `needle`.
    fn place(&self, needle: &str) -> String {
        let text = std::fs::read_to_string(self.dir.path().join("scenario.toml")).unwrap();
        let line = text
            .lines()
            .position(|l| l.contains(needle))
            .unwrap_or_else(|| panic!("`{needle}` not in the scenario"))
            + 1;
        format!("{}:{line}", self.path())
    }
}

/// An ESRI ASCII grid of `rows x cols` 1 m cells from (0, 0), every height `h`.
fn flat_asc(rows: usize, cols: usize, h: f64) -> String {
    let mut s = format!(
        "ncols {cols}\nnrows {rows}\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n"
    );
    for _ in 0..rows {
        let row: Vec<String> = (0..cols).map(|_| format!("{h}")).collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    s
}

const GRID_TERRAIN: &str = "[terrain]\nfile = \"g.asc\"\n";

fn asc_case(asc: &str) -> Case {
    Case::new(GRID_TERRAIN, &[("g.asc", asc.as_bytes())])
}

/// The 1-based line of data row `row` (1-based) of a grid made by [`flat_asc`].
fn data_line(row: usize) -> usize {
    6 + row
}

#[test]
fn the_terrain_demo_loads_with_its_grid_features_soils_and_route() {
    let s =
        scenario::load("assets/scenarios/terrain-demo.toml", &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let t = s.terrain.as_ref().expect("terrain");
    // 64 cells of 1 m from (0, 0): nodes at the cell centres, 0.5 to 63.5 m.
    assert_eq!(t.extent(), Some((DVec2::splat(0.5), DVec2::splat(63.5))));
    // The grid is assets/terrain/README.md's formula, written to 1 mm.
    let field = |x: f64, y: f64| {
        101.0 - 0.02 * x
            + 0.25 * (2.0 * std::f64::consts::PI * y / 48.0).sin()
            + 0.8 * (-((x - 50.0).powi(2) + (y - 52.0).powi(2)) / 72.0).exp()
    };
    let g = t.grid.as_ref().unwrap();
    for (x, y) in [
        (0.5, 0.5),
        (10.5, 30.5),
        (50.5, 52.5),
        (63.5, 63.5),
        (20.0, 40.25),
    ] {
        let z = g.elevation_m(DVec2::new(x, y));
        // Bilinear between nodes 1 m apart: within the rounding and the curvature.
        let tol = if x.fract() == 0.5 && y.fract() == 0.5 {
            5e-4
        } else {
            2e-2
        };
        assert!(
            (z - field(x, y)).abs() <= tol,
            "at ({x}, {y}): {z} vs {}",
            field(x, y)
        );
    }
    // The ditch (0.5 m deep) lies across the route near x = 35; roughness is 1.5 cm at most.
    assert_eq!(t.features.len(), 3);
    let on_axis = DVec2::new(35.0, 32.0);
    let dz = t.elevation_m(on_axis) - g.elevation_m(on_axis);
    assert!((dz + 0.5).abs() <= 0.015 + 1e-12, "ditch depth {dz}");
    let far = DVec2::new(10.5, 40.5);
    assert!((t.elevation_m(far) - g.elevation_m(far)).abs() <= 0.015);
    // Soils: the track, the clay patch, the scenario's soil elsewhere.
    let m = s.soil_map.as_ref().expect("soil map");
    let soil = |x, y| m.soil_at(DVec2::new(x, y)).map(|s| s.name.clone());
    assert_eq!(soil(10.0, 20.0).as_deref(), Some("sandy-loam-15"));
    assert_eq!(soil(48.0, 32.0).as_deref(), Some("clayey-soil-55"));
    assert_eq!(soil(60.0, 5.0), None);
    assert_eq!(
        m.soil_at(DVec2::new(48.0, 32.0)).unwrap(),
        &boomsim::scenario::load(
            "paper-fig4",
            &["soil.preset=\"clayey-soil-55\"".to_string()]
        )
        .unwrap()
        .machine
        .soil,
        "a region's soil is the preset as [soil] would give it"
    );
    let r = s.route.as_ref().expect("route");
    assert_eq!(r.waypoints_m.len(), 4);
    assert_eq!((r.speed_m_per_s, r.start_time_s), (1.5, 2.0));
    assert_eq!(r.corner_radius_m, Some(8.0));
}

#[test]
fn no_terrain_means_none_and_the_resolved_toml_is_unchanged() {
    let s = scenario::from_text("paper.toml", PAPER, &[]).unwrap();
    assert!(s.terrain.is_none() && s.soil_map.is_none() && s.route.is_none());
    let r = s.resolved_toml();
    assert!(
        !r.contains("terrain") && !r.contains("soil_map") && !r.contains("route"),
        "{r}"
    );
}

#[test]
fn a_16_bit_png_loads_with_its_scale_cell_and_origin() {
    let png = std::fs::read("assets/terrain/dome.png").unwrap();
    let c = Case::new(
        "[terrain]\nfile = \"dome.png\"\nvertical_scale_m = 0.0001\nvertical_offset_m = 2.0\ncell_m = 0.5\norigin_m = [-8.0, -8.0]\n",
        &[("dome.png", &png)],
    );
    let s = c.load().unwrap();
    let t = s.terrain.unwrap();
    assert_eq!(t.extent(), Some((DVec2::splat(-8.0), DVec2::splat(7.5))));
    // assets/terrain/README.md: z = 0.25 + 0.5 (1 - d^2), d from pixel (15.5, 15.5) over 15.5,
    // at 0.1 mm per level; plus the offset.
    let dome = |col: f64, row: f64| {
        let d = ((col - 15.5).powi(2) + (row - 15.5).powi(2)).sqrt() / 15.5;
        2.0 + 0.25 + 0.5 * (1.0 - d * d).max(0.0)
    };
    for (col, img_row) in [(0usize, 0usize), (15, 15), (20, 3), (31, 31)] {
        // Image row 0 is the northern one.
        let at = DVec2::new(-8.0 + 0.5 * col as f64, -8.0 + 0.5 * (31 - img_row) as f64);
        let z = t.elevation_m(at);
        let want = dome(col as f64, img_row as f64);
        assert!(
            (z - want).abs() <= 0.5e-4 + 1e-12,
            "pixel ({col}, {img_row}): {z} vs {want}"
        );
    }
}

#[test]
fn a_png_needs_its_scale_and_cell_and_must_be_16_bit() {
    let png = std::fs::read("assets/terrain/dome.png").unwrap();
    let c = Case::new(
        "[terrain]\nfile = \"dome.png\"\ncell_m = 0.5\n",
        &[("dome.png", &png)],
    );
    let e = c.err();
    assert!(
        e.contains("terrain.vertical_scale_m") && e.contains("dome.png"),
        "{e}"
    );
    let mut eight = Vec::new();
    image::GrayImage::new(4, 4)
        .write_to(
            &mut std::io::Cursor::new(&mut eight),
            image::ImageFormat::Png,
        )
        .unwrap();
    let c = Case::new(
        "[terrain]\nfile = \"e.png\"\ncell_m = 0.5\nvertical_scale_m = 0.001\n",
        &[("e.png", &eight)],
    );
    let e = c.err();
    assert!(
        e.contains("field `terrain.file`") && e.contains("e.png") && e.contains("16-bit"),
        "{e}"
    );
    assert!(e.contains(&c.place("file = \"e.png\"")), "{e}");
}

#[test]
fn a_row_with_the_wrong_number_of_values_is_refused_with_its_line() {
    let asc = flat_asc(4, 5, 1.0);
    let mut lines: Vec<String> = asc.lines().map(String::from).collect();
    lines[data_line(3) - 1] = "1 1 1 1".into();
    let c = asc_case(&(lines.join("\n") + "\n"));
    let e = c.err();
    assert!(e.contains("field `terrain.file`"), "{e}");
    assert!(e.contains(&c.place("file = \"g.asc\"")), "{e}");
    assert!(
        e.contains(&format!("g.asc` line {} (data row 3)", data_line(3)))
            && e.contains("has 4 values")
            && e.contains("ncols says 5"),
        "{e}"
    );
}

#[test]
fn too_few_or_too_many_rows_are_refused() {
    let asc = flat_asc(4, 5, 1.0).replace("nrows 4", "nrows 5");
    let e = asc_case(&asc).err();
    assert!(
        e.contains("g.asc") && e.contains("has 4 data rows") && e.contains("nrows says 5"),
        "{e}"
    );
    let asc = flat_asc(4, 5, 1.0).replace("nrows 4", "nrows 3");
    let e = asc_case(&asc).err();
    assert!(
        e.contains(&format!("line {}", data_line(4))) && e.contains("more data rows"),
        "{e}"
    );
}

#[test]
fn nodata_and_nan_cells_are_refused_with_row_and_column() {
    for bad in ["-9999", "NaN"] {
        let asc = flat_asc(4, 5, 1.0);
        let mut lines: Vec<String> = asc.lines().map(String::from).collect();
        lines[data_line(2) - 1] = format!("1 1 {bad} 1 1");
        let e = asc_case(&(lines.join("\n") + "\n")).err();
        assert!(e.contains("field `terrain.file`"), "{e}");
        assert!(
            e.contains(&format!(
                "g.asc` line {} (data row 2), column 3",
                data_line(2)
            )),
            "{bad}: {e}"
        );
    }
}

#[test]
fn non_positive_cell_sizes_are_refused() {
    for bad in ["0", "-1"] {
        let asc = flat_asc(3, 3, 1.0).replace("cellsize 1", &format!("cellsize {bad}"));
        let e = asc_case(&asc).err();
        assert!(e.contains("g.asc` line 5") && e.contains("cellsize"), "{e}");
    }
    let png = std::fs::read("assets/terrain/dome.png").unwrap();
    let c = Case::new(
        "[terrain]\nfile = \"dome.png\"\ncell_m = 0.0\nvertical_scale_m = 0.001\n",
        &[("dome.png", &png)],
    );
    let e = c.err();
    assert!(
        e.contains("field `terrain.cell_m`") && e.contains(&c.place("cell_m = 0.0")),
        "{e}"
    );
}

#[test]
fn a_missing_or_unknown_grid_file_is_refused() {
    let e = Case::new(GRID_TERRAIN, &[]).err();
    assert!(
        e.contains("field `terrain.file`") && e.contains("g.asc") && e.contains("cannot read"),
        "{e}"
    );
    let e = Case::new("[terrain]\nfile = \"g.tif\"\n", &[("g.tif", b"II*\0")]).err();
    assert!(
        e.contains("GeoTIFF is not read") && e.contains("gdal_translate"),
        "{e}"
    );
}

#[test]
fn a_route_leaving_the_terrain_is_refused_at_its_waypoint() {
    // A 20 x 20 m grid (nodes 0.5 to 19.5 m); the paper truck's front wheels are at
    // (4.19, +-0.95) m, hypot 4.296 m from the rear axle centre.
    let c = Case::new(
        &format!(
            "{GRID_TERRAIN}\n[route]\nwaypoints_m = [\n  [6.0, 10.0],\n  [12.0, 10.0],\n  [17.0, 10.0],\n]\nspeed_m_per_s = 1.0\n"
        ),
        &[("g.asc", flat_asc(20, 20, 3.0).as_bytes())],
    );
    let e = c.err();
    assert!(e.contains("field `route.waypoints_m[2]`"), "{e}");
    assert!(e.contains(&c.place("[17.0, 10.0]")), "{e}");
    assert!(
        e.contains("leaves the terrain") && e.contains("reach 4.296 m"),
        "{e}"
    );
    assert!(e.contains("x 4.797 to 15.203"), "{e}");
    assert!(!e.contains("waypoints_m[1]"), "{e}");
    // Inside with the reach to spare: loads.
    let c = Case::new(
        &format!("{GRID_TERRAIN}\n[route]\nwaypoints_m = [[6.0, 10.0], [15.0, 10.0]]\nspeed_m_per_s = 1.0\n"),
        &[("g.asc", flat_asc(20, 20, 3.0).as_bytes())],
    );
    c.load().unwrap();
}

#[test]
fn bad_route_numbers_are_refused_by_field() {
    let c = Case::new(
        "[route]\nwaypoints_m = [[0.0, 0.0], [0.0, 0.0]]\nspeed_m_per_s = 1.0\n",
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `route.waypoints_m[1]`") && e.contains("repeats"),
        "{e}"
    );
    let c = Case::new(
        "[route]\nwaypoints_m = [[0.0, 0.0], [5.0, 0.0]]\nspeed_m_per_s = 0.0\n",
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `route.speed_m_per_s`") && e.contains(&c.place("speed_m_per_s")),
        "{e}"
    );
    let c = Case::new(
        "[route]\nwaypoints_m = [[0.0, 0.0]]\nspeed_m_per_s = 1.0\n",
        &[],
    );
    assert!(c.err().contains("at least 2 waypoints"));
}

fn region(soil: &str, polygon: &str) -> String {
    format!("[[soil_map.regions]]\nsoil = \"{soil}\"\npolygon_m = {polygon}\n")
}

#[test]
fn a_polygon_that_does_not_close_is_refused_at_its_last_vertex() {
    let c = Case::new(
        &region(
            "dry-sand",
            "[\n  [0.0, 0.0],\n  [4.0, 0.0],\n  [4.0, 4.0],\n  [0.0, 4.5],\n]",
        ),
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.regions[0].polygon_m[3]`"),
        "{e}"
    );
    assert!(
        e.contains("does not close") && e.contains(&c.place("[0.0, 4.5]")),
        "{e}"
    );
}

#[test]
fn a_polygon_with_fewer_than_3_vertices_is_refused() {
    let c = Case::new(
        &region("dry-sand", "[[0.0, 0.0], [4.0, 0.0], [0.0, 0.0]]"),
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.regions[0].polygon_m`") && e.contains("at least 3"),
        "{e}"
    );
}

#[test]
fn a_self_intersecting_polygon_is_refused_with_its_edges() {
    // A bow tie: the edge from vertex 0 crosses the edge from vertex 2.
    let c = Case::new(
        &region(
            "dry-sand",
            "[[0.0, 0.0], [4.0, 4.0], [4.0, 0.0], [0.0, 4.0], [0.0, 0.0]]",
        ),
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.regions[0].polygon_m[0]`"),
        "{e}"
    );
    assert!(
        e.contains("crosses itself") && e.contains("vertex 0") && e.contains("vertex 2"),
        "{e}"
    );
}

#[test]
fn a_hole_outside_its_polygon_is_refused_at_the_vertex() {
    let c = Case::new(
        &format!(
            "{}holes_m = [[[1.0, 1.0], [9.0, 1.0], [2.0, 2.0], [1.0, 1.0]]]\n",
            region(
                "dry-sand",
                "[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [0.0, 0.0]]"
            )
        ),
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.regions[0].holes_m[0][1]`") && e.contains("outside"),
        "{e}"
    );
}

#[test]
fn an_unknown_soil_name_is_refused_with_the_allowed_names() {
    let c = Case::new(
        &region("swamp", "[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 0.0]]"),
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.regions[0].soil`") && e.contains("unknown soil `swamp`"),
        "{e}"
    );
    assert!(
        e.contains("clayey-soil-55") && e.contains(&c.place("\"swamp\"")),
        "{e}"
    );
}

#[test]
fn polygons_with_holes_give_their_soils() {
    let c = Case::new(
        &format!(
            "{}holes_m = [[[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 4.0]]]\n{}",
            region(
                "dry-sand",
                "[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [0.0, 0.0]]"
            ),
            region(
                "heavy-clay-40",
                "[[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 0.0]]"
            )
        ),
        &[],
    );
    let s = c.load().unwrap();
    let m = s.soil_map.unwrap();
    let soil = |x, y| m.soil_at(DVec2::new(x, y)).map(|s| s.name.clone());
    assert_eq!(soil(1.0, 5.0).as_deref(), Some("dry-sand"));
    // Inside the hole the next region underneath applies.
    assert_eq!(soil(5.5, 4.5).as_deref(), Some("heavy-clay-40"));
    assert_eq!(soil(10.0, 10.0).as_deref(), Some("dry-sand"), "on the edge");
    assert_eq!(soil(15.0, 18.0), None);
}

const LABELS: &str =
    "ncols 3\nnrows 2\nxllcorner 10\nyllcorner 20\ncellsize 5\nNODATA_value 0\n1 2 0\n2 2 1\n";

#[test]
fn a_label_grid_with_a_legend_gives_soils_by_cell() {
    let c = Case::new(
        "[soil_map]\nfile = \"soils.asc\"\nlegend = { 1 = \"dry-sand\", 2 = \"lean-clay-32\" }\n",
        &[("soils.asc", LABELS.as_bytes())],
    );
    let m = c.load().unwrap().soil_map.unwrap();
    let soil = |x, y| m.soil_at(DVec2::new(x, y)).map(|s| s.name.clone());
    // The file's first row is the northern one (y 25 to 30).
    assert_eq!(soil(12.0, 27.0).as_deref(), Some("dry-sand"));
    assert_eq!(soil(17.0, 27.0).as_deref(), Some("lean-clay-32"));
    assert_eq!(soil(22.0, 27.0), None, "no-data is outside");
    assert_eq!(soil(22.0, 22.0).as_deref(), Some("dry-sand"));
    assert_eq!(soil(9.0, 22.0), None);
}

#[test]
fn a_label_missing_from_the_legend_is_refused_with_its_cell() {
    let c = Case::new(
        "[soil_map]\nfile = \"soils.asc\"\nlegend = { 1 = \"dry-sand\" }\n",
        &[("soils.asc", LABELS.as_bytes())],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.file`")
            && e.contains("soils.asc` line 7 (data row 1), column 2"),
        "{e}"
    );
    assert!(e.contains("label 2 is not in soil_map.legend"), "{e}");
    let c = Case::new(
        "[soil_map]\nfile = \"soils.asc\"\nlegend = { 1 = \"dry-sand\", 2 = \"bog\" }\n",
        &[("soils.asc", LABELS.as_bytes())],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.legend.2`") && e.contains("unknown soil `bog`"),
        "{e}"
    );
}

#[test]
fn regions_and_a_label_grid_together_are_refused() {
    let c = Case::new(
        "[soil_map]\nfile = \"soils.asc\"\nlegend = { 1 = \"dry-sand\" }\n[[soil_map.regions]]\nsoil = \"dry-sand\"\npolygon_m = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 0.0]]\n",
        &[("soils.asc", LABELS.as_bytes())],
    );
    let e = c.err();
    assert!(
        e.contains("field `soil_map.file`") && e.contains("not both"),
        "{e}"
    );
}

#[test]
fn bad_features_are_refused_by_field() {
    let c = Case::new(
        "[[terrain.features]]\nkind = \"ditch\"\naxis_m = [[0.0, 0.0]]\ndepth_m = 0.5\nside_slope_h_per_v = 2.0\n",
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `terrain.features[0].axis_m`") && e.contains("at least 2"),
        "{e}"
    );
    let c = Case::new(
        "[[terrain.features]]\nkind = \"bump\"\ncentre_m = [0.0, 0.0]\nheight_m = 0.2\nradius_m = 0.0\n",
        &[],
    );
    let e = c.err();
    assert!(
        e.contains("field `terrain.features[0].radius_m`") && e.contains(&c.place("radius_m")),
        "{e}"
    );
    let c = Case::new("[[terrain.features]]\nkind = \"volcano\"\n", &[]);
    let e = c.err();
    assert!(
        e.contains("terrain.features[0]") && e.contains("volcano"),
        "{e}"
    );
    let c = Case::new(
        "[[terrain.features]]\nkind = \"bump\"\ncentre_m = [0.0, 0.0]\nheight_m = 0.2\nradius_m = 1.0\nradius = 2.0\n",
        &[],
    );
    let e = c.err();
    assert!(e.contains("radius"), "unknown keys are refused: {e}");
}

#[test]
fn features_without_a_grid_are_defined_everywhere() {
    let c = Case::new(
        "[[terrain.features]]\nkind = \"plane\"\nheading_deg = 90.0\ngrade_percent = 4.0\n",
        &[],
    );
    let t = c.load().unwrap().terrain.unwrap();
    assert_eq!(t.extent(), None);
    assert!((t.elevation_m(DVec2::new(123.0, 50.0)) - 2.0).abs() < 1e-12);
    assert!(Path::new("assets/terrain/field.asc").exists());
}

/// Timings for docs/terrain.md (`cargo test --test scenario_terrain -- --ignored --nocapture`):
/// loading a 1024 x 1024 `.asc` grid, and elevations on the demo terrain (grid + 3 features).
#[test]
#[ignore]
fn timing() {
    let n = 1024;
    let mut asc = format!("ncols {n}\nnrows {n}\nxllcorner 0\nyllcorner 0\ncellsize 0.5\n");
    for r in 0..n {
        let row: Vec<String> = (0..n)
            .map(|c| format!("{:.3}", 100.0 + 0.01 * c as f64 + 0.02 * r as f64))
            .collect();
        asc.push_str(&row.join(" "));
        asc.push('\n');
    }
    let c = asc_case(&asc);
    let t0 = std::time::Instant::now();
    let s = c.load().unwrap();
    let load_s = t0.elapsed().as_secs_f64();
    assert_eq!(s.terrain.unwrap().grid.as_ref().unwrap().rows(), n);
    let demo = scenario::load("assets/scenarios/terrain-demo.toml", &[]).unwrap();
    let t = demo.terrain.unwrap();
    let m = 1_000_000;
    let t0 = std::time::Instant::now();
    let mut sum = 0.0;
    for k in 0..m {
        let u = k as f64 / m as f64;
        sum += t.elevation_m(DVec2::new(5.0 + 50.0 * u, 5.0 + 50.0 * (u * 7.0).fract()));
    }
    let per_s = m as f64 / t0.elapsed().as_secs_f64();
    assert!(sum.is_finite());
    println!(
        "1024 x 1024 .asc ({} MB) loaded in {load_s:.3} s; demo terrain: {per_s:.3e} elevations/s",
        asc.len() / 1_000_000
    );
}

/// Route geometry the drive could not follow is refused when the scenario loads, at the
/// waypoint, once (issue 20, item 6).
#[test]
fn route_geometry_is_refused_at_load_naming_the_waypoint_once() {
    let route = |w: &str, extra: &str| {
        Case::new(
            &format!("[route]\nwaypoints_m = [\n{w}\n]\nspeed_m_per_s = 1.0\n{extra}"),
            &[],
        )
    };
    let cases = [
        (
            route(
                "  [0.0, 0.0],\n  [10.0, 0.0],\n  [10.0000001, 0.0],\n  [10.0, 30.0],",
                "",
            ),
            "[10.0000001, 0.0]",
            "route.waypoints_m[2]",
            "closer than the shortest segment",
        ),
        (
            route(
                "  [0.0, 0.0],\n  [10.0, 0.0],\n  [10.0, 2.0],\n  [20.0, 2.0],",
                "corner_radius_m = 4.0\n",
            ),
            "[10.0, 0.0]",
            "route.waypoints_m[1]",
            "needs 8 m of the segment from waypoint 1 to 2, which is 2 m long",
        ),
        (
            route("  [0.0, 0.0],\n  [10.0, 0.0],\n  [5.0, 0.0],", ""),
            "[10.0, 0.0]",
            "route.waypoints_m[1]",
            "U-turn",
        ),
    ];
    for (c, line_of, field, what) in cases {
        let e = c.err();
        let head = format!("{}: field `{field}`", c.place(line_of));
        assert!(e.contains(&head), "{head} in {e}");
        assert!(e.contains(what), "{e}");
        assert_eq!(e.matches(what).count(), 1, "said once: {e}");
    }
}

/// Grid heights, cell sizes and corners beyond their documented ranges are refused at load,
/// naming the file and the field, in finite numbers (items 5 and 13).
#[test]
fn grid_heights_cell_sizes_and_corners_out_of_range_are_refused() {
    let asc = flat_asc(4, 5, 1.0);
    let mut lines: Vec<String> = asc.lines().map(String::from).collect();
    lines[data_line(2) - 1] = "1 1 1e300 1 1".into();
    let e = asc_case(&(lines.join("\n") + "\n")).err();
    assert!(
        e.contains(&format!(
            "g.asc` line {} (data row 2), column 3",
            data_line(2)
        )) && e.contains("beyond +-100000 m"),
        "{e}"
    );
    let low = flat_asc(3, 3, -2e5);
    let e = asc_case(&low).err();
    assert!(e.contains("height -200000 m"), "{e}");
    // 1e5 m is the bound itself: loads.
    asc_case(&flat_asc(3, 3, 1e5)).load().unwrap();
    for bad in ["1e308", "20000", "0.0001"] {
        let e =
            asc_case(&flat_asc(3, 3, 1.0).replace("cellsize 1", &format!("cellsize {bad}"))).err();
        assert!(
            e.contains("g.asc` line 5") && e.contains("`cellsize` must be from 0.001 to 10000 m"),
            "{e}"
        );
    }
    for (key, line) in [("xllcorner", 3), ("yllcorner", 4)] {
        let e =
            asc_case(&flat_asc(3, 3, 1.0).replace(&format!("{key} 0"), &format!("{key} 1e308")))
                .err();
        assert!(
            e.contains(&format!("g.asc` line {line}: `{key}`"))
                && e.contains("within 1e7 m of the world origin"),
            "{e}"
        );
        assert!(!e.contains("inf"), "{e}");
    }
}

/// A grid too small for the wheels' reach says so, not with a reversed range (item 13).
#[test]
fn a_grid_smaller_than_the_wheels_reach_is_refused_sanely() {
    let c = Case::new(
        &format!("{GRID_TERRAIN}\n[route]\nwaypoints_m = [[3.0, 3.0], [4.0, 3.0]]\nspeed_m_per_s = 1.0\n"),
        &[("g.asc", flat_asc(8, 8, 0.0).as_bytes())],
    );
    let e = c.err();
    assert!(e.contains("field `route.waypoints_m`"), "{e}");
    assert!(
        e.contains("x 0.5 to 7.5, y 0.5 to 7.5 (7 x 7 m)")
            && e.contains("reach 4.296 m")
            && e.contains("more than 8.593 m wide and deep"),
        "{e}"
    );
    assert!(!e.contains(" to -"), "no reversed range: {e}");
}
