//! Heat maps (the sweep's maps over two pose variables): cells coloured by value (viridis),
//! cells without a pose grey, a colour bar with the quantity and its unit. Drawn on the same
//! canvas as every figure ([`super::canvas`]: embedded fonts, print-resolution anti-aliased
//! PNG, SVG).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{self, draw_err, Plot, Scale};
use super::FigureError;
use crate::sweep::report::MapData;

/// Cells without a value (no pose in equilibrium there).
pub(crate) const EMPTY_CELL: RGBColor = RGBColor(200, 200, 200);

/// A heat map ready to draw: the sweep's numbers of one map ([`MapData`]: cell centres in
/// user units, `cells[ix + xs.len() * iy]`, titles and unit), checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatMap<'a>(&'a MapData);

impl<'a> HeatMap<'a> {
    /// Checks that the cells fill the grid of centres and that every value is finite.
    pub fn new(m: &'a MapData) -> Result<HeatMap<'a>, FigureError> {
        if m.xs.is_empty() || m.ys.is_empty() || m.cells.len() != m.xs.len() * m.ys.len() {
            return Err(FigureError::Draw(format!(
                "{}: {} cells for a {} x {} map (a shard file of another version?)",
                m.title,
                m.cells.len(),
                m.xs.len(),
                m.ys.len()
            )));
        }
        let all = m.xs.iter().chain(&m.ys).copied().map(Some);
        if let Some(index) = all
            .chain(m.cells.iter().copied())
            .flatten()
            .position(|v| !v.is_finite())
        {
            return Err(FigureError::NotFinite {
                what: m.title.clone(),
                index,
            });
        }
        Ok(HeatMap(m))
    }

    /// The value range of the colour scale (never empty).
    pub(crate) fn value_range(&self) -> (f64, f64) {
        let (lo, hi) = self
            .0
            .cells
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if !(lo.is_finite() && hi.is_finite()) {
            return (0.0, 1.0);
        }
        if hi <= lo {
            (lo, lo + 1e-9_f64.max(lo.abs() * 1e-9))
        } else {
            (lo, hi)
        }
    }
}

/// Viridis, from five control points; `t` in [0, 1] (the colour scale's position of a value
/// inside the map's own range).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const C: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let u = t * 4.0;
    let i = (u as usize).min(3);
    let f = u - i as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        mix(C[i].0, C[i + 1].0),
        mix(C[i].1, C[i + 1].1),
        mix(C[i].2, C[i + 1].2),
    )
}

