//! Tire curves against load, for the front and the rear tire (those of the wheels `front_left`
//! and `rear_left`): motion resistance R_x and its coefficient f ([`ResistancePlot`]), sinkage
//! and contact patch size ([`SinkagePlot`]).
//!
//! [`tire_curves`] runs `physics::terra::solve_tire` at every load of the grid and finds where
//! eq. 1's predicted mode changes along the load axis (by bisection on the load, to 0.1 N), so
//! the rigid/elastic boundary can be marked. Published reference points are drawn on top.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{self, draw_err, Plot, Scale, Swatch};
use super::loads::trim_num;
use super::range::Grid;
use super::reference::{ReferenceRow, TireSide};
use super::FigureError;
use crate::physics::terra::{self, mode, TireState};
use crate::physics::{Machine, TireMode, WheelId};
use crate::report::TireRecord;

/// One row of the tire figures' CSV.
#[derive(serde::Serialize)]
struct TireRow {
    /// `front` or `rear`.
    tire: &'static str,
    /// The wheel whose tire it is.
    wheel: &'static str,
    #[serde(flatten)]
    record: TireRecord,
}

/// One tire's states along the load axis.
#[derive(Debug, Clone, PartialEq)]
pub struct TireCurve {
    /// Front or rear.
    pub side: TireSide,
    /// The wheel whose tire this is.
    pub wheel: WheelId,
    /// The tire's name.
    pub tire_name: String,
    /// The loads sampled, N, ascending.
    pub loads_n: Vec<f64>,
    /// The tire's state at each load.
    pub states: Vec<TireState>,
    /// Loads (N) where eq. 1's predicted mode changes, with the mode below and above.
    pub mode_boundaries: Vec<(f64, TireMode, TireMode)>,
    /// Sinkage beyond which the wheel is immobilised: min(radius, ground clearance), m.
    pub sinkage_limit_m: f64,
}

/// The front and the rear tire curves, and the reference points to draw with them.
#[derive(Debug, Clone, PartialEq)]
pub struct TireCurves {
    /// The front tire's curve, then the rear's.
    pub curves: [TireCurve; 2],
    /// The published points drawn with them (Patel, Vantsevich, Whitson, Table 4).
    pub reference: Vec<ReferenceRow>,
    /// Where the reference points come from, for the legend.
    pub reference_label: String,
}

/// The wheel whose tire stands for each side.
pub(crate) const SIDE_WHEELS: [(TireSide, WheelId); 2] = [
    (TireSide::Front, WheelId::FrontLeft),
    (TireSide::Rear, WheelId::RearLeft),
];

