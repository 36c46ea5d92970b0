//! `[terrain]`, `[soil_map]` and `[route]`: files read and validated, turned into the pure
//! [`crate::physics::terrain`] types once.
//!
//! Files are named relative to the scenario file (a preset's relative to
//! `assets/scenarios/` in the source tree). Height grids are ESRI ASCII grids (`.asc`, one
//! data row per line) or 16-bit greyscale PNGs; label grids are `.asc` files of whole numbers.
//! Every refusal names the file, the field and the offending row, column or vertex. GeoTIFF
//! is not read: see `docs/terrain.md`.

use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};

use glam::DVec2;

use super::build::{preset_soil, Check};
use super::ranges::{num, MAX_GRID_FILE_BYTES, MAX_GRID_NODES, MAX_GRID_SIDE};
use super::soils;
use super::spec::{FeatureSpec, RouteSectionSpec, ScenarioSpec, SoilMapSpec, TerrainSpec};
use crate::physics::num::Sig;
use crate::physics::terrain::features::{Feature, FeatureError};
use crate::physics::terrain::grid::HeightGrid;
use crate::physics::terrain::route::{Route, RouteError, MIN_SEGMENT_M};
use crate::physics::terrain::soil_map::{
    LabelGrid, Polygon, Ring, SoilMap, SoilMapError, SoilRegion,
};
use crate::physics::terrain::speed::{
    SpeedLimits, SpeedProfile, SpeedSection, DEFAULT_ACCEL_M_PER_S2, DEFAULT_BRAKE_M_PER_S2,
};
use crate::physics::terrain::{RouteSpec, RouteSpecError, Surface, Terrain};
use crate::physics::Machine;

/// The ground of a scenario, each part when given.
#[derive(Debug, Default)]
pub(crate) struct Ground {
    pub terrain: Option<Terrain>,
    pub soil_map: Option<SoilMap>,
    pub route: Option<RouteSpec>,
}

/// The folder relative file names are taken from: the scenario file's, or for a preset
/// (`preset:NAME`) `assets/scenarios/` of the source tree.
pub(crate) fn base_dir(origin: &str) -> PathBuf {
    if origin.starts_with("preset:") {
        return Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
    }
    Path::new(origin)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// Reads, checks and builds `[terrain]`, `[soil_map]` and `[route]`; every issue goes to `c`.
pub(crate) fn ground(c: &mut Check, spec: &ScenarioSpec, base: &Path, machine: &Machine) -> Ground {
    // A section whose numbers are already refused (out of range) is not read further: one
    // message per mistake.
    let clean = |c: &Check, section: &str| {
        !c.issues.iter().any(|i| {
            i.path == section
                || i.path.starts_with(&format!("{section}."))
                || i.path.starts_with(&format!("{section}["))
        })
    };
    let terrain = match &spec.terrain {
        Some(t) if clean(c, "terrain") => terrain(c, t, base),
        _ => None,
    };
    let soil_map = match &spec.soil_map {
        Some(m) if clean(c, "soil_map") => soil_map(c, m, base),
        _ => None,
    };
    // Without its terrain the route cannot be checked against its extent.
    let terrain_failed = spec.terrain.is_some() && terrain.is_none();
    let route = match &spec.route {
        Some(r) if clean(c, "route") && !terrain_failed => route(c, r, terrain.as_ref(), machine),
        _ => None,
    };
    Ground {
        terrain,
        soil_map,
        route,
    }
}

// --- files

/// A grid file's bytes: a regular file of at most [`MAX_GRID_FILE_BYTES`].
fn read_file(path: &Path) -> Result<Vec<u8>, String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| {
        format!("cannot read `{shown}`: {e} (file names are relative to the scenario file)")
    })?;
    if !meta.is_file() {
        return Err(format!("`{shown}` is not a regular file"));
    }
    if meta.len() > MAX_GRID_FILE_BYTES {
        return Err(format!(
            "`{shown}` is {} bytes, more than the {MAX_GRID_FILE_BYTES} bytes a grid file may have (crop or resample it)",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_GRID_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("cannot read `{shown}`: {e}"))?;
    Ok(bytes)
}

fn grid_size_ok(shown: &str, rows: usize, cols: usize) -> Result<(), String> {
    if rows > MAX_GRID_SIDE || cols > MAX_GRID_SIDE || rows * cols > MAX_GRID_NODES {
        return Err(format!(
            "`{shown}` has {rows} rows x {cols} columns; at most {MAX_GRID_SIDE} a side and {MAX_GRID_NODES} in all are read (resample it)"
        ));
    }
    Ok(())
}

/// Smallest and largest grid cell size read (m): 1 mm to 10 km.
pub(crate) const MIN_GRID_CELL_M: f64 = 1e-3;
/// See [`MIN_GRID_CELL_M`].
pub(crate) const MAX_GRID_CELL_M: f64 = 1e4;
/// How far from the world origin a grid file may lie (m, each axis): 1e7 m, the range of a
/// UTM northing, and the rut field's ([`crate::physics::terrain::ruts`]).
pub(crate) const MAX_GRID_COORDINATE_M: f64 = 1e7;
/// The largest height a height grid holds (m, either sign), after its offset and scale: 100 km,
/// far above and below any ground.
pub(crate) const MAX_GRID_HEIGHT_M: f64 = 1e5;

/// An ESRI ASCII grid as written: header values and the data, rows north first.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AscGrid {
    pub ncols: usize,
    pub nrows: usize,
    /// `xllcorner`/`yllcorner` (true) or `xllcenter`/`yllcenter` (false).
    pub corner: bool,
    pub xll: f64,
    pub yll: f64,
    pub cellsize: f64,
    pub nodata: Option<f64>,
    /// Row-major, the northern row first, as in the file.
    pub values: Vec<f64>,
    /// The 1-based line of each data row.
    pub row_lines: Vec<usize>,
}