/// Cell edges around centres (half way to each neighbour, half a step beyond the ends).
pub(crate) fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for i in 0..n - 1 {
        e.push(0.5 * (c[i] + c[i + 1]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

impl Plot for HeatMap<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let (head, rest) = root.split_vertically(s.px(52.0));
        let (w, _) = head.dim_in_pixel();
        let title_style = s
            .bold(22.0)
            .color(&canvas::TEXT_COLOR)
            .pos(Pos::new(HPos::Center, VPos::Top));
        head.draw_text(
            &self.0.title,
            &title_style,
            ((w / 2) as i32, s.px(12.0) as i32),
        )
        .map_err(draw_err)?;
        let (rw, _) = rest.dim_in_pixel();
        let (main, bar) = rest.split_horizontally(rw.saturating_sub(s.px(170.0)));
        let (lo, hi) = self.value_range();
        let (xe, ye) = (edges(&self.0.xs), edges(&self.0.ys));
        let mut chart = ChartBuilder::on(&main)
            .margin(s.px(12.0))
            .x_label_area_size(s.px(55.0))
            .y_label_area_size(s.px(75.0))
            .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.0.x_label.as_str())
            .y_desc(self.0.y_label.as_str())
            .label_style(s.font(15.0))
            .axis_desc_style(s.font(16.0))
            .x_label_formatter(&canvas::tick)
            .y_label_formatter(&canvas::tick)
            .draw()
            .map_err(draw_err)?;
        let nx = self.0.xs.len();
        chart
            .draw_series((0..self.0.ys.len()).flat_map(|iy| {
                let (xe, ye) = (&xe, &ye);
                (0..nx).map(move |ix| {
                    let color = match self.0.cells[ix + nx * iy] {
                        Some(v) => viridis((v - lo) / (hi - lo)),
                        None => EMPTY_CELL,
                    };
                    Rectangle::new([(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], color.filled())
                })
            }))
            .map_err(draw_err)?;
        draw_colour_bar(&bar, s, (lo, hi), self.0.unit, &[])
    }
}

/// The colour bar beside a map: viridis from `lo` (bottom) to `hi`, `unit` on its axis, and a
/// black line across it at each value of `marks` inside the range (a threshold the map marks).
pub(crate) fn draw_colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    s: Scale,
    (lo, hi): (f64, f64),
    unit: &str,
    marks: &[f64],
) -> Result<(), FigureError> {
    let mut cb = ChartBuilder::on(bar)
        .margin_top(s.px(12.0))
        .margin_bottom(s.px(67.0))
        .margin_right(s.px(10.0))
        .y_label_area_size(s.px(100.0))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(draw_err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(unit)
        .label_style(s.font(14.0))
        .axis_desc_style(s.font(15.0))
        .y_label_formatter(&canvas::tick)
        .draw()
        .map_err(draw_err)?;
    let steps = 128;
    cb.draw_series((0..steps).map(|k| {
        let a = lo + (hi - lo) * k as f64 / steps as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            viridis((k as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .map_err(draw_err)?;
    for &m in marks.iter().filter(|m| (lo..=hi).contains(*m)) {
        cb.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, m), (1.0, m)],
            s.stroke(BLACK, 2.5),
        )))
        .map_err(draw_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(xs: Vec<f64>, ys: Vec<f64>, cells: Vec<Option<f64>>) -> MapData {
        MapData {
            file: "m.png",
            title: "worst margin over theta4, ext".into(),
            x_label: "theta1 (deg)".into(),
            y_label: "theta3 (deg)".into(),
            unit: "margin (m)",
            xs,
            ys,
            cells,
        }
    }

    fn map() -> MapData {
        data(
            vec![0.0, 10.0, 20.0],
            vec![-5.0, 5.0],
            vec![
                Some(0.5),
                Some(-0.25),
                None,
                Some(1.0),
                Some(0.0),
                Some(0.75),
            ],
        )
    }

    #[test]
    fn edges_lie_half_way_between_centres() {
        assert_eq!(edges(&[0.0, 10.0, 30.0]), vec![-5.0, 5.0, 20.0, 40.0]);
        assert_eq!(edges(&[2.0]), vec![1.5, 2.5]);
    }

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
    }

    #[test]
    fn cells_that_do_not_fill_the_grid_or_are_not_finite_are_refused() {
        let short = data(vec![0.0, 1.0], vec![0.0], vec![None]);
        let e = HeatMap::new(&short).unwrap_err().to_string();
        assert!(e.contains("1 cells for a 2 x 1 map"), "{e}");
        let nan = data(vec![0.0], vec![0.0], vec![Some(f64::NAN)]);
        let e = HeatMap::new(&nan).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
        assert_eq!(HeatMap::new(&map()).unwrap().value_range(), (-0.25, 1.0));
    }

    #[test]
    fn the_map_draws_its_axes_and_colour_bar() {
        let m = map();
        let svg = canvas::to_svg(&HeatMap::new(&m).unwrap()).unwrap();
        for label in [
            "worst margin over theta4, ext",
            "theta1 (deg)",
            "theta3 (deg)",
            "margin (m)",
        ] {
            assert!(svg.contains(label), "SVG lacks `{label}`");
        }
        // The empty cell is grey; the others are viridis.
        assert!(
            svg.contains("#C8C8C8") || svg.contains("#c8c8c8"),
            "no grey cell"
        );
    }
}