/// Solves the front and the rear tire at every load of `loads_kn` (kN, >= 0).
pub fn tire_curves(
    machine: &Machine,
    loads_kn: &Grid,
    on_point: &(dyn Fn() + Sync),
) -> Result<[TireCurve; 2], FigureError> {
    if loads_kn.start < 0.0 {
        return Err(FigureError::BadRange {
            field: "--loads-kn",
            text: format!("{}:{}:{}", loads_kn.start, loads_kn.stop, loads_kn.step),
            reason: "loads must be >= 0".into(),
            expected: "START:STOP:STEP in kN with 0 <= START < STOP, e.g. 2:24:0.5",
        });
    }
    let loads_n: Vec<f64> = loads_kn.values().iter().map(|kn| kn * 1e3).collect();
    let curve = |(side, wheel): (TireSide, WheelId)| -> Result<TireCurve, FigureError> {
        let tire = machine.tire_of(wheel);
        let err = |load_n: f64| {
            move |error| FigureError::Tire {
                tire: tire.name.clone(),
                load_kn: load_n / 1e3,
                error,
            }
        };
        let states = loads_n
            .iter()
            .map(|&w| {
                let s = terra::solve_tire(
                    tire,
                    &machine.soil,
                    w,
                    &machine.options,
                    machine.ground_clearance_m,
                )
                .map_err(err(w));
                on_point();
                s
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut mode_boundaries = Vec::new();
        for i in 1..states.len() {
            let (a, b) = (states[i - 1].mode_predicted, states[i].mode_predicted);
            if a != b {
                let predicted = |w: f64| {
                    mode::critical_pressure_pa(tire, &machine.soil, w)
                        .map(|p| mode::predict(tire, p))
                        .map_err(err(w))
                };
                let (mut lo, mut hi) = (loads_n[i - 1], loads_n[i]);
                while hi - lo > 0.1 {
                    let mid = 0.5 * (lo + hi);
                    if predicted(mid)? == a {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                mode_boundaries.push((0.5 * (lo + hi), a, b));
            }
        }
        Ok(TireCurve {
            side,
            wheel,
            tire_name: tire.name.clone(),
            loads_n: loads_n.clone(),
            states,
            mode_boundaries,
            sinkage_limit_m: tire.radius_m().min(machine.ground_clearance_m),
        })
    };
    Ok([curve(SIDE_WHEELS[0])?, curve(SIDE_WHEELS[1])?])
}

impl TireCurves {
    /// The CSV beside the figure: one row per tire and load, the side (`tire`: front or
    /// rear) and the wheel whose tire it is, then the tire's `tire --json` record (the whole
    /// tire state, SI, and its warnings) through the column table.
    pub fn to_csv(&self) -> Result<String, FigureError> {
        let rows = self.curves.iter().flat_map(|c| {
            c.states.iter().map(move |state| TireRow {
                tire: side_name(c.side),
                wheel: c.wheel.name(),
                record: TireRecord::from_tire(&c.tire_name, state),
            })
        });
        Ok(crate::output::columns::to_csv(rows)?)
    }

    fn reference_for(&self, side: TireSide) -> impl Iterator<Item = &ReferenceRow> {
        self.reference.iter().filter(move |r| r.tire == side)
    }
}

pub(crate) fn side_name(side: TireSide) -> &'static str {
    match side {
        TireSide::Front => "front",
        TireSide::Rear => "rear",
    }
}

/// A short line on the modes of one curve: what was used and where eq. 1 switches.
fn mode_note(c: &TireCurve) -> String {
    let used: Vec<&str> = {
        let mut v: Vec<&str> = c.states.iter().map(|s| s.mode_used.name()).collect();
        v.dedup();
        v
    };
    let predicted = if c.mode_boundaries.is_empty() {
        match c.states.first() {
            Some(s) => format!("eq. 1 predicts {} throughout", s.mode_predicted.name()),
            None => String::new(),
        }
    } else {
        let at: Vec<String> = c
            .mode_boundaries
            .iter()
            .map(|(w, _, _)| format!("{} kN", trim_num(w / 1e3, 2)))
            .collect();
        format!("eq. 1 switches mode at {}", at.join(", "))
    };
    format!("runs {}; {predicted}", used.join("/"))
}

/// One panel of a tire figure: lines, reference points, mode boundaries, immobilised bands.
struct Panel {
    title: String,
    y_desc: String,
    lines: Vec<(RGBColor, Vec<(f64, f64)>)>,
    points: Vec<(RGBColor, Vec<(f64, f64)>)>,
    boundaries: Vec<(f64, TireMode, TireMode)>,
    immobilised: Vec<(f64, f64)>,
    /// A horizontal limit line and its label, drawn when it is within view.
    limit: Option<(f64, String)>,
}

fn check_finite(lines: &[(RGBColor, Vec<(f64, f64)>)], title: &str) -> Result<(), FigureError> {
    for (_, pts) in lines {
        if let Some(index) = pts
            .iter()
            .position(|(x, y)| !(x.is_finite() && y.is_finite()))
        {
            return Err(FigureError::NotFinite {
                what: title.to_string(),
                index,
            });
        }
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: Scale,
    p: &Panel,
    x_range: (f64, f64),
) -> Result<(), FigureError> {
    check_finite(&p.lines, &p.title)?;
    let (x0, x1) = x_range;
    // Reference points off the load axis are left out rather than pinned to its edge.
    let points: Vec<(RGBColor, Vec<(f64, f64)>)> = p
        .points
        .iter()
        .map(|(c, v)| {
            let inside = v
                .iter()
                .copied()
                .filter(|q| q.0 >= x0 && q.0 <= x1 && q.1.is_finite())
                .collect();
            (*c, inside)
        })
        .collect();
    let data_max = p
        .lines
        .iter()
        .chain(&points)
        .flat_map(|(_, v)| v.iter().map(|q| q.1))
        .fold(0.0, f64::max);
    let limit = p
        .limit
        .as_ref()
        .filter(|(y, _)| *y <= 1.3 * data_max && y.is_finite());
    let y_max = limit.map_or(data_max, |(y, _)| y.max(data_max)).max(1e-6) * 1.12;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, s.bold(15.0))
        .margin(s.px(10.0))
        .x_label_area_size(s.px(48.0))
        .y_label_area_size(s.px(64.0))
        .build_cartesian_2d(x0..x1, 0.0..y_max)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("normal load W (kN)")
        .y_desc(&p.y_desc)
        .label_style(s.font(13.0))
        .axis_desc_style(s.font(14.0))
        .bold_line_style(canvas::GRID_COLOR.stroke_width(s.px(1.0)))
        .light_line_style(TRANSPARENT)
        .x_label_formatter(&canvas::tick)
        .y_label_formatter(&canvas::tick)
        .axis_style(BLACK.stroke_width(s.px(1.0)))
        .x_labels(8)
        .y_labels(8)
        .draw()
        .map_err(draw_err)?;
    let bands = p.immobilised.iter().map(|&(a, b)| {
        Rectangle::new(
            [(a, 0.0), (b, y_max)],
            canvas::IMMOBILISED_FILL.mix(0.3).filled(),
        )
    });
    chart.draw_series(bands).map_err(draw_err)?;
    if let Some((y, label)) = limit {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, *y), (x1, *y)],
                s.px(4.0),
                s.px(4.0),
                RGBColor(120, 120, 120).stroke_width(s.px(1.5)),
            ))
            .map_err(draw_err)?;
        chart
            .plotting_area()
            .draw(&Text::new(
                label.clone(),
                (x0 + 0.02 * (x1 - x0), *y),
                s.font(12.0)
                    .color(&RGBColor(90, 90, 90))
                    .pos(Pos::new(HPos::Left, VPos::Bottom)),
            ))
            .map_err(draw_err)?;
    }
    for &(w, below, above) in &p.boundaries {
        let x = w / 1e3;
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x, 0.0), (x, y_max)],
                s.px(8.0),
                s.px(5.0),
                canvas::SECOND_COLOR.stroke_width(s.px(2.0)),
            ))
            .map_err(draw_err)?;
        let style = |h| {
            s.font(12.0)
                .color(&canvas::SECOND_COLOR)
                .pos(Pos::new(h, VPos::Top))
        };
        let pad = 0.01 * (x1 - x0);
        let area = chart.plotting_area();
        area.draw(&Text::new(
            format!("{} ", below.name()),
            (x - pad, 0.98 * y_max),
            style(HPos::Right),
        ))
        .map_err(draw_err)?;
        area.draw(&Text::new(
            format!(" {}", above.name()),
            (x + pad, 0.98 * y_max),
            style(HPos::Left),
        ))
        .map_err(draw_err)?;
    }
    for (color, pts) in &p.lines {
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                color.stroke_width(s.px(2.5)),
            ))
            .map_err(draw_err)?;
    }
    for (color, pts) in &points {
        let r = s.px(6.0);
        let w = s.px(2.5);
        chart
            .draw_series(
                pts.iter()
                    .map(|&q| Circle::new(q, r, color.stroke_width(w))),
            )
            .map_err(draw_err)?;
    }
    Ok(())
}

