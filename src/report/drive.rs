//! A drive along a scenario's route as records: one [`DriveRecord`] per route step (the keys of
//! `solve --json`, flattened, plus where the truck is and what the ground did to each wheel),
//! the events that fire at each step, and a [`DriveSummary`] of the whole drive.
//!
//! `boomsim drive` writes the records to `route.csv` (through [`crate::output::columns`], the
//! table `frames.csv` uses) and `route.json`; `solve --at-m` prints the record at one distance;
//! `figure route` plots them. The physics is [`crate::physics::terrain::drive`]; this module
//! binds it to a [`Scenario`] (its terrain, soil map, route, `[animation]` keyframes and
//! `[safety]` threshold) and names the results.

use serde::Serialize;

use super::SolveRecord;
use crate::events::{Event, EventDetector, EventKind};
use crate::output::frames_data::{kind_name, EventRecord};
use crate::physics::terrain::drive::{self, Drive, DriveError, DriveStep, RUT_CELL_M};
use crate::physics::terrain::route::{Route, RouteError};
use crate::physics::terrain::ruts::{RutError, RutField};
use crate::physics::terrain::Terrain;
use crate::physics::WheelId;
use crate::scenario::Scenario;

/// Why a scenario could not be driven. Each says how to fix it.
/// Why a scenario could not be driven. Each says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveRunError {
    /// The scenario has no `[route]`.
    #[error("scenario {name} has no [route]: add one (waypoints_m, speed_m_per_s; docs/terrain.md) to drive it")]
    NoRoute {
        /// The scenario's name.
        name: String,
    },
    /// The `[route]` does not make a route.
    #[error("[route]: {0}")]
    Route(#[from] RouteError),
    /// The rut field could not be built.
    #[error("rut field: {0}")]
    Rut(#[from] RutError),
    /// The drive stopped at a step.
    #[error(transparent)]
    Drive(#[from] DriveError),
}

/// One wheel's ground at one step. `compaction_resistance_n`, `sinkage_m` and
/// `rolling_resistance_n` of the step's `wheels` are after the multi-pass rule; these are the
/// rest of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelGroundRecord {
    /// The wheel's name (`front_left`, ...).
    pub name: &'static str,
    /// `H(X, Y)` at the wheel's ground point (m).
    pub ground_elevation_m: f64,
    /// The soil there (the soil map's, or the scenario's).
    pub soil: String,
    /// Mean deepest sinkage under the footprint before this pass, `z_prev` (m).
    pub rut_depth_before_m: f64,
    /// The ground point above the fitted plane along its normal, `e_i` (m).
    pub ground_offset_m: f64,
    /// The sinkage the wheel would make in virgin soil, `z0` (m).
    pub virgin_sinkage_m: f64,
    /// `z0 <= z_prev`: the wheel rides in the rut and compacts nothing.
    pub in_rut: bool,
}

/// One route step as written to `route.json`: where, when and how the truck stands, then
/// exactly the keys of `solve --json`, then the wheels' ground and the events at this step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DriveRecord {
    /// Step index, from 0 at the route's start.
    pub step: usize,
    /// Distance along the route, m.
    pub route_distance_m: f64,
    /// On the `[animation]` clock (s).
    pub time_s: f64,
    /// The truck frame origin (ground under the rear axle centre), world x, y, z (m).
    pub position_m: [f64; 3],
    /// From east, counter-clockwise (deg), unwrapped along the route.
    pub heading_deg: f64,
    /// The fitted plane's inclination: positive nose up (deg).
    pub pitch_deg: f64,
    /// The fitted plane's side tilt: positive when the left side is lower (deg).
    pub roll_deg: f64,
    /// The pose solved at this step, with the keys of `solve --json`.
    #[serde(flatten)]
    pub solve: SolveRecord,
    /// Each wheel's ground at this step.
    pub ground: Vec<WheelGroundRecord>,
    /// The events at this step.
    pub events: Vec<EventRecord>,
}

