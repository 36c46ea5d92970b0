//! The swing-limit map (`boomsim figure swing-limit`): the largest safe turntable swing rate
//! ([`crate::physics::dynamics::swing::max_safe_swing_rate`], shared/MODEL.md 11.1) over
//! theta1 x ext at the scenario's boom elevation (theta2, theta3, theta4 of `[pose]`), on the
//! machine's `[ground]`, with the scenario's turntable acceleration and stopping limits and its
//! required margin (`safety.margin_threshold_m`).
//!
//! Cells are coloured by the rate in deg/s (viridis, from 0 to the fastest bounded cell; the
//! colours saturate at 50 times the turntable's rate limit, and the subtitle says so); grey
//! cells are unbounded (no swing rate brings the margin below the required one), red cells are unsafe at rest (the pose fails the margin standing still).
//! Cells whose safe rate is below the turntable's rate limit (`[boom.rates]`) are hatched and
//! a black contour runs along the boundary of that region; the colour bar marks the limit.
//!
//! The grid runs over the joint limits of theta1 and ext in steps of at most
//! `--theta1-step-deg` and `--ext-step-m` (shortened so that both limits are cells), at most
//! [`MAX_CELLS`] cells. The CSV has one row per cell (theta1 fastest):
//! `theta1_deg, ext_m, max_safe_swing_rate_deg_s` (empty: unbounded; 0 with `binding_phase`
//! `rest`: unsafe at rest), `rate_limit_deg_s`, `binding_phase`, `binding_direction`
//! (`increasing`/`decreasing` theta1; empty at rest and cruising) and `binding_edge`.

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use super::canvas::{self, draw_err, Plot, Scale, Swatch};
use super::heatmap::{draw_colour_bar, edges, viridis, EMPTY_CELL};
use super::range::{count_text, num_text};
use super::FigureError;
use crate::physics::dynamics::profile::JointLimits;
use crate::physics::dynamics::swing::{max_safe_swing_rate, SwingLimit};
use crate::physics::{Ground, Machine, Pose, PoseVar};

/// Default theta1 step, deg.
pub const DEFAULT_THETA1_STEP_DEG: f64 = 5.0;
/// Default ext step, m.
pub const DEFAULT_EXT_STEP_M: f64 = 0.25;
/// The theta1 steps taken, deg.
pub const THETA1_STEP_RANGE_DEG: (f64, f64) = (0.1, 90.0);
/// The ext steps taken, m.
pub const EXT_STEP_RANGE_M: (f64, f64) = (0.001, 10.0);
/// The most cells a map takes: each costs three wrenches (tens of microseconds), and 20 000
/// cells are finer than the 1200 px wide figure can show; a typo such as a 0.001 m step over a
/// long boom is refused before any work.
pub const MAX_CELLS: usize = 20_000;
/// The colour scale ends at this multiple of the rate limit at most (a cell above it shows the
/// top colour), so that a few very fast cells (near-unbounded poses) do not squash the rest of
/// the map.
const COLOUR_CAP: f64 = 50.0;

const UNSAFE_AT_REST: RGBColor = canvas::ROLLOVER_FILL;

/// The grid steps of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingSteps {
    /// theta1 step, deg ([`THETA1_STEP_RANGE_DEG`]).
    pub theta1_step_deg: f64,
    /// ext step, m ([`EXT_STEP_RANGE_M`]).
    pub ext_step_m: f64,
}

impl Default for SwingSteps {
    fn default() -> Self {
        SwingSteps {
            theta1_step_deg: DEFAULT_THETA1_STEP_DEG,
            ext_step_m: DEFAULT_EXT_STEP_M,
        }
    }
}

/// The map's numbers: one [`SwingLimit`] per cell, `cells[ix + theta1_deg.len() * iy]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingMap {
    /// Cell centres along theta1, deg.
    pub theta1_deg: Vec<f64>,
    /// Cell centres along ext, m.
    pub ext_m: Vec<f64>,
    /// The limit of each cell, theta1 fastest.
    pub cells: Vec<SwingLimit>,
    /// The pose the map varies theta1 and ext of.
    pub base: Pose,
    /// The turntable's limits, rad/s and rad/s².
    pub limits: JointLimits,
    /// The required margin, m.
    pub required_margin_m: f64,
}

/// One CSV row.
#[derive(Debug, Clone, Serialize)]
struct SwingRecord {
    theta1_deg: f64,
    ext_m: f64,
    max_safe_swing_rate_deg_s: Option<f64>,
    rate_limit_deg_s: f64,
    binding_phase: Option<&'static str>,
    binding_direction: Option<&'static str>,
    binding_edge: Option<String>,
}