fn x_range(c: &TireCurve) -> (f64, f64) {
    let lo = c.loads_n.first().copied().unwrap_or(0.0) / 1e3;
    let hi = c.loads_n.last().copied().unwrap_or(1.0) / 1e3;
    (lo, hi.max(lo + 1e-3))
}

fn immobilised_bands(c: &TireCurve) -> Vec<(f64, f64)> {
    let flags: Vec<bool> = c.states.iter().map(|s| s.immobilised).collect();
    let xs: Vec<f64> = c.loads_n.iter().map(|w| w / 1e3).collect();
    canvas::runs(&flags)
        .into_iter()
        .map(|r| canvas::run_extent(&xs, r))
        .collect()
}

fn curve_points(c: &TireCurve, f: impl Fn(&TireState) -> f64) -> Vec<(f64, f64)> {
    c.states
        .iter()
        .map(|s| (s.normal_load_n / 1e3, f(s)))
        .collect()
}

fn panel_title(c: &TireCurve) -> String {
    format!("{} tire (wheel {})", side_name(c.side), c.wheel.name())
}

/// The subtitle of a tire figure: scenario, soil, and per tire its name and modes.
pub fn tire_subtitle(curves: &[TireCurve; 2], scenario_name: &str, soil_name: &str) -> String {
    let mut lines = vec![format!("scenario {scenario_name}; soil {soil_name}")];
    for c in curves {
        lines.push(format!(
            "{} tire `{}`: {}",
            side_name(c.side),
            c.tire_name,
            mode_note(c)
        ));
    }
    lines.join("\n")
}

fn common_legend(d: &TireCurves, with_bands: bool) -> Vec<(Swatch, String)> {
    let mut legend = Vec::new();
    if !d.reference.is_empty() {
        legend.push((
            Swatch::Marker(canvas::REFERENCE_COLOR),
            d.reference_label.clone(),
        ));
    }
    if d.curves.iter().any(|c| !c.mode_boundaries.is_empty()) {
        legend.push((
            Swatch::Dashed(canvas::SECOND_COLOR),
            "eq. 1 mode boundary".into(),
        ));
    }
    let stuck = d
        .curves
        .iter()
        .any(|c| c.states.iter().any(|s| s.immobilised));
    if with_bands && stuck {
        legend.push((
            Swatch::Band(canvas::IMMOBILISED_FILL, 0.3),
            "immobilised (sinkage > limit)".into(),
        ));
    }
    legend
}

/// R_x and f against load: front and rear side by side, R_x on top, f below.
pub struct ResistancePlot<'a> {
    /// The curves and points.
    pub data: &'a TireCurves,
    /// The figure's title.
    pub title: String,
    /// The line under the title.
    pub subtitle: String,
}