/// Where the truck stands at a route step, as [`DriveRecord`] and the frames of a route render
/// (`frames.json`) name it: the one builder of these keys.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoutePlaceRecord {
    /// Distance along the route, m.
    pub route_distance_m: f64,
    /// The truck frame origin (ground under the rear axle centre), world x, y, z (m).
    pub position_m: [f64; 3],
    /// From east, counter-clockwise (deg), unwrapped along the route.
    pub heading_deg: f64,
    /// The fitted plane's inclination: positive nose up (deg).
    pub pitch_deg: f64,
    /// The fitted plane's side tilt: positive when the left side is lower (deg).
    pub roll_deg: f64,
}

impl RoutePlaceRecord {
    /// The place record of a drive step.
    pub fn of(s: &DriveStep<'_>) -> Self {
        Self {
            route_distance_m: s.route_distance_m,
            position_m: s.position_in_world.to_array(),
            heading_deg: s.heading_rad.to_degrees(),
            pitch_deg: s.result.ground.inclination_rad.to_degrees(),
            roll_deg: s.result.ground.side_tilt_rad.to_degrees(),
        }
    }
}

/// The four wheels' ground records of a step, in [`WheelId::ALL`] order (`route.json`'s and
/// `frames.json`'s `ground`).
pub(crate) fn wheel_ground_records(s: &DriveStep<'_>) -> Vec<WheelGroundRecord> {
    WheelId::ALL
        .iter()
        .map(|&w| {
            let g = &s.wheels[w.index()];
            WheelGroundRecord {
                name: w.name(),
                ground_elevation_m: g.ground_point_in_world.z,
                soil: g.soil.name.clone(),
                rut_depth_before_m: g.pass.rut_depth_m,
                ground_offset_m: g.ground_offset_m,
                virgin_sinkage_m: g.pass.virgin_sinkage_m,
                in_rut: g.pass.in_rut,
            }
        })
        .collect()
}

impl DriveRecord {
    /// The record of a drive step and its events.
    pub fn new(s: &DriveStep<'_>, events: &[Event]) -> Self {
        let place = RoutePlaceRecord::of(s);
        Self {
            step: s.index,
            route_distance_m: place.route_distance_m,
            time_s: s.time_s,
            position_m: place.position_m,
            heading_deg: place.heading_deg,
            pitch_deg: place.pitch_deg,
            roll_deg: place.roll_deg,
            solve: SolveRecord::from(&s.result),
            ground: wheel_ground_records(s),
            events: events.iter().cloned().map(EventRecord::from).collect(),
        }
    }

    /// The row of `route.csv`: the same keys, the events as their kinds.
    pub fn csv_row(&self) -> DriveCsvRow<'_> {
        DriveCsvRow {
            step: self.step,
            route_distance_m: self.route_distance_m,
            time_s: self.time_s,
            position_m: self.position_m,
            heading_deg: self.heading_deg,
            pitch_deg: self.pitch_deg,
            roll_deg: self.roll_deg,
            solve: &self.solve,
            ground: &self.ground,
            events: self
                .events
                .iter()
                .map(|e| kind_name(e.event.kind))
                .collect(),
        }
    }
}

/// A [`DriveRecord`] as a `route.csv` row (events as their kinds, joined by `|` in the cell).
#[derive(Debug, Serialize)]
pub struct DriveCsvRow<'a> {
    step: usize,
    route_distance_m: f64,
    time_s: f64,
    position_m: [f64; 3],
    heading_deg: f64,
    pitch_deg: f64,
    roll_deg: f64,
    #[serde(flatten)]
    solve: &'a SolveRecord,
    ground: &'a [WheelGroundRecord],
    events: Vec<String>,
}

/// A value at a place on the route.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AtDistance {
    /// The value, in the unit of the key holding it.
    pub value: f64,
    /// Where on the route, m.
    pub route_distance_m: f64,
    /// The wheel, for wheel values.
    pub wheel: Option<&'static str>,
}