/// Parses an ESRI ASCII grid: a header of `ncols`, `nrows`, `xllcorner` or `xllcenter`,
/// `yllcorner` or `yllcenter`, `cellsize` and optionally `nodata_value` (any case), then
/// `nrows` lines of `ncols` numbers each.
pub(crate) fn parse_asc(shown: &str, text: &str) -> Result<AscGrid, String> {
    let mut header: Vec<(String, f64, usize)> = Vec::new();
    let mut lines = text.lines().enumerate().peekable();
    while let Some((i, line)) = lines.peek().copied() {
        let mut t = line.split_whitespace();
        let Some(key) = t.next() else {
            lines.next();
            continue;
        };
        if !key.starts_with(|ch: char| ch.is_ascii_alphabetic()) {
            break;
        }
        lines.next();
        let key = key.to_ascii_lowercase();
        let known = [
            "ncols",
            "nrows",
            "xllcorner",
            "yllcorner",
            "xllcenter",
            "yllcenter",
            "cellsize",
            "nodata_value",
        ];
        if !known.contains(&key.as_str()) {
            return Err(format!(
                "`{shown}` line {}: unknown header key `{}`; an ESRI ASCII grid's header has {}",
                i + 1,
                super::ranges::tame(&key),
                known.join(", ")
            ));
        }
        if let Some(first) = header.iter().find(|h| h.0 == key) {
            return Err(format!(
                "`{shown}` line {}: `{key}` is given again (first on line {})",
                i + 1,
                first.2
            ));
        }
        let value = t.next().and_then(|v| v.parse::<f64>().ok());
        match (value, t.next()) {
            (Some(v), None) if v.is_finite() => header.push((key, v, i + 1)),
            _ => {
                return Err(format!(
                    "`{shown}` line {}: `{key}` needs one finite number",
                    i + 1
                ))
            }
        }
    }
    let get = |k: &str| header.iter().find(|h| h.0 == k).map(|h| (h.1, h.2));
    let count = |k: &str| -> Result<usize, String> {
        match get(k) {
            Some((v, _)) if v >= 1.0 && v.fract() == 0.0 && v <= 1e9 => Ok(v as usize),
            Some((v, l)) => Err(format!(
                "`{shown}` line {l}: `{k}` must be a whole number >= 1 (got {})",
                num(v)
            )),
            None => Err(format!("`{shown}`: the header has no `{k}`")),
        }
    };
    let ncols = count("ncols")?;
    let nrows = count("nrows")?;
    grid_size_ok(shown, nrows, ncols)?;
    let corner_or_centre = |a: &str, b: &str| -> Result<(bool, f64), String> {
        match (get(a), get(b)) {
            (Some((v, _)), None) => Ok((true, v)),
            (None, Some((v, _))) => Ok((false, v)),
            (Some(_), Some((_, l))) => {
                Err(format!("`{shown}` line {l}: give `{a}` or `{b}`, not both"))
            }
            (None, None) => Err(format!("`{shown}`: the header has neither `{a}` nor `{b}`")),
        }
    };
    let (cx, xll) = corner_or_centre("xllcorner", "xllcenter")?;
    let (cy, yll) = corner_or_centre("yllcorner", "yllcenter")?;
    if cx != cy {
        return Err(format!(
            "`{shown}`: mixes a corner and a centre (`xll...` and `yll...` must both be corner or both centre)"
        ));
    }
    let cellsize = match get("cellsize") {
        Some((v, _)) if (MIN_GRID_CELL_M..=MAX_GRID_CELL_M).contains(&v) => v,
        Some((v, l)) => {
            return Err(format!(
                "`{shown}` line {l}: `cellsize` must be from {} to {} m (got {})",
                num(MIN_GRID_CELL_M),
                num(MAX_GRID_CELL_M),
                num(v)
            ))
        }
        None => return Err(format!("`{shown}`: the header has no `cellsize`")),
    };
    // The whole grid within the world's coordinate range, each corner key on its own line.
    for (key_corner, key_centre, v, n) in [
        ("xllcorner", "xllcenter", xll, ncols),
        ("yllcorner", "yllcenter", yll, nrows),
    ] {
        let key = if cx { key_corner } else { key_centre };
        let line = get(key).map_or(0, |g| g.1);
        let far = v + n as f64 * cellsize;
        if !(v.abs() <= MAX_GRID_COORDINATE_M && far.abs() <= MAX_GRID_COORDINATE_M) {
            return Err(format!(
                "`{shown}` line {line}: `{key}` {} puts the grid at {} to {} m; the whole grid must lie within {} m of the world origin (shift the coordinates to a local origin)",
                num(v),
                num(v),
                num(far),
                num(MAX_GRID_COORDINATE_M)
            ));
        }
    }
    let nodata = get("nodata_value").map(|v| v.0);
    let mut values = Vec::with_capacity(nrows * ncols);
    let mut row_lines = Vec::with_capacity(nrows);
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let row = row_lines.len();
        if row == nrows {
            return Err(format!(
                "`{shown}` line {}: more data rows than the header's nrows {nrows}",
                i + 1
            ));
        }
        let mut got = 0;
        for tok in line.split_whitespace() {
            got += 1;
            if got > ncols {
                continue;
            }
            match tok.parse::<f64>() {
                Ok(v) => values.push(v),
                Err(_) => {
                    return Err(format!(
                        "`{shown}` line {} (data row {}), column {got}: `{}` is not a number",
                        i + 1,
                        row + 1,
                        super::ranges::tame(tok)
                    ))
                }
            }
        }
        if got != ncols {
            return Err(format!(
                "`{shown}` line {} (data row {}): has {got} values, the header's ncols says {ncols} (one data row per line)",
                i + 1,
                row + 1
            ));
        }
        row_lines.push(i + 1);
    }
    if row_lines.len() != nrows {
        return Err(format!(
            "`{shown}`: has {} data rows, the header's nrows says {nrows}",
            row_lines.len()
        ));
    }
    Ok(AscGrid {
        ncols,
        nrows,
        corner: cx,
        xll,
        yll,
        cellsize,
        nodata,
        values,
        row_lines,
    })
}