impl Plot for ResistancePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let d = self.data;
        let mut legend = vec![
            (Swatch::Line(canvas::TIRE_COLORS[0]), "front tire".into()),
            (Swatch::Line(canvas::TIRE_COLORS[1]), "rear tire".into()),
        ];
        legend.extend(common_legend(d, true));
        let body = canvas::frame(root, s, &self.title, &self.subtitle, &legend)?;
        let cells = body.split_evenly((2, 2));
        for (col, c) in d.curves.iter().enumerate() {
            let color = canvas::TIRE_COLORS[col];
            let refs: Vec<&ReferenceRow> = d.reference_for(c.side).collect();
            let ref_pts = |f: &dyn Fn(&ReferenceRow) -> Option<f64>| {
                let v: Vec<(f64, f64)> = refs
                    .iter()
                    .filter_map(|r| f(r).map(|y| (r.load_n / 1e3, y)))
                    .collect();
                vec![(canvas::REFERENCE_COLOR, v)]
            };
            let rx = Panel {
                title: format!("{}: motion resistance", panel_title(c)),
                y_desc: "motion resistance R_x (kN)".into(),
                lines: vec![(color, curve_points(c, |t| t.rolling_resistance_n / 1e3))],
                points: ref_pts(&|r| r.rolling_resistance_n.map(|v| v / 1e3)),
                boundaries: c.mode_boundaries.clone(),
                immobilised: immobilised_bands(c),
                limit: None,
            };
            let f = Panel {
                title: format!("{}: rolling resistance coefficient", panel_title(c)),
                y_desc: "rolling resistance coefficient f = R_x / W".into(),
                lines: vec![(color, curve_points(c, |t| t.rolling_resistance_coefficient))],
                points: ref_pts(&|r| r.coefficient),
                boundaries: c.mode_boundaries.clone(),
                immobilised: immobilised_bands(c),
                limit: None,
            };
            draw_panel(&cells[col], s, &rx, x_range(c))?;
            draw_panel(&cells[2 + col], s, &f, x_range(c))?;
        }
        Ok(())
    }
}

/// Sinkage z0, contact length l, contact width b and deflection delta against load, front and
/// rear side by side.
pub struct SinkagePlot<'a> {
    /// The curves and points.
    pub data: &'a TireCurves,
    /// The figure's title.
    pub title: String,
    /// The line under the title.
    pub subtitle: String,
}

/// A computed quantity and the same quantity in a reference row.
type Getter = (fn(&TireState) -> f64, fn(&ReferenceRow) -> Option<f64>);

/// Colours of the sinkage figure's four quantities.
const PATCH_COLORS: [RGBColor; 4] = [
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(120, 120, 120),
];

impl Plot for SinkagePlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let d = self.data;
        let names = [
            "sinkage z0",
            "contact length l",
            "contact width b",
            "deflection δ",
        ];
        let mut legend: Vec<(Swatch, String)> = names
            .iter()
            .zip(PATCH_COLORS)
            .map(|(n, c)| (Swatch::Line(c), n.to_string()))
            .collect();
        legend.extend(common_legend(d, true));
        let body = canvas::frame(root, s, &self.title, &self.subtitle, &legend)?;
        let cells = body.split_evenly((1, 2));
        let mm = 1e3;
        for (col, c) in d.curves.iter().enumerate() {
            let refs: Vec<&ReferenceRow> = d.reference_for(c.side).collect();
            let getters: [Getter; 4] = [
                (|t| t.sinkage_m, |r| r.sinkage_m),
                (|t| t.contact_length_m, |r| r.contact_length_m),
                (|t| t.contact_width_m, |r| r.contact_width_m),
                (|t| t.deflection_m, |r| r.deflection_m),
            ];
            let lines = getters
                .iter()
                .zip(PATCH_COLORS)
                .map(|((f, _), color)| (color, curve_points(c, |t| f(t) * mm)))
                .collect();
            let points = getters
                .iter()
                .zip(PATCH_COLORS)
                .map(|((_, g), color)| {
                    let v = refs
                        .iter()
                        .filter_map(|r| g(r).map(|y| (r.load_n / 1e3, y * mm)))
                        .collect();
                    (color, v)
                })
                .collect();
            let p = Panel {
                title: panel_title(c),
                y_desc: "length (mm)".into(),
                lines,
                points,
                boundaries: c.mode_boundaries.clone(),
                immobilised: immobilised_bands(c),
                limit: Some((
                    c.sinkage_limit_m * mm,
                    format!(
                        "immobilising sinkage {} mm",
                        trim_num(c.sinkage_limit_m * mm, 0)
                    ),
                )),
            };
            draw_panel(&cells[col], s, &p, x_range(c))?;
        }
        Ok(())
    }
}