/// The whole drive in a few numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DriveSummary {
    /// Route length, m.
    pub route_length_m: f64,
    /// Steps driven.
    pub steps: usize,
    /// Route distance between steps, m.
    pub step_m: f64,
    /// The largest wheel load (N) and where; `None` for a drive of no steps.
    pub max_wheel_load_n: Option<AtDistance>,
    /// The smallest wheel load (N) and where; `None` for a drive of no steps.
    pub min_wheel_load_n: Option<AtDistance>,
    /// Where a wheel lifted off (the `lift_off` events).
    pub lift_offs: Vec<AtDistance>,
    /// The lowest stability margin (m) and where; `None` for a drive of no steps.
    pub lowest_stability_margin_m: Option<AtDistance>,
    /// The first rollover, if any.
    pub rollover_at_m: Option<f64>,
    /// Where a wheel became immobilised (the `immobilised` events).
    pub immobilised: Vec<AtDistance>,
    /// Work against the total rolling resistance over the route (J), trapezoidal in distance.
    pub rolling_energy_j: f64,
    /// `rolling_energy_j / route_length_m`: the mean total rolling resistance (J/m = N).
    pub energy_per_m_j: f64,
    /// Events over the drive.
    pub events: usize,
}

/// Folds records into a [`DriveSummary`].
#[derive(Debug, Clone)]
struct Summariser {
    s: DriveSummary,
    last: Option<(f64, f64)>,
}

impl Summariser {
    fn new(length_m: f64, step_m: f64) -> Self {
        Self {
            s: DriveSummary {
                route_length_m: length_m,
                steps: 0,
                step_m,
                max_wheel_load_n: None,
                min_wheel_load_n: None,
                lift_offs: Vec::new(),
                lowest_stability_margin_m: None,
                rollover_at_m: None,
                immobilised: Vec::new(),
                rolling_energy_j: 0.0,
                energy_per_m_j: 0.0,
                events: 0,
            },
            last: None,
        }
    }

    fn add(&mut self, r: &DriveRecord) {
        let s = &mut self.s;
        let d = r.route_distance_m;
        s.steps += 1;
        for w in &r.solve.wheels {
            let name = WheelId::ALL
                .into_iter()
                .find(|id| id.name() == w.name)
                .map(|id| id.name());
            let here = AtDistance {
                value: w.normal_load_n,
                route_distance_m: d,
                wheel: name,
            };
            if s.max_wheel_load_n
                .as_ref()
                .is_none_or(|m| w.normal_load_n > m.value)
            {
                s.max_wheel_load_n = Some(here.clone());
            }
            if s.min_wheel_load_n
                .as_ref()
                .is_none_or(|m| w.normal_load_n < m.value)
            {
                s.min_wheel_load_n = Some(here);
            }
        }
        let margin = r.solve.stability_margin_m;
        if s.lowest_stability_margin_m
            .as_ref()
            .is_none_or(|m| margin < m.value)
        {
            s.lowest_stability_margin_m = Some(AtDistance {
                value: margin,
                route_distance_m: d,
                wheel: None,
            });
        }
        for e in &r.events {
            s.events += 1;
            let at = AtDistance {
                value: e.event.stability_margin_m,
                route_distance_m: d,
                wheel: e.event.wheel,
            };
            match e.event.kind {
                EventKind::LiftOff => s.lift_offs.push(at),
                EventKind::Immobilised => s.immobilised.push(at),
                EventKind::Rollover if s.rollover_at_m.is_none() => s.rollover_at_m = Some(d),
                _ => {}
            }
        }
        let rx = r.solve.total_rolling_resistance_n;
        if let Some((d0, rx0)) = self.last {
            s.rolling_energy_j += 0.5 * (rx0 + rx) * (d - d0);
        }
        self.last = Some((d, rx));
    }

    fn finish(mut self) -> DriveSummary {
        let s = &mut self.s;
        s.energy_per_m_j = if s.route_length_m > 0.0 {
            s.rolling_energy_j / s.route_length_m
        } else {
            self.last.map_or(0.0, |l| l.1)
        };
        self.s
    }
}

/// The scenario's route, built for driving (corners rounded with its corner radius).
pub fn route_of(sc: &Scenario) -> Result<Route, DriveRunError> {
    let spec = sc.route.as_ref().ok_or_else(|| DriveRunError::NoRoute {
        name: sc.name.clone(),
    })?;
    Ok(Route::new(
        &spec.waypoints_m,
        spec.corner_radius_m.unwrap_or(0.0),
        spec.speed_m_per_s,
    )?)
}