fn text_of(shown: &str, bytes: Vec<u8>) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "`{shown}`: invalid UTF-8 at byte offset {}: an ESRI ASCII grid is text",
            e.utf8_error().valid_up_to()
        )
    })
}

/// Height grid from an `.asc` file: nodes at cell centres, no-data and non-finite cells
/// refused; rows flipped to run from the south.
fn height_asc(
    shown: &str,
    bytes: Vec<u8>,
    t: &TerrainSpec,
) -> Result<HeightGrid, (String, String)> {
    let field = |f: &str| format!("terrain.{f}");
    let text = text_of(shown, bytes).map_err(|m| (field("file"), m))?;
    let g = parse_asc(shown, &text).map_err(|m| (field("file"), m))?;
    if t.cell_m.is_some() {
        return Err((
            field("cell_m"),
            format!("is given by the header of `{shown}` (`cellsize`); leave cell_m out"),
        ));
    }
    if t.vertical_scale_m.is_some() {
        return Err((
            field("vertical_scale_m"),
            format!("is for PNG grids; `{shown}` holds metres, leave vertical_scale_m out"),
        ));
    }
    for (k, v) in g.values.iter().enumerate() {
        let (row, col) = (k / g.ncols, k % g.ncols);
        let nodata = g.nodata == Some(*v);
        if nodata || !v.is_finite() {
            return Err((
                field("file"),
                format!(
                    "`{shown}` line {} (data row {}), column {}: {} (every node needs a height: fill the gaps before loading)",
                    g.row_lines[row],
                    row + 1,
                    col + 1,
                    if nodata {
                        format!("is the no-data value {}", num(*v))
                    } else {
                        format!("is {}", num(*v))
                    }
                ),
            ));
        }
    }
    if g.nrows < 2 || g.ncols < 2 {
        return Err((
            field("file"),
            format!(
                "`{shown}`: a height grid needs at least 2 rows and 2 columns (got {} x {})",
                g.nrows, g.ncols
            ),
        ));
    }
    let half = if g.corner { 0.5 * g.cellsize } else { 0.0 };
    let origin = t
        .origin_m
        .map(DVec2::from)
        .unwrap_or(DVec2::new(g.xll + half, g.yll + half));
    for (k, v) in g.values.iter().enumerate() {
        let h = v + t.vertical_offset_m;
        if !(h.abs() <= MAX_GRID_HEIGHT_M) {
            let (row, col) = (k / g.ncols, k % g.ncols);
            return Err((
                field("file"),
                format!(
                    "`{shown}` line {} (data row {}), column {}: height {} m{} is beyond +-{} m, no ground's (check the units and the no-data value)",
                    g.row_lines[row],
                    row + 1,
                    col + 1,
                    num(h),
                    if t.vertical_offset_m != 0.0 { " (with terrain.vertical_offset_m)" } else { "" },
                    num(MAX_GRID_HEIGHT_M)
                ),
            ));
        }
    }
    let mut heights = Vec::with_capacity(g.values.len());
    for row in (0..g.nrows).rev() {
        let r = &g.values[row * g.ncols..(row + 1) * g.ncols];
        heights.extend(r.iter().map(|h| h + t.vertical_offset_m));
    }
    HeightGrid::new(g.nrows, g.ncols, g.cellsize, origin, heights)
        .map_err(|e| (field("file"), format!("`{shown}`: {e}")))
}

