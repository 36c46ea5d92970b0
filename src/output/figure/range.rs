//! The `start:stop:step` grids behind `--sweep theta1=-15:370:1` and `--loads-kn 2:24:0.5`.
//!
//! A grid runs from `start` in steps of `step` and includes `stop` when `stop` falls on the grid
//! (within a relative 1e-9 of a step, so that decimal steps such as 0.1 land on it). Values stay
//! in the user's units (degrees, metres, kN); callers convert at the boundary.

use super::FigureError;
use crate::physics::PoseVar;

/// The most samples one figure takes (per curve): four per pixel of the 2400 px wide PNG, far
/// more than a reader can tell apart. It bounds a figure's work before it starts (a loads
/// sample costs about 5 kB and 30 us, so 10 000 take about 50 MB and well under a second); a
/// typo such as `0:360:0.00001`, or a joint limit of 1e7 deg swept in 1-degree steps, is
/// refused with the count and what to change, not run until memory runs out.
pub(crate) const MAX_POINTS: usize = 10_000;

const GRID_FORM: &str = "START:STOP:STEP with STOP > START, STEP > 0, e.g. -15:370:1";
const SWEEP_FORM: &str =
    "VAR=START:STOP:STEP, VAR one of theta1, theta2, theta3, theta4 (deg) or ext (m), e.g. theta1=-15:370:1";

/// An evenly spaced, inclusive grid in user units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// First value, user units.
    pub start: f64,
    /// Last value, included when the steps reach it.
    pub stop: f64,
    /// Step, user units (> 0).
    pub step: f64,
}

impl Grid {
    /// Parses `START:STOP:STEP`; `field` names the option in errors.
    pub fn parse(field: &'static str, text: &str) -> Result<Grid, FigureError> {
        let bad = |reason: &str| FigureError::BadRange {
            field,
            text: text.to_string(),
            reason: reason.to_string(),
            expected: GRID_FORM,
        };
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let [start, stop, step] = parts.as_slice() else {
            return Err(bad("it needs three numbers separated by `:`"));
        };
        let num = |name: &str, s: &str| -> Result<f64, FigureError> {
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(&format!("{name} `{s}` is not a finite number"))),
            }
        };
        let grid = Grid {
            start: num("START", start)?,
            stop: num("STOP", stop)?,
            step: num("STEP", step)?,
        };
        if grid.step <= 0.0 {
            return Err(bad("STEP must be > 0"));
        }
        if grid.stop <= grid.start {
            return Err(bad("STOP must be greater than START"));
        }
        let n = grid.count();
        if n > MAX_POINTS {
            return Err(bad(&format!(
                "it has {} points, more than the {MAX_POINTS} a figure takes; use a STEP of at least {}",
                count_text(n),
                num_text(grid.least_step())
            )));
        }
        if n < 2 {
            return Err(bad("it has fewer than two points; use a smaller STEP"));
        }
        Ok(grid)
    }

    /// Number of grid points (saturating at `usize::MAX` for a grid too fine to count).
    pub fn count(&self) -> usize {
        let span = (self.stop - self.start) / self.step;
        ((span + 1e-9).floor() as usize).saturating_add(1)
    }

    /// The smallest step (rounded up to two significant digits) that keeps this grid's span
    /// within [`MAX_POINTS`].
    pub(crate) fn least_step(&self) -> f64 {
        let step = (self.stop - self.start) / (MAX_POINTS - 1) as f64;
        if !(step.is_finite() && step > 0.0) {
            return step;
        }
        let unit = 10f64.powf(step.log10().floor() - 1.0);
        (step / unit).ceil() * unit
    }

    /// The grid values; the last is exactly `stop` when `stop` lies on the grid.
    pub fn values(&self) -> Vec<f64> {
        let n = self.count();
        (0..n)
            .map(|i| {
                let x = self.start + i as f64 * self.step;
                if (x - self.stop).abs() <= 1e-9 * self.step {
                    self.stop
                } else {
                    x
                }
            })
            .collect()
    }

    /// The last grid value (at most `stop`).
    pub fn last(&self) -> f64 {
        self.values().last().copied().unwrap_or(self.start)
    }
}

/// A number as a message prints it: 9 significant digits, in exponent form when very large or
/// very small (`1e300`, not 301 digits; `10000000`, not `10000000.000000002`): the crate's one
/// formatter, [`crate::units::num::Precise`].
pub(crate) fn num_text(x: f64) -> String {
    crate::units::num::Precise(x).to_string()
}

/// A point count as it is printed: exact when it is countable, else "more than 10^19".
pub(crate) fn count_text(n: usize) -> String {
    if n == usize::MAX {
        format!("more than {}", usize::MAX)
    } else {
        n.to_string()
    }
}