fn bad_step(field: &'static str, value: f64, (lo, hi): (f64, f64), unit: &str) -> FigureError {
    FigureError::BadRange {
        field,
        text: num_text(value),
        reason: format!(
            "the step must be from {} to {} {unit}",
            num_text(lo),
            num_text(hi)
        ),
        expected: if unit == "deg" {
            "a theta1 step in degrees, from 0.1 to 90"
        } else {
            "an ext step in metres, from 0.001 to 10"
        },
    }
}

fn check_step(
    field: &'static str,
    value: f64,
    range: (f64, f64),
    unit: &str,
) -> Result<(), FigureError> {
    if value.is_finite() && (range.0..=range.1).contains(&value) {
        Ok(())
    } else {
        Err(bad_step(field, value, range, unit))
    }
}

/// A joint limit in user units, tidied (`-15`, not `-14.999999999999998`).
fn tidy(x: f64) -> f64 {
    let t = (x * 1e9).round() / 1e9;
    if t.is_finite() {
        t
    } else {
        x
    }
}

/// The number of intervals from `lo` to `hi` in steps of at most `step` (as f64: it may be
/// beyond counting).
fn intervals(lo: f64, hi: f64, step: f64) -> f64 {
    if hi > lo {
        ((hi - lo) / step - 1e-9).ceil().max(1.0)
    } else {
        0.0
    }
}

/// `n` intervals from `lo` to `hi`, both included (`lo` alone when `n` is 0).
fn axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 0 {
        return vec![lo];
    }
    (0..=n)
        .map(|i| {
            if i == n {
                hi
            } else {
                lo + (hi - lo) * i as f64 / n as f64
            }
        })
        .collect()
}

/// The two axes over the joint limits, checked: the steps in range and at most [`MAX_CELLS`]
/// cells.
pub fn grid(machine: &Machine, steps: &SwingSteps) -> Result<(Vec<f64>, Vec<f64>), FigureError> {
    check_step(
        "--theta1-step-deg",
        steps.theta1_step_deg,
        THETA1_STEP_RANGE_DEG,
        "deg",
    )?;
    check_step("--ext-step-m", steps.ext_step_m, EXT_STEP_RANGE_M, "m")?;
    let [t_lo, t_hi] = machine
        .boom
        .limits
        .get(PoseVar::Theta1)
        .map(f64::to_degrees)
        .map(tidy);
    let [e_lo, e_hi] = machine.boom.limits.get(PoseVar::Ext).map(tidy);
    let (nt, ne) = (
        intervals(t_lo, t_hi, steps.theta1_step_deg),
        intervals(e_lo, e_hi, steps.ext_step_m),
    );
    let cells = (nt + 1.0) * (ne + 1.0);
    if !(cells <= MAX_CELLS as f64) {
        return Err(FigureError::TooManySamples {
            what: format!(
                "the swing-limit map (theta1 [{}, {}] deg in steps of {} deg by ext [{}, {}] m in steps of {} m)",
                num_text(t_lo),
                num_text(t_hi),
                num_text(steps.theta1_step_deg),
                num_text(e_lo),
                num_text(e_hi),
                num_text(steps.ext_step_m)
            ),
            count: if cells < usize::MAX as f64 {
                count_text(cells as usize)
            } else {
                count_text(usize::MAX)
            },
            max: MAX_CELLS,
            how: "give a larger --theta1-step-deg or --ext-step-m, or narrow boom.limits".into(),
        });
    }
    Ok((axis(t_lo, t_hi, nt as usize), axis(e_lo, e_hi, ne as usize)))
}

/// The pose of one cell: `base` with theta1 and ext, kept inside the joint limits (a tidied
/// limit may lie one rounding unit outside).
pub fn cell_pose(machine: &Machine, base: &Pose, theta1_deg: f64, ext_m: f64) -> Pose {
    let lim = &machine.boom.limits;
    let clamp = |v: f64, [lo, hi]: [f64; 2]| v.max(lo).min(hi);
    let mut p = *base;
    p.theta1_rad = clamp(theta1_deg.to_radians(), lim.get(PoseVar::Theta1));
    p.ext_m = clamp(ext_m, lim.get(PoseVar::Ext));
    p
}