/// Height grid from a 16-bit greyscale PNG: `vertical_offset_m + vertical_scale_m * level`,
/// image row 0 the northern row.
fn height_png(
    shown: &str,
    bytes: Vec<u8>,
    t: &TerrainSpec,
) -> Result<HeightGrid, (String, String)> {
    let field = |f: &str| format!("terrain.{f}");
    let Some(scale) = t.vertical_scale_m else {
        return Err((
            field("vertical_scale_m"),
            format!("is required for the PNG grid `{shown}`: metres per grey level (e.g. 0.001)"),
        ));
    };
    let Some(cell) = t.cell_m else {
        return Err((
            field("cell_m"),
            format!("is required for the PNG grid `{shown}`: the distance between pixels (m)"),
        ));
    };
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), image::ImageFormat::Png);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_GRID_SIDE as u32);
    limits.max_image_height = Some(MAX_GRID_SIDE as u32);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| {
        (
            field("file"),
            format!("`{shown}`: not a readable PNG ({e})"),
        )
    })?;
    let image::DynamicImage::ImageLuma16(img) = img else {
        return Err((
            field("file"),
            format!(
                "`{shown}` is {:?}; a height PNG must be 16-bit greyscale (L16), e.g. `convert in.png -colorspace gray -depth 16 out.png`",
                img.color()
            ),
        ));
    };
    let (cols, rows) = (img.width() as usize, img.height() as usize);
    grid_size_ok(shown, rows, cols).map_err(|m| (field("file"), m))?;
    let raw = img.as_raw();
    // Every height lies between those of the lowest and highest grey levels present.
    let (lo, hi) = raw
        .iter()
        .fold((u16::MAX, 0u16), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    for level in [lo, hi] {
        let h = t.vertical_offset_m + scale * f64::from(level);
        if !(h.abs() <= MAX_GRID_HEIGHT_M) {
            let k = raw.iter().position(|&v| v == level).unwrap_or(0);
            return Err((
                field("file"),
                format!(
                    "`{shown}` pixel row {}, column {} (level {level}): height {} m (terrain.vertical_offset_m + terrain.vertical_scale_m x level) is beyond +-{} m, no ground's",
                    k / cols + 1,
                    k % cols + 1,
                    num(h),
                    num(MAX_GRID_HEIGHT_M)
                ),
            ));
        }
    }
    let mut heights = Vec::with_capacity(rows * cols);
    for row in (0..rows).rev() {
        let r = &raw[row * cols..(row + 1) * cols];
        heights.extend(
            r.iter()
                .map(|&v| t.vertical_offset_m + scale * f64::from(v)),
        );
    }
    let origin = t.origin_m.map(DVec2::from).unwrap_or(DVec2::ZERO);
    HeightGrid::new(rows, cols, cell, origin, heights)
        .map_err(|e| (field("file"), format!("`{shown}`: {e}")))
}

// --- terrain

fn feature_field(spec: &FeatureSpec, physics: &str) -> String {
    match (spec, physics) {
        (FeatureSpec::Plane { .. }, "heading") => "heading_deg".into(),
        (FeatureSpec::Plane { .. }, "grade") => "grade_percent".into(),
        (FeatureSpec::Plane { .. }, "cross_slope") => "cross_slope_percent".into(),
        _ => physics.into(),
    }
}

fn points(v: &[[f64; 2]]) -> Vec<DVec2> {
    v.iter().map(|p| DVec2::from(*p)).collect()
}

fn feature(f: &FeatureSpec) -> Feature {
    match f {
        FeatureSpec::Plane {
            origin_m,
            elevation_m,
            heading_deg,
            grade_percent,
            cross_slope_percent,
        } => Feature::Plane {
            origin_m: DVec2::from(*origin_m),
            elevation_m: *elevation_m,
            heading_rad: heading_deg.to_radians(),
            grade: grade_percent / 100.0,
            cross_slope: cross_slope_percent / 100.0,
        },
        FeatureSpec::Ditch {
            axis_m,
            depth_m,
            bottom_width_m,
            side_slope_h_per_v,
        } => Feature::Ditch {
            axis_m: points(axis_m),
            depth_m: *depth_m,
            bottom_width_m: *bottom_width_m,
            side_slope_h_per_v: *side_slope_h_per_v,
        },
        FeatureSpec::Bump {
            centre_m,
            height_m,
            radius_m,
        } => Feature::Bump {
            centre_m: DVec2::from(*centre_m),
            height_m: *height_m,
            radius_m: *radius_m,
        },
        FeatureSpec::Crown {
            axis_m,
            height_m,
            half_width_m,
        } => Feature::Crown {
            axis_m: points(axis_m),
            height_m: *height_m,
            half_width_m: *half_width_m,
        },
        FeatureSpec::Roughness {
            seed,
            wavelength_m,
            amplitude_m,
        } => Feature::Roughness {
            seed: *seed,
            wavelength_m: *wavelength_m,
            amplitude_m: *amplitude_m,
        },
    }
}