/// A swept pose variable: `theta1=-15:370:1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// The pose variable.
    pub var: PoseVar,
    /// In degrees for angles, metres for the extension.
    pub grid: Grid,
}

impl Sweep {
    /// Parses `VAR=START:STOP:STEP` (user units: deg, or m for `ext`).
    pub fn parse(text: &str) -> Result<Sweep, FigureError> {
        let bad = |reason: &str| FigureError::BadRange {
            field: "--sweep",
            text: text.to_string(),
            reason: reason.to_string(),
            expected: SWEEP_FORM,
        };
        let Some((name, grid)) = text.split_once('=') else {
            return Err(bad("it needs `VAR=` before the range"));
        };
        let var = pose_var(name.trim())
            .ok_or_else(|| bad(&format!("`{}` is not a pose variable", name.trim())))?;
        let grid = Grid::parse("--sweep", grid).map_err(|e| match e {
            FigureError::BadRange { reason, .. } => bad(&reason),
            other => other,
        })?;
        Ok(Sweep { var, grid })
    }
}

/// The pose variable a user means by `theta1`, `theta1_deg`, `ext` or `ext_m`.
pub(crate) fn pose_var(name: &str) -> Option<PoseVar> {
    PoseVar::ALL
        .into_iter()
        .find(|v| name == v.field_name() || Some(name) == v.field_name().split('_').next())
}

/// The unit a pose variable is written in: `deg` or `m`.
pub(crate) fn user_unit(var: PoseVar) -> &'static str {
    if var.is_angle() {
        "deg"
    } else {
        "m"
    }
}

/// Converts a value in user units (deg or m) to the pose's units (rad or m).
pub(crate) fn to_pose_units(var: PoseVar, user_value: f64) -> f64 {
    if var.is_angle() {
        user_value.to_radians()
    } else {
        user_value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig4_grid_has_386_points_and_ends_on_stop() {
        let g = Grid::parse("--sweep", "-15:370:1").unwrap();
        let v = g.values();
        assert_eq!(v.len(), 386);
        assert_eq!(v[0], -15.0);
        assert_eq!(*v.last().unwrap(), 370.0);
    }

    #[test]
    fn decimal_step_lands_on_stop() {
        let v = Grid::parse("--loads-kn", "2:24:0.1").unwrap().values();
        assert_eq!(v.len(), 221);
        assert_eq!(*v.last().unwrap(), 24.0);
    }

    #[test]
    fn stop_off_the_grid_is_not_passed() {
        let v = Grid::parse("--loads-kn", "0:10:3").unwrap().values();
        assert_eq!(v, vec![0.0, 3.0, 6.0, 9.0]);
    }

    #[test]
    fn bad_grids_name_the_field_and_the_form() {
        for text in [
            "1:2",
            "a:2:1",
            "0:10:0",
            "0:10:-1",
            "5:1:1",
            "0:1e9:1e-3",
            "nan:1:1",
        ] {
            let e = Grid::parse("--loads-kn", text).unwrap_err().to_string();
            assert!(e.starts_with("--loads-kn:"), "{e}");
            assert!(e.contains("START:STOP:STEP"), "{e}");
        }
    }

    #[test]
    fn too_fine_grids_are_refused_with_a_step_that_works() {
        let e = Grid::parse("--sweep", "-15:10000000:1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("10000016 points") && e.contains("10000"), "{e}");
        let least = Grid {
            start: -15.0,
            stop: 1e7,
            step: 1.0,
        }
        .least_step();
        assert_eq!(least, 1100.0, "{least}");
        let ok = Grid::parse("--sweep", &format!("-15:10000000:{least}")).unwrap();
        assert!(ok.count() <= MAX_POINTS);
        // A grid too fine to count is refused, not overflowed.
        let e = Grid::parse("--loads-kn", "0:1e300:1e-300")
            .unwrap_err()
            .to_string();
        assert!(e.contains("more than") && e.contains("STEP"), "{e}");
        assert_eq!(
            Grid::parse("--loads-kn", "0:9999:1").unwrap().count(),
            MAX_POINTS
        );
    }

    #[test]
    fn sweep_parses_names_with_and_without_units() {
        let s = Sweep::parse("theta3_deg=-10:80:5").unwrap();
        assert_eq!(s.var, PoseVar::Theta3);
        assert_eq!(Sweep::parse("ext=0:3:0.5").unwrap().var, PoseVar::Ext);
        let e = Sweep::parse("theta9=0:1:1").unwrap_err().to_string();
        assert!(e.contains("theta9") && e.contains("theta1, theta2"), "{e}");
        let e = Sweep::parse("theta1:0:1").unwrap_err().to_string();
        assert!(e.starts_with("--sweep:"), "{e}");
    }
}
