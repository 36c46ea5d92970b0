//! Wheel loads against a swept pose variable: the reference study's Fig. 4 for any scenario.
//!
//! [`sweep_loads`] solves every pose of the sweep with `physics::solve_pose` (the other pose
//! variables stay at the base pose) and keeps each pose's `solve --json` record
//! ([`SolveRecord`]); the drawn series (the four normal loads, which wheels touch the ground,
//! rollover, the stability margin) are read from those records. [`LoadsPlot`] draws them: four
//! lines in kN, the lift-off and rollover ranges shaded, the normal component of the total
//! weight as a reference. The CSV ([`LoadsSeries::to_csv`]) is the swept value, then the whole
//! record through the column table (`pose_theta1_deg`, `front_left_normal_load_n`, ...).

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use super::canvas::{self, draw_err, Plot, Scale, Swatch};
use super::range::{to_pose_units, user_unit, Sweep};
use super::FigureError;
use crate::physics::{self, Machine, Pose, PoseVar, SolveError, WheelId};
use crate::report::SolveRecord;

/// The numbers behind the loads figure, one entry per swept pose.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadsSeries {
    /// The swept pose variable.
    pub var: PoseVar,
    /// Swept values in user units (deg, or m for `ext`).
    pub xs: Vec<f64>,
    /// Normal load per wheel (N), in `WheelId` order.
    pub loads_n: [Vec<f64>; 4],
    /// Whether each wheel touches the ground, per pose.
    pub in_contact: [Vec<bool>; 4],
    /// Whether each pose rolls over.
    pub rollover: Vec<bool>,
    /// Stability margin per pose, m.
    pub stability_margin_m: Vec<f64>,
    /// Normal component of the total weight (N).
    pub normal_weight_n: Vec<f64>,
    /// Every pose's `solve --json` record, what the CSV holds (the series above are read from
    /// them by `LoadsSeries::from_records`).
    pub records: Vec<SolveRecord>,
}

/// One row of the loads CSV: the swept value under its own name (`theta1_deg`), then the
/// pose's `solve --json` record.
#[derive(serde::Serialize)]
struct LoadsRow<'a> {
    #[serde(flatten)]
    swept: std::collections::BTreeMap<&'static str, f64>,
    #[serde(flatten)]
    solve: &'a SolveRecord,
}

/// Checks, before any work, that every pose of the sweep is inside the joint limits: the swept
/// variable at both ends of its grid, and the other variables at the base pose.
pub(crate) fn check_sweep(
    machine: &Machine,
    base: &Pose,
    sweep: &Sweep,
) -> Result<(), FigureError> {
    for x in [sweep.grid.start, sweep.grid.last()] {
        let mut pose = *base;
        pose.set(sweep.var, to_pose_units(sweep.var, x));
        if let Err(SolveError::PoseOutsideLimits {
            var,
            value,
            min,
            max,
        }) = physics::solve::check_pose(machine, &pose)
        {
            let swept = var == sweep.var.field_name();
            // Degree/radian round trips leave -14.999999999999998; show what the user wrote.
            let tidy = |x: f64| (x * 1e9).round() / 1e9;
            let (value, min, max) = (tidy(value), tidy(min), tidy(max));
            return Err(FigureError::PoseOutsideLimits {
                field: if swept { "--sweep" } else { "[pose]" },
                var,
                value,
                min,
                max,
                unit: if var.ends_with("_m") { "m" } else { "deg" },
            });
        }
    }
    Ok(())
}

/// Solves every pose of `sweep` from `base`, in parallel; `on_pose` is called once per solved
/// pose (for a progress bar).
pub fn sweep_loads(
    machine: &Machine,
    base: &Pose,
    sweep: &Sweep,
    on_pose: &(dyn Fn() + Sync),
) -> Result<LoadsSeries, FigureError> {
    check_sweep(machine, base, sweep)?;
    let xs = sweep.grid.values();
    let results: Vec<physics::PoseResult> = xs
        .par_iter()
        .map(|&x| {
            let mut pose = *base;
            pose.set(sweep.var, to_pose_units(sweep.var, x));
            let r = physics::solve_pose(machine, &pose).map_err(|error| FigureError::Solve {
                var: sweep.var.field_name(),
                value: x,
                error,
            });
            on_pose();
            r
        })
        .collect::<Result<_, _>>()?;
    let records = results.iter().map(SolveRecord::from).collect();
    Ok(LoadsSeries::from_records(sweep.var, xs, records))
}