fn terrain(c: &mut Check, t: &TerrainSpec, base: &Path) -> Option<Terrain> {
    let mut ok = true;
    let grid = match &t.file {
        None => {
            for (f, given) in [
                ("vertical_scale_m", t.vertical_scale_m.is_some()),
                ("cell_m", t.cell_m.is_some()),
                ("origin_m", t.origin_m.is_some()),
            ] {
                if given {
                    c.fail(
                        format!("terrain.{f}"),
                        "describes a grid file, but terrain.file is not given",
                    );
                    ok = false;
                }
            }
            None
        }
        Some(name) => {
            let path = base.join(name);
            let shown = path.display().to_string();
            let ext = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase());
            let built = match ext.as_deref() {
                Some("asc") => read_file(&path)
                    .map_err(|m| ("terrain.file".to_string(), m))
                    .and_then(|b| height_asc(&shown, b, t)),
                Some("png") => read_file(&path)
                    .map_err(|m| ("terrain.file".to_string(), m))
                    .and_then(|b| height_png(&shown, b, t)),
                Some("tif" | "tiff") => Err((
                    "terrain.file".to_string(),
                    format!("`{shown}`: GeoTIFF is not read; convert it to an ESRI ASCII grid (`gdal_translate -of AAIGrid in.tif out.asc`) or a 16-bit PNG"),
                )),
                _ => Err((
                    "terrain.file".to_string(),
                    format!("`{shown}`: a height grid must be an ESRI ASCII grid (`.asc`) or a 16-bit greyscale PNG (`.png`)"),
                )),
            };
            match built {
                Ok(g) => Some(g),
                Err((field, m)) => {
                    c.fail(field, m);
                    ok = false;
                    None
                }
            }
        }
    };
    let mut features = Vec::with_capacity(t.features.len());
    for (i, fs) in t.features.iter().enumerate() {
        let f = feature(fs);
        let at = format!("terrain.features[{i}]");
        match f.check() {
            Ok(()) => features.push(f),
            Err(e) => {
                let path = match &e {
                    FeatureError::AxisTooShort { .. } => format!("{at}.axis_m"),
                    FeatureError::AxisNotFinite { index }
                    | FeatureError::AxisRepeated { index } => {
                        format!("{at}.axis_m[{index}]")
                    }
                    FeatureError::Bad { field, .. } => {
                        format!("{at}.{}", feature_field(fs, field))
                    }
                };
                c.fail(path, e.to_string());
                ok = false;
            }
        }
    }
    ok.then_some(Terrain { grid, features })
}

// --- soil map

fn soil_names() -> String {
    soils::names().join(", ")
}

/// A ring as written (closed: the last vertex repeats the first), without its closing vertex.
fn closed_ring(c: &mut Check, path: &str, v: &[[f64; 2]]) -> Option<Vec<DVec2>> {
    if v.len() < 4 {
        c.fail(
            path,
            format!(
                "has {} vertices; a polygon needs at least 3 distinct vertices and the first repeated at the end to close it",
                v.len()
            ),
        );
        return None;
    }
    let (first, last) = (v[0], v[v.len() - 1]);
    if first != last {
        c.fail(
            format!("{path}[{}]", v.len() - 1),
            format!(
                "the polygon does not close: its last vertex [{}, {}] must repeat the first [{}, {}]",
                num(last[0]),
                num(last[1]),
                num(first[0]),
                num(first[1])
            ),
        );
        return None;
    }
    Some(points(&v[..v.len() - 1]))
}

fn soil_map(c: &mut Check, m: &SoilMapSpec, base: &Path) -> Option<SoilMap> {
    match (&m.file, m.regions.is_empty()) {
        (Some(_), false) => {
            c.fail(
                "soil_map.file",
                "give soil_map.regions or soil_map.file (a label grid), not both",
            );
            None
        }
        (None, true) => {
            c.fail(
                "soil_map.regions",
                "is empty: give regions (polygons with a soil each) or soil_map.file (a label grid with a legend)",
            );
            None
        }
        (None, false) => regions(c, m),
        (Some(name), true) => labels(c, m, &base.join(name)),
    }
}