/// The swing limit at every cell of the grid (in parallel); `on_cell` is called once per cell.
#[allow(clippy::too_many_arguments)]
pub fn swing_map(
    machine: &Machine,
    base: &Pose,
    ground: &Ground,
    limits: &JointLimits,
    required_margin_m: f64,
    (theta1_deg, ext_m): (Vec<f64>, Vec<f64>),
    on_cell: &(dyn Fn() + Sync),
) -> Result<SwingMap, FigureError> {
    let nx = theta1_deg.len();
    let cells = (0..nx * ext_m.len())
        .into_par_iter()
        .map(|i| {
            let (t, e) = (theta1_deg[i % nx], ext_m[i / nx]);
            let pose = cell_pose(machine, base, t, e);
            let r = max_safe_swing_rate(machine, &pose, ground, limits, required_margin_m).map_err(
                |error| FigureError::Swing {
                    theta1_deg: t,
                    ext_m: e,
                    error,
                },
            );
            on_cell();
            r
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SwingMap {
        theta1_deg,
        ext_m,
        cells,
        base: *base,
        limits: *limits,
        required_margin_m,
    })
}

impl SwingMap {
    fn records(&self) -> Vec<SwingRecord> {
        let nx = self.theta1_deg.len();
        self.cells
            .iter()
            .enumerate()
            .map(|(i, c)| SwingRecord {
                theta1_deg: self.theta1_deg[i % nx],
                ext_m: self.ext_m[i / nx],
                max_safe_swing_rate_deg_s: c.max_rate_deg_s(),
                rate_limit_deg_s: c.rate_limit_rad_s.to_degrees(),
                binding_phase: c.binding.map(|b| b.phase.name()),
                binding_direction: c.binding.and_then(|b| b.direction.map(|d| d.name())),
                binding_edge: c.binding.map(|b| b.edge.describe()),
            })
            .collect()
    }

    /// The CSV beside the figure (see the module doc), through the column table.
    pub fn to_csv(&self) -> Result<String, FigureError> {
        Ok(crate::output::columns::to_csv(self.records())?)
    }

    /// The colour scale's range, deg/s: 0 to the fastest bounded cell, at least 1.5 and at
    /// most [`COLOUR_CAP`] times the rate limit (so the limit is on the bar).
    /// Also whether the scale is capped below the fastest cell.
    fn colour_range(&self) -> (f64, f64, bool) {
        let limit = self.limits.rate_max_per_s.to_degrees();
        let fastest = self
            .cells
            .iter()
            .filter_map(SwingLimit::max_rate_deg_s)
            .fold(0.0, f64::max);
        let hi = fastest.clamp(1.5 * limit, COLOUR_CAP * limit);
        (0.0, hi, fastest > hi)
    }
}

/// The map ready to draw.
#[derive(Debug, Clone)]
pub struct SwingLimitPlot<'a> {
    /// The numbers.
    pub map: &'a SwingMap,
    /// The title.
    pub title: String,
    /// One or more lines under it.
    pub subtitle: String,
}

