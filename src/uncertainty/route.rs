//! `--over route`: the scenario's `[route]` driven once per soil sample, each stage (a drive
//! step of `stage_m`) one point of the study.
//!
//! Per sample: the scenario's `[soil]` and every `[soil_map]` soil scattered by the same draw
//! (the same quantile rank `u` per parameter, each soil through its own distribution centred on
//! its own value, [`Scatter::apply`]), then the whole drive of `physics::terrain::drive` at the
//! stage step over virgin ground: per stage its footing (attitude and per-wheel soil), statics,
//! tires and the multi-pass rule on the front wheels' ruts, exactly as `boomsim drive` at that
//! step. The events per stage are those of [`outcome_of`] on the step's result (rollover
//! included: on a route the footing, not the soil, decides it, unless sinkage is coupled).
//! A drive the model stops on a sample's soil counts the stage where it stopped and all later
//! ones as failed for that sample.

use super::eval::{outcome_of, SampleOutcome, Sampler, FAILED};
use super::scatter::Scatter;
use crate::physics::terrain::drive::{self, Drive, DriveError};
use crate::physics::terrain::route::Route;
use crate::physics::terrain::soil_map::SoilMap;
use crate::physics::terrain::Terrain;
use crate::physics::{Machine, Pose};
use crate::scenario::Scenario;

/// Why a route study cannot start.
#[derive(Debug, thiserror::Error)]
pub enum RouteStudyError {
    /// The scenario has no `[route]`; the scenario's name.
    #[error("--over route: scenario `{0}` has no [route]; use --over fig4 or pose-grid, or add a route (docs/terrain.md)")]
    NoRoute(String),
    /// The route could not be built.
    #[error("--over route: {0}")]
    Drive(#[from] crate::report::drive::DriveRunError),
    /// The drive on the nominal soil stops.
    #[error("--over route: the drive on the nominal soil stops: {0}")]
    Nominal(#[from] DriveError),
    /// A stage length below the least drive step; the value given, m.
    #[error("--stage-m {0} must be at least {min} m", min = drive::MIN_STEP_M)]
    BadStage(f64),
}

/// A route prepared for sampling.
pub struct RouteStudy<'a> {
    /// The scenario (machine, route, terrain, soil map).
    pub sc: &'a Scenario,
    /// The soil's scatter.
    pub scatter: &'a Scatter,
    route: Route,
    /// Route length per stage, m.
    pub stage_m: f64,
    /// Route distance of each stage (m).
    pub distances_m: Vec<f64>,
    /// The boom pose at each stage.
    pub poses: Vec<Pose>,
}

fn scatter_map(m: &SoilMap, s: &Scatter, draw: &super::scatter::Draw) -> SoilMap {
    let mut m = m.clone();
    match &mut m {
        SoilMap::Regions(r) => r.iter_mut().for_each(|r| r.soil = s.apply(&r.soil, draw)),
        SoilMap::Labels { legend, .. } => legend.iter_mut().for_each(|l| *l = s.apply(l, draw)),
    }
    m
}

/// The scenario's route length (m) and the stages of a study at `stage_m` (the drive's steps,
/// the route's end included), counted in f64 before any step is driven.
pub fn stage_count(sc: &Scenario, stage_m: f64) -> Result<(f64, f64), RouteStudyError> {
    if sc.route.is_none() {
        return Err(RouteStudyError::NoRoute(sc.name.clone()));
    }
    if !(stage_m >= drive::MIN_STEP_M) {
        return Err(RouteStudyError::BadStage(stage_m));
    }
    let length_m = crate::report::drive::route_of(sc)?.length_m();
    Ok((length_m, (length_m / stage_m - 1e-9).ceil().max(0.0) + 1.0))
}

impl<'a> RouteStudy<'a> {
    /// Drives the route once on the nominal soils to find the stages.
    pub fn new(
        sc: &'a Scenario,
        scatter: &'a Scatter,
        stage_m: f64,
    ) -> Result<RouteStudy<'a>, RouteStudyError> {
        if sc.route.is_none() {
            return Err(RouteStudyError::NoRoute(sc.name.clone()));
        }
        if !(stage_m >= drive::MIN_STEP_M) {
            return Err(RouteStudyError::BadStage(stage_m));
        }
        let route = crate::report::drive::route_of(sc)?;
        let mut study = RouteStudy {
            sc,
            scatter,
            route,
            stage_m,
            distances_m: Vec::new(),
            poses: Vec::new(),
        };
        let mut d = Vec::new();
        let mut p = Vec::new();
        study.drive_with(&sc.machine, sc.soil_map.as_deref(), |s| {
            d.push(s.route_distance_m);
            p.push(s.result.pose);
        })?;
        study.distances_m = d;
        study.poses = p;
        Ok(study)
    }

    fn drive_with(
        &self,
        machine: &Machine,
        soil_map: Option<&SoilMap>,
        mut on: impl FnMut(&drive::DriveStep),
    ) -> Result<usize, DriveError> {
        let flat = Terrain::default();
        let surface: &Terrain = self.sc.terrain.as_deref().unwrap_or(&flat);
        let state_at = |t: f64| self.sc.animation.state_at(t);
        let d = Drive {
            machine,
            surface,
            soil_map,
            route: &self.route,
            start_time_s: self.sc.route.as_ref().map_or(0.0, |r| r.start_time_s),
            state_at: &state_at,
        };
        let mut ruts =
            crate::physics::terrain::ruts::RutField::new(drive::RUT_CELL_M).map_err(|source| {
                DriveError::Rut {
                    distance_m: 0.0,
                    source,
                }
            })?;
        drive::drive(&d, self.stage_m, &mut ruts, |s| {
            on(s);
            Ok::<(), DriveError>(())
        })
    }
}

impl Sampler for RouteStudy<'_> {
    fn scatter(&self) -> &Scatter {
        self.scatter
    }

    fn machine(&self) -> &Machine {
        &self.sc.machine
    }

    fn poses(&self) -> &[Pose] {
        &self.poses
    }

    fn sample(&self, sample: u64) -> SampleOutcome {
        let draw = self.scatter.draw(sample);
        let mut m = self.sc.machine.clone();
        m.soil = self.scatter.apply(&m.soil, &draw);
        let map = self
            .sc
            .soil_map
            .as_deref()
            .map(|s| scatter_map(s, self.scatter, &draw));
        let n = self.poses.len();
        let mut flags = Vec::with_capacity(n);
        let mut rx_n = Vec::with_capacity(n);
        // A stop of the model leaves the rest of the stages failed.
        let _ = self.drive_with(&m, map.as_ref(), |s| {
            if flags.len() < n {
                flags.push(outcome_of(&s.result));
                rx_n.push(s.result.total_rolling_resistance_n);
            }
        });
        flags.resize(n, FAILED);
        rx_n.resize(n, f64::NAN);
        SampleOutcome {
            flags,
            rx_n,
            series_tires: 0,
        }
    }
}