fn regions(c: &mut Check, m: &SoilMapSpec) -> Option<SoilMap> {
    let mut ok = true;
    for (f, given) in [
        ("origin_m", m.origin_m.is_some()),
        ("legend", !m.legend.is_empty()),
    ] {
        if given {
            c.fail(
                format!("soil_map.{f}"),
                "is for a label grid (soil_map.file); polygons are in world coordinates",
            );
            ok = false;
        }
    }
    let mut out = Vec::with_capacity(m.regions.len());
    for (i, r) in m.regions.iter().enumerate() {
        let at = format!("soil_map.regions[{i}]");
        let soil = preset_soil(&r.soil);
        if soil.is_none() {
            c.fail(
                format!("{at}.soil"),
                format!(
                    "unknown soil `{}`; allowed: {}",
                    super::ranges::tame(&r.soil),
                    soil_names()
                ),
            );
        }
        let outer = closed_ring(c, &format!("{at}.polygon_m"), &r.polygon_m);
        let holes: Vec<_> = r
            .holes_m
            .iter()
            .enumerate()
            .map(|(h, v)| closed_ring(c, &format!("{at}.holes_m[{h}]"), v))
            .collect();
        let (Some(soil), Some(outer)) = (soil, outer) else {
            ok = false;
            continue;
        };
        let Some(holes) = holes.into_iter().collect::<Option<Vec<_>>>() else {
            ok = false;
            continue;
        };
        match Polygon::new(outer, holes) {
            Ok(polygon) => out.push(SoilRegion { soil, polygon }),
            Err(e) => {
                let ring_path = |ring: Ring| match ring {
                    Ring::Outer => format!("{at}.polygon_m"),
                    Ring::Hole(h) => format!("{at}.holes_m[{h}]"),
                };
                let path = match &e {
                    SoilMapError::TooFewVertices { ring, .. } => ring_path(*ring),
                    SoilMapError::NotFinite { ring, vertex }
                    | SoilMapError::Repeated { ring, vertex } => {
                        format!("{}[{vertex}]", ring_path(*ring))
                    }
                    SoilMapError::SelfIntersecting { ring, edge_a, .. } => {
                        format!("{}[{edge_a}]", ring_path(*ring))
                    }
                    SoilMapError::HoleOutside { hole, vertex } => {
                        format!("{at}.holes_m[{hole}][{vertex}]")
                    }
                    _ => at.clone(),
                };
                c.fail(path, e.to_string());
                ok = false;
            }
        }
    }
    ok.then_some(SoilMap::Regions(out))
}