impl<'a> SwingLimitPlot<'a> {
    /// The plot of `map` for scenario `name`, its subtitle saying what was held and assumed.
    pub fn new(map: &'a SwingMap, name: &str) -> SwingLimitPlot<'a> {
        let deg = |r: f64| canvas::tick(&r.to_degrees());
        let b = &map.base;
        let (_, hi, capped) = map.colour_range();
        let saturate = if capped {
            format!("; colours saturate at {} deg/s", canvas::tick(&hi))
        } else {
            String::new()
        };
        SwingLimitPlot {
            map,
            title: "Largest safe turntable swing rate over theta1 and ext".into(),
            subtitle: format!(
                "scenario {name}; theta2 {}, theta3 {}, theta4 {} deg; truck at rest, a swing from rest through the pose and a stop, either way\nturntable acceleration {} deg/s^2, stop {} deg/s^2, rate limit {} deg/s; required margin {} m{saturate}",
                deg(b.theta2_rad),
                deg(b.theta3_rad),
                deg(b.theta4_rad),
                deg(map.limits.accel_max_per_s2),
                deg(map.limits.stop_max_per_s2),
                deg(map.limits.rate_max_per_s),
                canvas::tick(&map.required_margin_m),
            ),
        }
    }

    fn legend(&self) -> Vec<(Swatch, String)> {
        let m = canvas::tick(&self.map.required_margin_m);
        let limit = canvas::tick(&self.map.limits.rate_max_per_s.to_degrees());
        vec![
            (
                Swatch::Line(BLACK),
                format!("contour of the rate limit {limit} deg/s; the hatched cells are below it"),
            ),
            (
                Swatch::Band(UNSAFE_AT_REST, 1.0),
                format!("unsafe at rest: margin below {m} m standing still (rate 0)"),
            ),
            (
                Swatch::Band(EMPTY_CELL, 1.0),
                format!("unbounded: no swing rate brings the margin below {m} m"),
            ),
        ]
    }
}

impl Plot for SwingLimitPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let m = self.map;
        let body = canvas::frame(root, s, &self.title, &self.subtitle, &self.legend())?;
        let (bw, _) = body.dim_in_pixel();
        let (main, bar) = body.split_horizontally(bw.saturating_sub(s.px(150.0)));
        let (lo, hi, _) = self.map.colour_range();
        let (xe, ye) = (edges(&m.theta1_deg), edges(&m.ext_m));
        let mut chart = ChartBuilder::on(&main)
            .margin(s.px(12.0))
            .x_label_area_size(s.px(55.0))
            .y_label_area_size(s.px(75.0))
            .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("theta1 (deg)")
            .y_desc("ext (m)")
            .label_style(s.font(15.0))
            .axis_desc_style(s.font(16.0))
            .x_label_formatter(&canvas::tick)
            .y_label_formatter(&canvas::tick)
            .draw()
            .map_err(draw_err)?;
        let nx = m.theta1_deg.len();
        let ny = m.ext_m.len();
        let rect = |ix: usize, iy: usize| [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])];
        chart
            .draw_series((0..nx * ny).map(|i| {
                let c = &m.cells[i];
                let color = match c.max_rate_deg_s() {
                    _ if c.unsafe_at_rest() => UNSAFE_AT_REST,
                    None => EMPTY_CELL,
                    Some(v) => viridis((v - lo) / (hi - lo)),
                };
                Rectangle::new(rect(i % nx, i / nx), color.filled())
            }))
            .map_err(draw_err)?;
        let below = |ix: usize, iy: usize| m.cells[ix + nx * iy].below_rate_limit();
        // Hatch: one white diagonal per cell below the limit (not the red ones).
        let hatch = s.stroke(WHITE, 1.0);
        chart
            .draw_series((0..nx * ny).filter_map(|i| {
                let (ix, iy) = (i % nx, i / nx);
                (below(ix, iy) && !m.cells[i].unsafe_at_rest()).then(|| {
                    PathElement::new(vec![(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], hatch)
                })
            }))
            .map_err(draw_err)?;
        // Contour: the cell edges between a cell below the limit and one that is not.
        let line = s.stroke(BLACK, 2.0);
        let mut segments = Vec::new();
        for iy in 0..ny {
            for ix in 0..nx {
                if ix + 1 < nx && below(ix, iy) != below(ix + 1, iy) {
                    segments.push(vec![(xe[ix + 1], ye[iy]), (xe[ix + 1], ye[iy + 1])]);
                }
                if iy + 1 < ny && below(ix, iy) != below(ix, iy + 1) {
                    segments.push(vec![(xe[ix], ye[iy + 1]), (xe[ix + 1], ye[iy + 1])]);
                }
            }
        }
        chart
            .draw_series(segments.into_iter().map(|p| PathElement::new(p, line)))
            .map_err(draw_err)?;
        draw_colour_bar(
            &bar,
            s,
            (lo, hi),
            "largest safe swing rate (deg/s)",
            &[m.limits.rate_max_per_s.to_degrees()],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axis_ends_on_both_limits_in_steps_of_at_most_the_step() {
        assert_eq!(
            axis(0.0, 1.0, intervals(0.0, 1.0, 0.25) as usize),
            vec![0.0, 0.25, 0.5, 0.75, 1.0]
        );
        let a = axis(0.0, 3.683, intervals(0.0, 3.683, 0.25) as usize);
        assert_eq!((a.len(), a[0], a[a.len() - 1]), (16, 0.0, 3.683));
        assert!(a.windows(2).all(|w| w[1] - w[0] <= 0.25));
        assert_eq!(
            axis(15.0, 15.0, intervals(15.0, 15.0, 1.0) as usize),
            vec![15.0]
        );
    }

    #[test]
    fn steps_outside_their_range_and_too_many_cells_are_refused() {
        let mut m = crate::scenario::load("paper-fig4", &[]).unwrap().machine;
        let (t, e) = grid(&m, &SwingSteps::default()).unwrap();
        assert_eq!((t.len(), e.len()), (78, 16));
        for (steps, field) in [
            (
                SwingSteps {
                    theta1_step_deg: 0.0,
                    ..Default::default()
                },
                "--theta1-step-deg",
            ),
            (
                SwingSteps {
                    theta1_step_deg: f64::NAN,
                    ..Default::default()
                },
                "--theta1-step-deg",
            ),
            (
                SwingSteps {
                    ext_step_m: 11.0,
                    ..Default::default()
                },
                "--ext-step-m",
            ),
        ] {
            let err = grid(&m, &steps).unwrap_err().to_string();
            assert!(err.starts_with(field) && err.contains("from"), "{err}");
        }
        let fine = SwingSteps {
            theta1_step_deg: 0.1,
            ext_step_m: 0.001,
        };
        let err = grid(&m, &fine).unwrap_err().to_string();
        assert!(
            err.contains("20000") && err.contains("--ext-step-m"),
            "{err}"
        );
        m.boom.limits.theta1_rad[1] = 1e300;
        let err = grid(&m, &SwingSteps::default()).unwrap_err().to_string();
        assert!(err.contains("more than") && err.len() < 600, "{err}");
    }
}
