//! The check report, as `boomsim check` writes it: both cases of the standard over the pose
//! grid, the worst pose of each rendered to a PNG ([`crate::output::still`]), and
//! `check.json`, all in one output folder.

use std::path::PathBuf;

use serde::Serialize;

use super::{pose_grid, run_case, Case, CaseResult};
use crate::output::still::{render_still_with, still_renderer_options, StillError};
use crate::output::OutputError;
use crate::output::{finite_json, png, preflight, remove_stale_partials, write_atomic};
use crate::render::{AdapterChoice, Renderer};
use crate::report::PoseRecord;
use crate::scenario::Scenario;
use crate::sweep::grid::{GridError, GridSpec};

/// The worst pose's image of the level case.
pub(crate) const WORST_LEVEL_PNG: &str = "worst_level.png";
/// The worst pose's image of the slope case.
pub(crate) const WORST_SLOPE_PNG: &str = "worst_slope.png";

/// The file name of a case's worst-pose image: `WORST_LEVEL_PNG` or `WORST_SLOPE_PNG`.
pub(crate) fn worst_png(case: &Case) -> &'static str {
    if case.slope_deg == 0.0 {
        WORST_LEVEL_PNG
    } else {
        WORST_SLOPE_PNG
    }
}

/// Why the stability check could not run or write its files.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A number of downhill directions outside [1, 360]; the value given.
    #[error("directions must be in [1, 360] (got {0})")]
    Directions(usize),
    /// The machine has no rated platform load.
    #[error("{origin}: boom.rated_platform_load_kg is 0; the check multiplies the rated platform load, so set it (kg, > 0)")]
    NoRatedLoad {
        /// The scenario's source.
        origin: String,
    },
    /// A case's pose grid could not be built.
    #[error("checking `{name}`")]
    Grid {
        /// The case's name.
        name: String,
        /// What the grid reported.
        #[source]
        source: GridError,
    },
    /// Writing `check.json` failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Rendering a case's worst pose failed.
    #[error("rendering the worst pose of `{case}`")]
    Worst {
        /// The case's name.
        case: String,
        /// What the still reported.
        #[source]
        source: StillError,
    },
}

/// What the check does, and where its files go.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// The pose grid checked (its angle and extension steps).
    pub grid: GridSpec,
    /// Downhill directions tried for the slope case, evenly around the truck (1 to 360).
    pub directions: usize,
    /// Refuse a grid of more poses than this.
    pub max_poses: u64,
    /// The folder of `check.json` and the worst poses' PNGs.
    pub out_dir: PathBuf,
    /// Render the worst pose of each case to a PNG on this adapter; `None`: no PNGs.
    pub render: Option<AdapterChoice>,
}

/// One case of `check.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CaseRecord {
    /// The case's name, as the report prints it (`level firm ground, 1.5 x rated load, every
    /// position`, ...).
    pub name: String,
    /// The load as a multiple of the rated platform load.
    pub load_factor: f64,
    /// The payload checked, kg.
    pub payload_kg: f64,
    /// The slope of the case, deg (0: level).
    pub slope_deg: f64,
    /// Whether every pose kept a stability margin of at least 0.
    pub passed: bool,
    /// Poses evaluated (times directions for the slope case).
    pub poses_checked: u64,
    /// The smallest stability margin found, m.
    pub worst_margin_m: f64,
    /// Its tipping edge, named.
    pub worst_edge: String,
    /// Its pose, user units.
    pub worst_pose: PoseRecord,
    /// The downhill direction of the worst case in the truck frame, deg; `None` on level ground.
    pub worst_downhill_deg: Option<f64>,
    /// The worst case's side tilt, deg.
    pub worst_side_tilt_deg: f64,
    /// The worst case's inclination, deg.
    pub worst_inclination_deg: f64,
    /// The worst pose rendered, relative to the output folder.
    pub worst_png: Option<String>,
}

/// `check.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CheckRecord {
    /// The scenario's name.
    pub scenario: String,
    /// The machine's rated platform load, kg.
    pub rated_platform_load_kg: f64,
    /// The grid's steps.
    pub grid: GridSpec,
    /// Poses on the grid (each case evaluates each of them, the slope case once per direction).
    pub grid_poses: u64,
    /// Whether every case passed.
    pub passed: bool,
    /// The cases, in the standard's order.
    pub cases: Vec<CaseRecord>,
    /// Wall time, s.
    pub elapsed_s: f64,
}