fn labels(c: &mut Check, m: &SoilMapSpec, path: &Path) -> Option<SoilMap> {
    let shown = path.display().to_string();
    let fail = |c: &mut Check, msg: String| {
        c.fail("soil_map.file", msg);
        None
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref() != Some("asc") {
        return fail(
            c,
            format!("`{shown}`: a label grid must be an ESRI ASCII grid (`.asc`) of whole numbers"),
        );
    }
    if m.legend.is_empty() {
        c.fail(
            "soil_map.legend",
            "is required with a label grid: each label to a soil, e.g. `1 = \"dry-sand\"`",
        );
        return None;
    }
    // Legend: label -> index into the soils.
    let mut keys: Vec<(i64, usize)> = Vec::new();
    let mut legend = Vec::new();
    let mut ok = true;
    for (k, name) in &m.legend {
        let label = k
            .parse::<i64>()
            .ok()
            .filter(|l| (0..=i64::from(u16::MAX)).contains(l));
        let Some(label) = label else {
            c.fail(
                format!("soil_map.legend.{k}"),
                "a label must be a whole number from 0 to 65535",
            );
            ok = false;
            continue;
        };
        match preset_soil(name) {
            Some(s) => {
                keys.push((label, legend.len()));
                legend.push(s);
            }
            None => {
                c.fail(
                    format!("soil_map.legend.{k}"),
                    format!(
                        "unknown soil `{}`; allowed: {}",
                        super::ranges::tame(name),
                        soil_names()
                    ),
                );
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let g = match read_file(path)
        .and_then(|b| text_of(&shown, b))
        .and_then(|t| parse_asc(&shown, &t))
    {
        Ok(g) => g,
        Err(msg) => return fail(c, msg),
    };
    // In file order (the first bad cell as the user reads the file), flipped after.
    let mut in_file = Vec::with_capacity(g.values.len());
    for row in 0..g.nrows {
        for col in 0..g.ncols {
            let v = g.values[row * g.ncols + col];
            if g.nodata == Some(v) {
                in_file.push(None);
                continue;
            }
            let found = keys
                .iter()
                .find(|(l, _)| v.fract() == 0.0 && *l as f64 == v)
                .map(|(_, i)| *i as u16);
            match found {
                Some(i) => in_file.push(Some(i)),
                None => {
                    return fail(
                        c,
                        format!(
                            "`{shown}` line {} (data row {}), column {}: label {} is not in soil_map.legend (labels: {}; the no-data value marks cells outside)",
                            g.row_lines[row],
                            row + 1,
                            col + 1,
                            num(v),
                            m.legend.keys().cloned().collect::<Vec<_>>().join(", ")
                        ),
                    )
                }
            }
        }
    }
    let mut cells = Vec::with_capacity(in_file.len());
    for row in (0..g.nrows).rev() {
        cells.extend_from_slice(&in_file[row * g.ncols..(row + 1) * g.ncols]);
    }
    let half = if g.corner { 0.0 } else { 0.5 * g.cellsize };
    let origin = m
        .origin_m
        .map(DVec2::from)
        .unwrap_or(DVec2::new(g.xll - half, g.yll - half));
    match LabelGrid::new(g.nrows, g.ncols, g.cellsize, origin, cells, legend.len()) {
        Ok(grid) => Some(SoilMap::Labels { grid, legend }),
        Err(e) => fail(c, format!("`{shown}`: {e}")),
    }
}

// --- route

/// How far the farthest wheel is from the rear axle centre (m): the margin a route keeps
/// from the terrain's edge.
fn wheel_reach_m(machine: &Machine) -> f64 {
    machine
        .wheels
        .iter()
        .map(|w| w.contact_in_truck.length())
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max)
}

/// To whole millimetres, inwards: for printing a range that must not look wider than it is.
fn mm_up(x: f64) -> f64 {
    (x * 1000.0).ceil() / 1000.0
}

fn mm_down(x: f64) -> f64 {
    (x * 1000.0).floor() / 1000.0
}

fn route(
    c: &mut Check,
    r: &RouteSectionSpec,
    terrain: Option<&Terrain>,
    machine: &Machine,
) -> Option<RouteSpec> {
    let spec = match RouteSpec::new(
        points(&r.waypoints_m),
        r.speed_m_per_s,
        r.start_time_s,
        r.corner_radius_m,
    ) {
        Ok(s) => s,
        Err(e) => {
            let path = match &e {
                RouteSpecError::TooFewWaypoints { .. } => "route.waypoints_m".to_string(),
                RouteSpecError::NotFinite { index, .. } | RouteSpecError::Repeated { index } => {
                    format!("route.waypoints_m[{index}]")
                }
                RouteSpecError::BadSpeed { .. } => "route.speed_m_per_s".into(),
                RouteSpecError::BadStart { .. } => "route.start_time_s".into(),
                RouteSpecError::BadCornerRadius { .. } => "route.corner_radius_m".into(),
            };
            c.fail(path, e.to_string());
            return None;
        }
    };
    let mut spec = spec;
    spec.speeds = r
        .speeds
        .iter()
        .map(|s| SpeedSection {
            from_m: s.from_m,
            speed_m_per_s: s.speed_m_per_s,
        })
        .collect();
    spec.limits = SpeedLimits {
        accel_m_per_s2: r.accel_m_per_s2.unwrap_or(DEFAULT_ACCEL_M_PER_S2),
        brake_m_per_s2: r.brake_m_per_s2.unwrap_or(DEFAULT_BRAKE_M_PER_S2),
    };
    // The geometry the drive needs, checked once here: segments, U-turns, corners that fit.
    let route = match Route::new(
        &spec.waypoints_m,
        spec.corner_radius_m.unwrap_or(0.0),
        spec.speed_m_per_s,
    ) {
        Ok(route) => route,
        Err(e) => {
            let (path, message) = route_geometry_issue(&e);
            c.fail(path, message);
            return None;
        }
    };
    // The speed sections on the rounded route, and the limits (both modes build from them).
    if !speed_sections_ok(c, &spec, route.length_m()) {
        return None;
    }
    if let Some((lo, hi)) = terrain.and_then(|t| t.extent()) {
        let reach = wheel_reach_m(machine);
        let (a, b) = (lo + DVec2::splat(reach), hi - DVec2::splat(reach));
        if a.x > b.x || a.y > b.y {
            // No waypoint can fit: say so, not a reversed range.
            let size = hi - lo;
            c.fail(
                "route.waypoints_m",
                format!(
                    "cannot stay on the terrain: the grid spans x {} to {}, y {} to {} ({} x {} m), and the wheels reach {} m from the rear axle centre, so the grid must be more than {} m wide and deep for any waypoint to fit (extend the grid)",
                    num(lo.x),
                    num(hi.x),
                    num(lo.y),
                    num(hi.y),
                    num(size.x),
                    num(size.y),
                    num((reach * 1000.0).round() / 1000.0),
                    num((2.0 * reach * 1000.0).round() / 1000.0),
                ),
            );
            return None;
        }
        let mut ok = true;
        for (i, w) in spec.waypoints_m.iter().enumerate() {
            if !(w.x >= a.x && w.x <= b.x && w.y >= a.y && w.y <= b.y) {
                c.fail(
                    format!("route.waypoints_m[{i}]"),
                    format!(
                        "[{}, {}] leaves the terrain: the grid spans x {} to {}, y {} to {}, and the wheels reach {} m from the rear axle centre, so waypoints must lie in x {} to {}, y {} to {} (extend the grid or move the waypoint)",
                        num(w.x),
                        num(w.y),
                        num(lo.x),
                        num(hi.x),
                        num(lo.y),
                        num(hi.y),
                        num((reach * 1000.0).round() / 1000.0),
                        num(mm_up(a.x)),
                        num(mm_down(b.x)),
                        num(mm_up(a.y)),
                        num(mm_down(b.y))
                    ),
                );
                ok = false;
            }
        }
        if !ok {
            return None;
        }
    }
    Some(spec)
}

/// Checks `[[route.speeds]]` against the route's length as driven (corners rounded) and the
/// ramped profile's limits; every issue goes to `c` naming its field.
fn speed_sections_ok(c: &mut Check, spec: &RouteSpec, length_m: f64) -> bool {
    let mut ok = true;
    let mut previous_m = 0.0;
    for (i, s) in spec.speeds.iter().enumerate() {
        let message = if !(s.from_m > 0.0) {
            Some(format!(
                "is {} m: a speed section starts above 0 m (route.speed_m_per_s holds from the start; give it the first section's speed instead)",
                num(s.from_m)
            ))
        } else if !(s.from_m > previous_m) {
            Some(format!(
                "is {} m, not after the section before it (from_m = {} m): list [[route.speeds]] in increasing from_m",
                num(s.from_m),
                num(previous_m)
            ))
        } else if !(s.from_m < length_m) {
            Some(format!(
                "is {} m, at or past the route's end: the route is {} m long as driven (corners rounded); give a from_m below that",
                num(s.from_m),
                num(mm_down(length_m))
            ))
        } else {
            None
        };
        if let Some(message) = message {
            c.fail(format!("route.speeds[{i}].from_m"), message);
            ok = false;
        }
        previous_m = previous_m.max(s.from_m);
    }
    if ok {
        // Any refusal left is the profile's own (a speed or limit the ranges let through).
        if let Err(e) = SpeedProfile::stepped(length_m, &spec.sections())
            .and_then(|_| SpeedProfile::ramped(length_m, &spec.sections(), spec.limits))
        {
            c.fail("route", e.to_string());
            ok = false;
        }
    }
    ok
}

/// The field and the message of a route the drive could not follow (the waypoints' own
/// checks, count and finiteness, are [`RouteSpec::new`]'s).
fn route_geometry_issue(e: &RouteError) -> (String, String) {
    let at = |i: usize| format!("route.waypoints_m[{i}]");
    match e {
        RouteError::ZeroLengthSegment { index, length_m } => (
            at(index + 1),
            format!(
                "is {} m from waypoint {index}, closer than the shortest segment a route takes ({} m): remove the repeated waypoint or move it apart",
                Sig(*length_m),
                Sig(MIN_SEGMENT_M)
            ),
        ),
        RouteError::Reversal { index } => (
            at(*index),
            "turns the route straight back on itself (a U-turn), which a truck driving forward cannot: add a waypoint to make a turn".into(),
        ),
        RouteError::CornerTooTight {
            index,
            radius_m,
            turn_deg,
            segment,
            needed_m,
            available_m,
        } => (
            at(*index),
            format!(
                "is a corner of radius {} m turning {:.1} deg, which needs {} m of the segment from waypoint {} to {}, which is {} m long (shared with the corner at its other end): lower route.corner_radius_m or move the waypoints apart",
                Sig(*radius_m),
                turn_deg,
                Sig(*needed_m),
                segment.0,
                segment.1,
                Sig(*available_m)
            ),
        ),
        RouteError::BadCornerRadius { .. } => ("route.corner_radius_m".into(), e.to_string()),
        RouteError::BadSpeed { .. } => ("route.speed_m_per_s".into(), e.to_string()),
        RouteError::NotFinite { index } => (at(*index), e.to_string()),
        _ => ("route.waypoints_m".into(), e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASC: &str = "ncols 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 2\nNODATA_value -9999\n1 2 3\n4 5 6\n";

    #[test]
    fn an_asc_header_and_rows_are_read_as_written() {
        let g = parse_asc("g.asc", ASC).unwrap();
        assert_eq!((g.ncols, g.nrows, g.corner), (3, 2, true));
        assert_eq!(
            (g.xll, g.yll, g.cellsize, g.nodata),
            (100.0, 200.0, 2.0, Some(-9999.0))
        );
        assert_eq!(g.values, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(g.row_lines, vec![7, 8]);
    }

    #[test]
    fn an_asc_grid_becomes_nodes_at_cell_centres_rows_from_the_south() {
        let t = TerrainSpec {
            vertical_offset_m: 10.0,
            ..Default::default()
        };
        let g = height_asc("g.asc", ASC.as_bytes().to_vec(), &t).unwrap();
        // The file's first row is the northern one; nodes at the cell centres.
        assert_eq!(g.origin_m(), DVec2::new(101.0, 201.0));
        assert_eq!(g.elevation_m(DVec2::new(101.0, 201.0)), 14.0);
        assert_eq!(g.elevation_m(DVec2::new(105.0, 203.0)), 13.0);
    }

    #[test]
    fn asc_size_errors_name_the_line_and_row() {
        let e = parse_asc("g.asc", &ASC.replace("4 5 6", "4 5")).unwrap_err();
        assert!(
            e.contains("g.asc` line 8 (data row 2)") && e.contains("has 2 values"),
            "{e}"
        );
        let e = parse_asc("g.asc", &ASC.replace("4 5 6\n", "")).unwrap_err();
        assert!(
            e.contains("has 1 data rows") && e.contains("nrows says 2"),
            "{e}"
        );
        let e = parse_asc("g.asc", &ASC.replace("cellsize 2", "cellsize 0")).unwrap_err();
        assert!(e.contains("line 5") && e.contains("cellsize"), "{e}");
        let e = parse_asc("g.asc", &ASC.replace("cellsize 2", "cellsize 2\nNCOLS 3")).unwrap_err();
        assert!(
            e.contains("line 6") && e.contains("given again (first on line 1)"),
            "{e}"
        );
        let e = parse_asc("g.asc", &format!("{ASC}7 8 9\n")).unwrap_err();
        assert!(e.contains("line 9") && e.contains("more data rows"), "{e}");
    }
}
