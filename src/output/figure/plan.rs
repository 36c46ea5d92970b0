//! The plan figure (`boomsim figure plan`): a plan against holding the travel pose, against
//! route distance, in four panels: the work against rolling resistance so far, the total
//! rolling resistance R_x, the stability margin (with the plan's minimum), and the planned
//! pose variables. The data are the plan's per-stage records (the direct solves of
//! [`crate::plan::verify::StageRecord`]); the CSV holds exactly what is drawn, its columns from
//! the one column table.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{self, draw_err, Plot, Scale, Swatch};
use super::FigureError;
use crate::plan::verify::StageRecord;
use crate::report::{PoseRecord, SolveRecord};

/// One side (plan or fixed pose) of one stage in the CSV.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SideRow {
    /// The pose, user units.
    pub pose: PoseRecord,
    /// Total rolling resistance, N.
    pub total_rolling_resistance_n: f64,
    /// Stability margin, m.
    pub stability_margin_m: f64,
    /// Work against the rolling resistance from the start to here (J), trapezoidal.
    pub rolling_energy_j: f64,
}

/// One stage of the plan figure's CSV.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlanRow {
    /// Distance along the route, m.
    pub route_distance_m: f64,
    /// The planned pose.
    pub planned: SideRow,
    /// The travel pose held.
    pub fixed: SideRow,
}

/// The rows of a plan's records.
pub fn rows(records: &[StageRecord]) -> Vec<PlanRow> {
    let mut out: Vec<PlanRow> = Vec::with_capacity(records.len());
    for (k, r) in records.iter().enumerate() {
        let side = |s: &SolveRecord, prev: Option<(&SideRow, f64)>| {
            let e = prev.map_or(0.0, |(p, d0)| {
                p.rolling_energy_j
                    + 0.5
                        * (p.total_rolling_resistance_n + s.total_rolling_resistance_n)
                        * (r.route_distance_m - d0)
            });
            SideRow {
                pose: s.pose,
                total_rolling_resistance_n: s.total_rolling_resistance_n,
                stability_margin_m: s.stability_margin_m,
                rolling_energy_j: e,
            }
        };
        let prev = k.checked_sub(1).map(|j| &out[j]);
        let row = PlanRow {
            route_distance_m: r.route_distance_m,
            planned: side(&r.planned, prev.map(|p| (&p.planned, p.route_distance_m))),
            fixed: side(&r.fixed, prev.map(|p| (&p.fixed, p.route_distance_m))),
        };
        out.push(row);
    }
    out
}

/// The CSV beside the figure.
pub fn to_csv(rows: &[PlanRow]) -> Result<String, FigureError> {
    Ok(crate::output::columns::to_csv(rows)?)
}

/// The plan figure.
pub struct PlanPlot<'a> {
    /// The stages.
    pub rows: &'a [PlanRow],
    /// The least margin allowed, m (drawn as a line).
    pub min_margin_m: f64,
    /// The figure's title.
    pub title: String,
    /// The line under the title.
    pub subtitle: String,
}

type Line = (RGBColor, bool, Vec<(f64, f64)>);

const PLAN_COLOR: RGBColor = RGBColor(0, 114, 178);
const POSE_COLORS: [RGBColor; 5] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
];

impl Plot for PlanPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let r = self.rows;
        if r.len() < 2 {
            return Err(FigureError::Draw("a plan figure needs two stages".into()));
        }
        let x: Vec<f64> = r.iter().map(|q| q.route_distance_m).collect();
        let both = |f: &dyn Fn(&SideRow) -> f64| -> Vec<Line> {
            vec![
                (
                    canvas::TEXT_COLOR,
                    true,
                    x.iter().zip(r).map(|(a, q)| (*a, f(&q.fixed))).collect(),
                ),
                (
                    PLAN_COLOR,
                    false,
                    x.iter().zip(r).map(|(a, q)| (*a, f(&q.planned))).collect(),
                ),
            ]
        };
        type Get = fn(&PoseRecord) -> f64;
        let vars: [(&str, Get); 5] = [
            ("theta1 (deg)", |p| p.theta1_deg),
            ("theta2 (deg)", |p| p.theta2_deg),
            ("theta3 (deg)", |p| p.theta3_deg),
            ("theta4 (deg)", |p| p.theta4_deg),
            ("ext (m)", |p| p.ext_m),
        ];
        // Only the variables the plan moves.
        let moving: Vec<usize> = (0..5)
            .filter(|&i| {
                let v: Vec<f64> = r.iter().map(|q| vars[i].1(&q.planned.pose)).collect();
                v.iter().any(|a| (a - v[0]).abs() > 1e-9)
            })
            .collect();
        let pose_lines: Vec<Line> = moving
            .iter()
            .map(|&i| {
                (
                    POSE_COLORS[i],
                    false,
                    x.iter()
                        .zip(r)
                        .map(|(a, q)| (*a, vars[i].1(&q.planned.pose)))
                        .collect(),
                )
            })
            .collect();
        let mut legend = vec![
            (
                Swatch::Dashed(canvas::TEXT_COLOR),
                "fixed travel pose".into(),
            ),
            (Swatch::Line(PLAN_COLOR), "plan".into()),
            (
                Swatch::Dashed(canvas::ROLLOVER_FILL),
                "least margin allowed".into(),
            ),
        ];
        for &i in &moving {
            legend.push((Swatch::Line(POSE_COLORS[i]), format!("plan: {}", vars[i].0)));
        }
        let body = canvas::frame(root, s, &self.title, &self.subtitle, &legend)?;
        let panels: Vec<(&str, Vec<Line>, Option<f64>)> = vec![
            ("R_x work (kJ)", both(&|q| q.rolling_energy_j * 1e-3), None),
            (
                "R_x (kN)",
                both(&|q| q.total_rolling_resistance_n * 1e-3),
                None,
            ),
            (
                "stab. margin (m)",
                both(&|q| q.stability_margin_m),
                Some(self.min_margin_m),
            ),
            ("pose (deg, m)", pose_lines, None),
        ];
        let areas = body.split_evenly((panels.len(), 1));
        let (x0, x1) = (x[0], x[x.len() - 1]);
        for (k, (area, (desc, lines, limit))) in areas.iter().zip(&panels).enumerate() {
            draw_panel(
                area,
                s,
                (x0, x1),
                desc,
                lines,
                *limit,
                k + 1 == panels.len(),
            )?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: Scale,
    (x0, x1): (f64, f64),
    y_desc: &str,
    lines: &[Line],
    limit: Option<f64>,
    with_x_desc: bool,
) -> Result<(), FigureError> {
    let ys = lines
        .iter()
        .flat_map(|(_, _, pts)| pts.iter().map(|q| q.1))
        .chain(limit);
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    let (lo, hi) = if lo.is_finite() {
        canvas::padded(lo, hi, 0.08)
    } else {
        (0.0, 1.0)
    };
    let mut chart = canvas::distance_panel(area, s, x0..x1, lo..hi, with_x_desc, y_desc)?;
    if let Some(y) = limit {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, y), (x1, y)],
                s.px(8.0),
                s.px(5.0),
                canvas::ROLLOVER_FILL.stroke_width(s.px(1.5)),
            ))
            .map_err(draw_err)?;
    }
    for (color, dashed, pts) in lines {
        if *dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    pts.iter().copied(),
                    s.px(6.0),
                    s.px(4.0),
                    color.stroke_width(s.px(1.6)),
                ))
                .map_err(draw_err)?;
        } else {
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    color.stroke_width(s.px(1.8)),
                ))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}