/// What [`run_check`] did.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// What `check.json` holds.
    pub record: CheckRecord,
    /// The cases' results, in the order of [`Case::standard`].
    pub results: Vec<CaseResult>,
    /// `check.json` as written.
    pub json: String,
    /// Where `check.json` was written.
    pub json_path: PathBuf,
    /// The PNGs written (empty without rendering).
    pub pngs: Vec<PathBuf>,
}

/// Runs both cases of [`Case::standard`] over the grid, renders each case's worst pose (with
/// its load and its ground) to `worst_level.png` / `worst_slope.png`, and writes
/// `check.json` into `opts.out_dir`. Every output path is checked before the work.
pub fn run_check(sc: &Scenario, opts: &CheckOptions) -> Result<CheckReport, ReportError> {
    if !(1..=360).contains(&opts.directions) {
        return Err(ReportError::Directions(opts.directions));
    }
    let rated = sc.machine.boom.rated_platform_load_kg;
    if rated <= 0.0 {
        return Err(ReportError::NoRatedLoad {
            origin: sc.origin.clone(),
        });
    }
    let grid =
        pose_grid(&sc.machine, opts.grid, opts.max_poses).map_err(|source| ReportError::Grid {
            name: sc.name.clone(),
            source,
        })?;
    let dir = &opts.out_dir;
    let json_path = dir.join("check.json");
    let mut outputs = vec![json_path.clone()];
    if opts.render.is_some() {
        outputs.extend(Case::standard().iter().map(|c| dir.join(worst_png(c))));
    }
    preflight(&outputs)?;
    remove_stale_partials(dir)?;
    let start = std::time::Instant::now();
    let results: Vec<CaseResult> = Case::standard()
        .iter()
        .map(|c| run_case(&sc.machine, c, &grid, opts.directions))
        .collect();
    let elapsed_s = start.elapsed().as_secs_f64();
    let mut record = CheckRecord {
        scenario: sc.name.clone(),
        rated_platform_load_kg: rated,
        grid: opts.grid,
        grid_poses: grid.n_poses(),
        passed: results.iter().all(|r| r.passed),
        cases: results
            .iter()
            .map(|r| CaseRecord {
                name: r.case.name.clone(),
                load_factor: r.case.load_factor,
                payload_kg: r.case.load_factor * rated,
                slope_deg: r.case.slope_deg,
                passed: r.passed,
                poses_checked: r.poses_checked,
                worst_margin_m: r.worst_margin_m,
                worst_edge: r.worst_edge.clone(),
                worst_pose: PoseRecord::from(&r.worst_pose),
                worst_downhill_deg: r.worst_downhill_deg,
                worst_side_tilt_deg: r.worst_ground.side_tilt_rad.to_degrees(),
                worst_inclination_deg: r.worst_ground.inclination_rad.to_degrees(),
                worst_png: None,
            })
            .collect(),
        elapsed_s,
    };
    let mut pngs = Vec::new();
    if let Some(adapter) = opts.render {
        // One renderer for both stills (same size), opened only here.
        let mut renderer: Option<Renderer> = None;
        for (i, r) in results.iter().enumerate() {
            let name = worst_png(&r.case);
            let path = dir.join(name);
            let img = render_worst(sc, r, adapter, &mut renderer).map_err(|source| {
                ReportError::Worst {
                    case: r.case.name.clone(),
                    source,
                }
            })?;
            png::write_frame(&path, &img)?;
            record.cases[i].worst_png = Some(name.to_string());
            pngs.push(path);
        }
    }
    let json = finite_json(&json_path, &record)?;
    write_atomic(&json_path, json.as_bytes())?;
    Ok(CheckReport {
        record,
        results,
        json,
        json_path,
        pngs,
    })
}

/// The scenario as the worst pose of a case stands: that case's load in the bucket, that
/// case's ground, the worst pose as its `[pose]` and as its whole animation (one keyframe,
/// no creep), its spec changed with it ([`Scenario::standing`]).
pub fn worst_scenario(sc: &Scenario, r: &CaseResult) -> Scenario {
    sc.standing(
        r.case.load_factor * sc.machine.boom.rated_platform_load_kg,
        r.worst_ground,
        r.worst_pose,
    )
}

/// Renders the worst pose of a case (its load, its ground), opening `renderer` if need be.
fn render_worst(
    sc: &Scenario,
    r: &CaseResult,
    adapter: AdapterChoice,
    renderer: &mut Option<Renderer>,
) -> Result<image::RgbaImage, StillError> {
    let one = worst_scenario(sc, r);
    let renderer = match renderer {
        Some(r) => r,
        None => renderer
            .insert(Renderer::new(still_renderer_options(sc, adapter)).map_err(StillError::from)?),
    };
    render_still_with(renderer, &one, &r.worst_pose, sc.render.camera())
}