impl LoadsSeries {
    /// The series drawn from the records of the swept poses (`xs[i]` is the swept value of
    /// `records[i]`, in user units).
    pub(crate) fn from_records(
        var: PoseVar,
        xs: Vec<f64>,
        records: Vec<SolveRecord>,
    ) -> LoadsSeries {
        let wheel = |w: WheelId, i: usize| &records[i].wheels[w.index()];
        let n = records.len();
        LoadsSeries {
            var,
            loads_n: WheelId::ALL.map(|w| (0..n).map(|i| wheel(w, i).normal_load_n).collect()),
            in_contact: WheelId::ALL.map(|w| (0..n).map(|i| wheel(w, i).in_contact).collect()),
            rollover: records.iter().map(|r| r.rollover).collect(),
            stability_margin_m: records.iter().map(|r| r.stability_margin_m).collect(),
            normal_weight_n: records.iter().map(|r| r.normal_weight_n).collect(),
            xs,
            records,
        }
    }

    /// The CSV beside the figure: per pose, the swept value (`theta1_deg`), then its
    /// `solve --json` record through the column table.
    pub fn to_csv(&self) -> Result<String, FigureError> {
        let var = self.var.field_name();
        if self.records.len() != self.xs.len() {
            return Err(FigureError::MissingRecords {
                what: "loads",
                points: self.xs.len(),
                records: self.records.len(),
            });
        }
        let rows = self
            .xs
            .iter()
            .zip(&self.records)
            .map(|(&x, solve)| LoadsRow {
                swept: [(var, x)].into(),
                solve,
            });
        Ok(crate::output::columns::to_csv(rows)?)
    }

    /// Poses where some wheel is off the ground but the truck still stands.
    pub fn lift_off(&self) -> Vec<bool> {
        (0..self.xs.len())
            .map(|i| !self.rollover[i] && self.in_contact.iter().any(|c| !c[i]))
            .collect()
    }

    fn check_finite(&self) -> Result<(), FigureError> {
        let named: [(&str, &Vec<f64>); 6] = [
            ("x", &self.xs),
            ("front_left_normal_load_n", &self.loads_n[0]),
            ("front_right_normal_load_n", &self.loads_n[1]),
            ("rear_left_normal_load_n", &self.loads_n[2]),
            ("rear_right_normal_load_n", &self.loads_n[3]),
            ("normal_weight_n", &self.normal_weight_n),
        ];
        for (what, v) in named {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(FigureError::NotFinite {
                    what: what.into(),
                    index,
                });
            }
        }
        Ok(())
    }
}

/// Right-hand wheels are drawn dashed, left-hand ones solid.
fn is_right(w: WheelId) -> bool {
    matches!(w, WheelId::FrontRight | WheelId::RearRight)
}

/// How people read a pose variable on an axis.
pub(crate) fn axis_label(var: PoseVar) -> String {
    let what = match var {
        PoseVar::Theta1 => "turntable rotation θ1",
        PoseVar::Theta2 => "riser angle θ2",
        PoseVar::Theta3 => "boom elevation θ3",
        PoseVar::Theta4 => "bucket articulation θ4",
        PoseVar::Ext => "boom extension",
    };
    format!("{what} ({})", user_unit(var))
}