/// Runs `f` with the scenario's [`Drive`]: its machine, terrain (or the plane `z = 0`), soil
/// map, route, start time and `[animation]` keyframes.
fn with_drive<T, E: From<DriveRunError>>(
    sc: &Scenario,
    f: impl FnOnce(&Drive<'_>) -> Result<T, E>,
) -> Result<T, E> {
    let route = route_of(sc)?;
    let flat = Terrain::default();
    let surface: &Terrain = sc.terrain.as_deref().unwrap_or(&flat);
    let pose_at = |t: f64| sc.animation.pose_at(t);
    let d = Drive {
        machine: &sc.machine,
        surface,
        soil_map: sc.soil_map.as_deref(),
        route: &route,
        start_time_s: sc.route.as_ref().map_or(0.0, |r| r.start_time_s),
        pose_at: &pose_at,
    };
    f(&d)
}

/// A fresh rut field with the drive's cell size.
pub fn virgin_ground() -> Result<RutField, DriveRunError> {
    Ok(RutField::new(RUT_CELL_M)?)
}

/// The drive stopped by the model, or by the caller's record sink.
enum Stop<E> {
    Model(DriveError),
    Caller(E),
}

impl<E> From<DriveError> for Stop<E> {
    fn from(e: DriveError) -> Self {
        Stop::Model(e)
    }
}

/// Drives the scenario's route at `step_m` over `ruts` (virgin: [`virgin_ground`]; pass the
/// same field again for a second pass), each step's record (events included) to `on_record`
/// as it is made; returns the summary.
pub fn drive_scenario<E: From<DriveRunError>>(
    sc: &Scenario,
    step_m: f64,
    ruts: &mut RutField,
    mut on_record: impl FnMut(&DriveRecord) -> Result<(), E>,
) -> Result<DriveSummary, E> {
    with_drive(sc, |d| {
        let mut detector = EventDetector::new(sc.safety.margin_threshold_m());
        let mut summary = Summariser::new(d.route.length_m(), step_m);
        let driven = drive::drive(d, step_m, ruts, |s| {
            let events = detector.step(s.index, s.time_s, &s.result);
            let rec = DriveRecord::new(s, &events);
            summary.add(&rec);
            on_record(&rec).map_err(Stop::Caller)
        });
        match driven {
            Ok(_) => Ok(summary.finish()),
            Err(Stop::Model(e)) => Err(E::from(DriveRunError::Drive(e))),
            Err(Stop::Caller(e)) => Err(e),
        }
    })
}

/// [`drive_scenario`] over virgin ground, collecting the records (a short route).
pub fn drive_scenario_collect(
    sc: &Scenario,
    step_m: f64,
) -> Result<(Vec<DriveRecord>, DriveSummary), DriveRunError> {
    let mut ruts = virgin_ground()?;
    let mut records = Vec::new();
    let summary = drive_scenario(sc, step_m, &mut ruts, |r| {
        records.push(r.clone());
        Ok::<(), DriveRunError>(())
    })?;
    Ok((records, summary))
}

/// The record at route distance `distance_m` (`solve --at-m`): the route driven there from
/// the start over virgin ground at `step_m`, so the rear wheels find the front wheels' ruts
/// and the events are those of the drive up to there.
pub fn solve_at(sc: &Scenario, step_m: f64, distance_m: f64) -> Result<DriveRecord, DriveRunError> {
    with_drive(sc, |d| {
        let length_m = d.route.length_m();
        if !(distance_m >= 0.0 && distance_m <= length_m) {
            return Err(DriveError::Outside {
                distance_m,
                length_m,
            }
            .into());
        }
        let mut ruts = virgin_ground()?;
        let mut detector = EventDetector::new(sc.safety.margin_threshold_m());
        let mut last = None;
        drive::drive_to(d, step_m, distance_m, &mut ruts, |s| {
            let events = detector.step(s.index, s.time_s, &s.result);
            last = Some(DriveRecord::new(s, &events));
            Ok::<(), DriveError>(())
        })?;
        last.ok_or(DriveRunError::Drive(DriveError::BadStep { step_m }))
    })
}
