//! The Fig. 4 view of an uncertainty study (`boomsim uncertainty`): against theta1 (or route
//! distance), each event's probability with its 95% Wilson band (top), and the total rolling
//! resistance's median with its 5-95% band (bottom), drawn from the study's
//! [`Summary`] on the figures' canvas
//! ([`super::canvas`]: embedded fonts, PNG and SVG).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{self, draw_err, Plot, Scale, Swatch};
use super::FigureError;
use crate::uncertainty::report::{PoseUncertainty, Summary};

/// The figure's file stem (`uncertainty_route` for a route).
pub(crate) const STEM: &str = "uncertainty_theta1";
/// The route figure's file stem.
pub(crate) const ROUTE_STEM: &str = "uncertainty_route";

/// The Fig. 4 study figure.
pub(crate) struct BandsPlot<'a> {
    pub summary: &'a Summary,
}

const EVENT_LABELS: [&str; 4] = [
    "immobilised",
    "loss of longitudinal mobility",
    "loss of lateral mobility",
    "rollover",
];

impl Plot for BandsPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let sm = self.summary;
        let x_of = |p: &PoseUncertainty| p.route_distance_m.unwrap_or(p.pose.theta1_deg);
        let route = sm
            .poses
            .first()
            .is_some_and(|p| p.route_distance_m.is_some());
        let x_desc = if route {
            "route distance (m)"
        } else {
            "theta1 (deg)"
        };
        let xs: Vec<f64> = sm.poses.iter().map(x_of).collect();
        if xs.len() < 2 {
            return Err(FigureError::Draw("a study of fewer than two poses".into()));
        }
        let mut legend: Vec<(Swatch, String)> = EVENT_LABELS
            .iter()
            .zip(canvas::WHEEL_COLORS)
            .map(|(l, c)| (Swatch::Line(c), format!("P({l})")))
            .collect();
        legend.push((
            Swatch::Band(canvas::TEXT_COLOR, 0.15),
            "95% Wilson interval".into(),
        ));
        legend.push((Swatch::Line(canvas::SECOND_COLOR), "R_x median".into()));
        legend.push((Swatch::Band(canvas::SECOND_COLOR, 0.25), "R_x 5-95%".into()));
        let subtitle = format!(
            "{} soil samples (seed {}); rollover {}",
            sm.samples,
            sm.seed,
            if sm.rollover_soil_dependent {
                "with coupled sinkage"
            } else {
                "does not depend on the soil (no coupled sinkage)"
            }
        );
        let title = format!(
            "{}: soil uncertainty along the {}",
            sm.scenario,
            if route { "route" } else { "turntable sweep" }
        );
        let body = canvas::frame(root, s, &title, &subtitle, &legend)?;
        let panels = body.split_evenly((2, 1));
        let (x0, x1) = (xs[0], xs[xs.len() - 1]);
        let mut top = ChartBuilder::on(&panels[0])
            .margin(s.px(10.0))
            .x_label_area_size(s.px(40.0))
            .y_label_area_size(s.px(64.0))
            .build_cartesian_2d(x0..x1, -0.02..1.02)
            .map_err(draw_err)?;
        mesh(&mut top, s, x_desc, "probability")?;
        let events = |p: &PoseUncertainty| {
            [
                p.immobilised,
                p.longitudinal_mobility_lost,
                p.lateral_mobility_lost,
                p.rollover,
            ]
        };
        for (e, color) in canvas::WHEEL_COLORS.iter().enumerate() {
            let lo: Vec<(f64, f64)> = sm
                .poses
                .iter()
                .map(|p| (x_of(p), events(p)[e].wilson_lo))
                .collect();
            let hi: Vec<(f64, f64)> = sm
                .poses
                .iter()
                .rev()
                .map(|p| (x_of(p), events(p)[e].wilson_hi))
                .collect();
            let band: Vec<(f64, f64)> = lo.into_iter().chain(hi).collect();
            top.draw_series(std::iter::once(Polygon::new(
                band,
                color.mix(0.15).filled(),
            )))
            .map_err(draw_err)?;
            top.draw_series(LineSeries::new(
                sm.poses.iter().map(|p| (x_of(p), events(p)[e].probability)),
                color.stroke_width(s.px(2.0)),
            ))
            .map_err(draw_err)?;
        }
        let rx: Vec<(f64, f64, f64, f64)> = sm
            .poses
            .iter()
            .filter_map(|p| {
                let r = p.total_rolling_resistance_n;
                Some((x_of(p), r.p5_n?, r.p50_n?, r.p95_n?))
            })
            .collect();
        if rx.is_empty() {
            return Ok(());
        }
        let (lo, hi) = rx
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(r.1), b.max(r.3))
            });
        let (lo, hi) = canvas::padded(lo, hi, 0.05);
        let mut bottom = ChartBuilder::on(&panels[1])
            .margin(s.px(10.0))
            .x_label_area_size(s.px(48.0))
            .y_label_area_size(s.px(64.0))
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(draw_err)?;
        mesh(&mut bottom, s, x_desc, "total R_x (N)")?;
        let band: Vec<(f64, f64)> = rx
            .iter()
            .map(|r| (r.0, r.1))
            .chain(rx.iter().rev().map(|r| (r.0, r.3)))
            .collect();
        bottom
            .draw_series(std::iter::once(Polygon::new(
                band,
                canvas::SECOND_COLOR.mix(0.25).filled(),
            )))
            .map_err(draw_err)?;
        bottom
            .draw_series(LineSeries::new(
                rx.iter().map(|r| (r.0, r.2)),
                canvas::SECOND_COLOR.stroke_width(s.px(2.0)),
            ))
            .map_err(draw_err)?;
        Ok(())
    }
}

fn mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    s: Scale,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), FigureError> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(s.font(13.0))
        .axis_desc_style(s.font(14.0))
        .bold_line_style(canvas::GRID_COLOR.stroke_width(s.px(1.0)))
        .light_line_style(TRANSPARENT)
        .x_label_formatter(&canvas::tick)
        .y_label_formatter(&canvas::tick)
        .axis_style(BLACK.stroke_width(s.px(1.0)))
        .draw()
        .map_err(draw_err)
}