/// The pose variables other than `var`, as `theta2 = 15°, ..., ext = 3.683 m`.
pub(crate) fn fixed_pose_text(base: &Pose, var: PoseVar) -> String {
    PoseVar::ALL
        .into_iter()
        .filter(|&v| v != var)
        .map(|v| {
            let name = v.field_name().split('_').next().unwrap_or("");
            if v.is_angle() {
                format!("{name} = {}°", trim_num(base.get_user(v), 2))
            } else {
                format!("{name} = {} m", trim_num(base.get_user(v), 3))
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A number with at most `decimals` decimals and no trailing zeros (the crate's one
/// formatter, [`crate::units::num::trim_decimals`]).
pub(crate) fn trim_num(x: f64, decimals: usize) -> String {
    crate::units::num::trim_decimals(x, decimals)
}

/// Where wheels lift off and where the truck rolls over, in words:
/// `lift-off: front right 60-78 deg; rollover: none`.
pub(crate) fn events_text(d: &LoadsSeries) -> String {
    let unit = user_unit(d.var);
    let decimals = if d.var.is_angle() { 2 } else { 3 };
    let ranges = |flags: &[bool]| -> Vec<String> {
        canvas::runs(flags)
            .into_iter()
            .map(|(a, b)| {
                if a == b {
                    trim_num(d.xs[a], decimals)
                } else {
                    format!(
                        "{} to {}",
                        trim_num(d.xs[a], decimals),
                        trim_num(d.xs[b], decimals)
                    )
                }
            })
            .collect()
    };
    let mut lifted = Vec::new();
    for w in WheelId::ALL {
        let off: Vec<bool> = (0..d.xs.len())
            .map(|i| !d.rollover[i] && !d.in_contact[w.index()][i])
            .collect();
        let r = ranges(&off);
        if !r.is_empty() {
            let shown = if r.len() > 3 {
                format!("{} and {} more", r[..3].join(", "), r.len() - 3)
            } else {
                r.join(", ")
            };
            lifted.push(format!("{} {shown} {unit}", w.name().replace('_', " ")));
        }
    }
    let lift = if lifted.is_empty() {
        "no wheel lifts off".to_string()
    } else {
        format!("lift-off: {}", lifted.join("; "))
    };
    let roll = ranges(&d.rollover);
    let roll = if roll.is_empty() {
        "no rollover".to_string()
    } else {
        format!("ROLLOVER at {} {unit}", roll.join(", "))
    };
    format!("{lift}; {roll}")
}

/// The loads figure of one series.
pub struct LoadsPlot<'a> {
    /// The series drawn.
    pub series: &'a LoadsSeries,
    /// The figure's title.
    pub title: String,
    /// The line under the title.
    pub subtitle: String,
}

impl<'a> LoadsPlot<'a> {
    /// Title and subtitle from the scenario name and the base pose.
    pub fn new(series: &'a LoadsSeries, scenario_name: &str, base: &Pose) -> LoadsPlot<'a> {
        let what = axis_label(series.var);
        let what = what.split(" (").next().unwrap_or("");
        LoadsPlot {
            series,
            title: format!("Static wheel loads against {what}"),
            subtitle: format!(
                "scenario {scenario_name}; fixed: {}\n{}",
                fixed_pose_text(base, series.var),
                events_text(series)
            ),
        }
    }
}

impl Plot for LoadsPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let d = self.series;
        d.check_finite()?;
        let (Some(&x0), Some(&x1)) = (d.xs.first(), d.xs.last()) else {
            return Err(FigureError::NotFinite {
                what: "empty sweep".into(),
                index: 0,
            });
        };
        let kn = |v: f64| v / 1e3;
        let w_max = d.normal_weight_n.iter().copied().fold(0.0, f64::max);
        let load_max = d.loads_n.iter().flatten().copied().fold(0.0, f64::max);
        let y_max = kn(w_max.max(load_max)).max(1e-3) * 1.08;
        let lift = d.lift_off();
        let w_label = format!("total weight, normal (W_n = {:.1} kN)", kn(w_max));

        let mut legend: Vec<(Swatch, String)> = WheelId::ALL
            .iter()
            .zip(canvas::WHEEL_COLORS)
            .map(|(&w, c)| {
                let swatch = if is_right(w) {
                    Swatch::Dashed(c)
                } else {
                    Swatch::Line(c)
                };
                (swatch, w.name().replace('_', " "))
            })
            .collect();
        legend.push((
            Swatch::Dashed(RGBColor(60, 60, 60)),
            "total weight, normal".into(),
        ));
        if lift.iter().any(|&l| l) {
            legend.push((Swatch::Band(canvas::LIFT_OFF_FILL, 0.45), "lift-off".into()));
        }
        if d.rollover.iter().any(|&r| r) {
            legend.push((
                Swatch::Band(canvas::ROLLOVER_FILL, 0.3),
                "rollover (no equilibrium)".into(),
            ));
        }
        let body = canvas::frame(root, s, &self.title, &self.subtitle, &legend)?;

        let mut chart = ChartBuilder::on(&body)
            .margin(s.px(12.0))
            .x_label_area_size(s.px(56.0))
            .y_label_area_size(s.px(72.0))
            .build_cartesian_2d(x0..x1, 0.0..y_max)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(axis_label(d.var))
            .y_desc("normal load (kN)")
            .label_style(s.font(14.0))
            .axis_desc_style(s.font(16.0))
            .bold_line_style(canvas::GRID_COLOR.stroke_width(s.px(1.0)))
            .light_line_style(TRANSPARENT)
            .x_label_formatter(&canvas::tick)
            .y_label_formatter(&canvas::tick)
            .x_label_formatter(&canvas::tick)
            .y_label_formatter(&canvas::tick)
            .axis_style(BLACK.stroke_width(s.px(1.0)))
            .x_labels(12)
            .y_labels(10)
            .draw()
            .map_err(draw_err)?;

        for (flags, fill, alpha) in [
            (&lift, canvas::LIFT_OFF_FILL, 0.45),
            (&d.rollover, canvas::ROLLOVER_FILL, 0.3),
        ] {
            let bands = canvas::runs(flags).into_iter().map(|r| {
                let (a, b) = canvas::run_extent(&d.xs, r);
                Rectangle::new([(a, 0.0), (b, y_max)], fill.mix(alpha).filled())
            });
            chart.draw_series(bands).map_err(draw_err)?;
        }

        let weight: Vec<(f64, f64)> =
            d.xs.iter()
                .zip(&d.normal_weight_n)
                .map(|(&x, &w)| (x, kn(w)))
                .collect();
        chart
            .draw_series(DashedLineSeries::new(
                weight,
                s.px(10.0),
                s.px(6.0),
                RGBColor(60, 60, 60).stroke_width(s.px(2.0)),
            ))
            .map_err(draw_err)?;
        let label_pos = (x0 + 0.01 * (x1 - x0), kn(w_max) + 0.015 * y_max);
        chart
            .plotting_area()
            .draw(&Text::new(
                w_label,
                label_pos,
                s.font(13.0).color(&RGBColor(60, 60, 60)).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Bottom,
                    ),
                ),
            ))
            .map_err(draw_err)?;

        for (w, color) in WheelId::ALL.iter().zip(canvas::WHEEL_COLORS) {
            let pts: Vec<(f64, f64)> =
                d.xs.iter()
                    .zip(&d.loads_n[w.index()])
                    .map(|(&x, &l)| (x, kn(l)))
                    .collect();
            let style = color.stroke_width(s.px(2.5));
            if is_right(*w) {
                // Dashed, so a right wheel shows on top of its left twin when the loads
                // coincide (boom over the centre line).
                chart
                    .draw_series(DashedLineSeries::new(pts, s.px(14.0), s.px(7.0), style))
                    .map_err(draw_err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series() -> LoadsSeries {
        let xs: Vec<f64> = (0..5).map(|i| i as f64 * 10.0).collect();
        let n = xs.len();
        LoadsSeries {
            var: PoseVar::Theta1,
            loads_n: [
                vec![5e3; n],
                vec![6e3, 5e3, 0.0, 5e3, 6e3],
                vec![20e3; n],
                vec![21e3; n],
            ],
            in_contact: [
                vec![true; n],
                vec![true, true, false, true, true],
                vec![true; n],
                vec![true; n],
            ],
            rollover: vec![false, false, false, false, true],
            stability_margin_m: vec![0.5, 0.3, 0.1, 0.05, -0.1],
            normal_weight_n: vec![52e3; n],
            records: Vec::new(),
            xs,
        }
    }

    #[test]
    fn events_name_the_wheel_and_the_ranges() {
        assert_eq!(
            events_text(&series()),
            "lift-off: front right 20 deg; ROLLOVER at 40 deg"
        );
        let mut calm = series();
        calm.in_contact[1] = vec![true; 5];
        calm.rollover = vec![false; 5];
        assert_eq!(events_text(&calm), "no wheel lifts off; no rollover");
    }

    #[test]
    fn lift_off_excludes_rollover() {
        assert_eq!(series().lift_off(), vec![false, false, true, false, false]);
    }

    #[test]
    fn a_series_without_its_records_writes_no_csv() {
        let e = series().to_csv().unwrap_err().to_string();
        assert!(e.contains("5 points but 0 records"), "{e}");
    }

    #[test]
    fn nan_load_is_refused_before_drawing() {
        let mut d = series();
        d.loads_n[2][1] = f64::NAN;
        let p = LoadsPlot {
            series: &d,
            title: "t".into(),
            subtitle: "s".into(),
        };
        let e = canvas::to_svg(&p).unwrap_err().to_string();
        assert!(e.contains("rear_left_normal_load_n"), "{e}");
    }

    #[test]
    fn fixed_pose_text_skips_the_swept_variable() {
        let base = Pose {
            theta1_rad: 0.0,
            theta2_rad: 15f64.to_radians(),
            theta3_rad: 0.0,
            theta4_rad: 0.0,
            ext_m: 3.683,
        };
        assert_eq!(
            fixed_pose_text(&base, PoseVar::Theta1),
            "theta2 = 15°, theta3 = 0°, theta4 = 0°, ext = 3.683 m"
        );
    }
}
