//! The pose grid: every combination of the pose variables within the joint limits, stepped
//! uniformly with both endpoints included, and its split into shards.
//!
//! theta1 is the innermost variable (the sweep's fast loop); the others ("outer" variables)
//! follow the order in which the boom chain uses them, so that a link's pose changes only when
//! one of the variables upstream of it changes (the interference cache relies on this).
//! A pose is named by one flat index: `outer_index * n_theta1 + theta1_index`.

use serde::{Deserialize, Serialize};

use crate::physics::{Joint, Machine, Pose, PoseVar};
use crate::units::num::Count;

/// Why a grid or shard could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// `--step-deg` outside (0, 90] or not finite; the value given.
    #[error("--step-deg must be a finite angle in (0, 90] degrees, got {0}")]
    BadAngleStep(f64),
    /// `--ext-step-m` outside (0, 10] or not finite; the value given.
    #[error("--ext-step-m must be a finite length in (0, 10] m, got {0}")]
    BadExtStep(f64),
    /// A grid of more than 1e15 poses; the count it would hold.
    #[error("the grid would hold {0:.3e} poses, above the limit of 1e15; use larger steps")]
    TooLarge(f64),
    /// A grid above the caller's limit.
    #[error("the grid would hold {poses} poses, above the limit of {limit}; use larger steps ({step_flags}) or raise the limit with {flag}")]
    OverLimit {
        /// Poses the grid would hold.
        poses: Count,
        /// The limit, poses.
        limit: u64,
        /// The flag that raises it.
        flag: &'static str,
        /// The flags that set the steps.
        step_flags: &'static str,
    },
    /// A shard index not in `0..count`, or a count of 0.
    #[error("--shard {index}/{count}: the shard index must be in 0..count and count >= 1")]
    BadShard {
        /// The index given.
        index: u64,
        /// The count given.
        count: u64,
    },
    /// A `--shard` text not of the form `i/N`; the text given.
    #[error("--shard must read `i/N` (e.g. 0/4), got `{0}`")]
    ShardSyntax(String),
}

/// A caller's own limit on the grid size, and the flag that changes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PoseCap {
    pub max_poses: u64,
    /// The flag that raises `max_poses` (`--max-poses`).
    pub flag: &'static str,
    /// The flags of the steps (`--step-deg, --ext-step-m`).
    pub step_flags: &'static str,
}

/// Grid spacing as the user gives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Angle step (degrees), in (0, 90].
    pub step_deg: f64,
    /// Extension step (m), in (0, 10].
    pub ext_step_m: f64,
}

impl Default for GridSpec {
    fn default() -> Self {
        GridSpec {
            step_deg: 1.0,
            ext_step_m: 0.1,
        }
    }
}

/// One swept variable and its values (radians or metres).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The pose variable.
    pub var: PoseVar,
    /// Its values, rad or m, ascending within the joint limits.
    pub values: Vec<f64>,
}

/// The whole grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseGrid {
    /// The steps the grid was built with.
    pub spec: GridSpec,
    /// theta1, the inner variable.
    pub theta1: Axis,
    /// The other variables, slowest first.
    pub outer: Vec<Axis>,
}

/// The number of values [`axis_values`] gives, computed without making them (in f64, so that
/// it cannot overflow: an absurd axis gives a huge or infinite count, never a wrapped one).
pub(crate) fn axis_len(lo: f64, hi: f64, step: f64) -> f64 {
    if !(hi > lo) {
        return 1.0;
    }
    let n_full = ((hi - lo) / step * (1.0 + 1e-12)).floor();
    if !(n_full < 1e15) {
        return n_full + 2.0;
    }
    let last = lo + n_full * step;
    n_full + 1.0 + if hi - last > 1e-9 * step { 1.0 } else { 0.0 }
}

/// Values from `lo` to `hi` by `step`, both endpoints included (the last step may be short).
/// Allocates `axis_len` values: callers bound it first.
pub fn axis_values(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if hi <= lo {
        return vec![lo];
    }
    // A last step shorter than 1e-9 of a step is rounding, not a real point.
    let n_full = ((hi - lo) / step * (1.0 + 1e-12)).floor() as usize;
    let mut v: Vec<f64> = (0..=n_full).map(|k| lo + k as f64 * step).collect();
    let last = *v.last().unwrap_or(&lo);
    if hi - last > 1e-9 * step {
        v.push(hi);
    } else if let Some(l) = v.last_mut() {
        *l = hi;
    }
    v
}

fn spec_ok(spec: GridSpec) -> Result<(), GridError> {
    if !(spec.step_deg.is_finite() && spec.step_deg > 0.0 && spec.step_deg <= 90.0) {
        return Err(GridError::BadAngleStep(spec.step_deg));
    }
    if !(spec.ext_step_m.is_finite() && spec.ext_step_m > 0.0 && spec.ext_step_m <= 10.0) {
        return Err(GridError::BadExtStep(spec.ext_step_m));
    }
    Ok(())
}

/// The step of `var` (radians or metres).
fn var_step(spec: GridSpec, var: PoseVar) -> f64 {
    if var.is_angle() {
        spec.step_deg.to_radians()
    } else {
        spec.ext_step_m
    }
}

fn var_len(machine: &Machine, spec: GridSpec, var: PoseVar) -> f64 {
    let [lo, hi] = machine.boom.limits.get(var);
    axis_len(lo, hi, var_step(spec, var))
}

/// The order in which the chain uses the pose variables (theta1 excluded).
pub fn chain_order(machine: &Machine) -> Vec<PoseVar> {
    let mut order = Vec::new();
    for link in &machine.boom.links {
        let var = match link.joint {
            Joint::Revolute { var, .. } | Joint::Prismatic { var, .. } => Some(var),
            Joint::Fixed => None,
        };
        if let Some(v) = var {
            if v != PoseVar::Theta1 && !order.contains(&v) {
                order.push(v);
            }
        }
    }
    for v in PoseVar::ALL {
        if v != PoseVar::Theta1 && !order.contains(&v) {
            order.push(v);
        }
    }
    order
}

impl PoseGrid {
    /// The grid, refused above 1e15 poses (the sweep's own limit).
    pub fn new(machine: &Machine, spec: GridSpec) -> Result<PoseGrid, GridError> {
        Self::build(machine, spec, None)
    }

    /// The grid, refused above the caller's limit (and above 1e15 poses whatever it is). The
    /// size is computed before any axis is made.
    pub(crate) fn new_capped(
        machine: &Machine,
        spec: GridSpec,
        cap: PoseCap,
    ) -> Result<PoseGrid, GridError> {
        Self::build(machine, spec, Some(cap))
    }

    /// Poses the grid of `spec` would hold, computed without making it.
    pub fn count(machine: &Machine, spec: GridSpec) -> Result<f64, GridError> {
        spec_ok(spec)?;
        Ok(std::iter::once(PoseVar::Theta1)
            .chain(chain_order(machine))
            .map(|v| var_len(machine, spec, v))
            .product())
    }

    fn build(
        machine: &Machine,
        spec: GridSpec,
        cap: Option<PoseCap>,
    ) -> Result<PoseGrid, GridError> {
        let total = Self::count(machine, spec)?;
        if let Some(cap) = cap {
            if !(total <= cap.max_poses as f64) {
                return Err(GridError::OverLimit {
                    poses: Count(total),
                    limit: cap.max_poses,
                    flag: cap.flag,
                    step_flags: cap.step_flags,
                });
            }
        }
        if !(total <= 1e15) {
            return Err(GridError::TooLarge(total));
        }
        let make = |var: PoseVar| {
            let [lo, hi] = machine.boom.limits.get(var);
            Axis {
                var,
                values: axis_values(lo, hi, var_step(spec, var)),
            }
        };
        Ok(PoseGrid {
            spec,
            theta1: make(PoseVar::Theta1),
            outer: chain_order(machine).into_iter().map(make).collect(),
        })
    }

    /// Values along theta1 (the inner axis).
    pub fn n_theta1(&self) -> usize {
        self.theta1.values.len()
    }

    /// Number of outer tuples.
    pub fn n_outer(&self) -> u64 {
        self.outer.iter().map(|a| a.values.len() as u64).product()
    }

    /// Poses in the grid: theta1 values times outer tuples.
    pub fn n_poses(&self) -> u64 {
        self.n_outer() * self.n_theta1() as u64
    }

    /// Per-axis indices of outer tuple `outer_index`, slowest first.
    pub fn outer_indices(&self, mut outer_index: u64, out: &mut [u32]) {
        for (k, axis) in self.outer.iter().enumerate().rev() {
            let n = axis.values.len() as u64;
            out[k] = (outer_index % n) as u32;
            outer_index /= n;
        }
    }

    /// The outer tuple of per-axis indices (slowest first); the inverse of [`Self::outer_indices`].
    pub fn outer_index_of(&self, idx: &[u32]) -> u64 {
        self.outer
            .iter()
            .zip(idx)
            .fold(0, |acc, (a, &i)| acc * a.values.len() as u64 + i as u64)
    }

    /// The pose of outer tuple `outer_index` with theta1 at index `j1`.
    pub fn pose(&self, outer_index: u64, j1: usize) -> Pose {
        let mut pose = Pose {
            theta1_rad: self.theta1.values[j1],
            theta2_rad: 0.0,
            theta3_rad: 0.0,
            theta4_rad: 0.0,
            ext_m: 0.0,
        };
        let mut rest = outer_index;
        for axis in self.outer.iter().rev() {
            let n = axis.values.len() as u64;
            pose.set(axis.var, axis.values[(rest % n) as usize]);
            rest /= n;
        }
        pose
    }

    /// The pose of flat index `index`.
    pub fn pose_of_index(&self, index: u64) -> Pose {
        let n1 = self.n_theta1() as u64;
        self.pose(index / n1, (index % n1) as usize)
    }

    /// Index of the axis value nearest `value` on `axis`.
    pub(crate) fn nearest(axis: &Axis, value: f64) -> usize {
        let mut best = 0;
        for (i, v) in axis.values.iter().enumerate() {
            if (v - value).abs() < (axis.values[best] - value).abs() {
                best = i;
            }
        }
        best
    }

    /// The outer axis of `var`, with its position among the outer axes.
    pub fn outer_axis(&self, var: PoseVar) -> Option<(usize, &Axis)> {
        self.outer.iter().enumerate().find(|(_, a)| a.var == var)
    }
}

/// A part of the grid: shard `index` of `count`, by contiguous ranges of outer tuples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// The shard's index, from 0.
    pub index: u64,
    /// Shards the grid is split into (at least 1).
    pub count: u64,
}

impl Shard {
    /// The whole grid as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; refuses an index not below the count, or a count of 0.
    pub fn new(index: u64, count: u64) -> Result<Shard, GridError> {
        if count == 0 || index >= count {
            return Err(GridError::BadShard { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Parses `i/N`.
    pub fn parse(s: &str) -> Result<Shard, GridError> {
        let (a, b) = s
            .split_once('/')
            .ok_or_else(|| GridError::ShardSyntax(s.into()))?;
        let index = a
            .trim()
            .parse()
            .map_err(|_| GridError::ShardSyntax(s.into()))?;
        let count = b
            .trim()
            .parse()
            .map_err(|_| GridError::ShardSyntax(s.into()))?;
        Shard::new(index, count)
    }

    /// The outer tuples `[start, end)` of this shard.
    pub(crate) fn outer_range(&self, n_outer: u64) -> (u64, u64) {
        let at = |i: u64| ((i as u128 * n_outer as u128) / self.count as u128) as u64;
        (at(self.index), at(self.index + 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_included_and_short_last_steps_kept() {
        let v = axis_values(-13.5, 80.0, 1.0);
        assert_eq!(v.len(), 95);
        assert_eq!(v[0], -13.5);
        assert_eq!(*v.last().unwrap(), 80.0);
        assert!((v[93] - 79.5).abs() < 1e-12);
        let e = axis_values(0.0, 3.683, 0.1);
        assert_eq!(e.len(), 38);
        assert_eq!(*e.last().unwrap(), 3.683);
        assert_eq!(axis_values(-15.0, 370.0, 1.0).len(), 386);
        assert_eq!(axis_values(0.3, 0.3, 1.0), vec![0.3]);
    }

    #[test]
    fn axis_len_counts_what_axis_values_makes_and_never_wraps() {
        for (lo, hi, step) in [
            (-13.5, 80.0, 1.0),
            (0.0, 3.683, 0.1),
            (-15.0, 370.0, 1.0),
            (0.3, 0.3, 1.0),
            (0.0, 1.0, 0.1),
            (0.0, 1.0 + 1e-13, 0.1),
            (-0.26, 6.46, 0.0873),
            (2.0, 1.0, 0.5),
        ] {
            assert_eq!(
                axis_len(lo, hi, step),
                axis_values(lo, hi, step).len() as f64,
                "{lo} {hi} {step}"
            );
        }
        // Sizes no integer holds: a count, not a wrap or a panic.
        assert!(axis_len(-15.0, 1e20, 1e-300).is_infinite());
        assert!(axis_len(-15.0, 370.0, 1e-300) > 1e300);
        assert!(axis_len(0.0, f64::MAX, f64::MIN_POSITIVE) > 1e300);
    }

    #[test]
    fn shards_tile_the_outer_range() {
        let n = 1001;
        let mut next = 0;
        for i in 0..7 {
            let (a, b) = Shard::new(i, 7).unwrap().outer_range(n);
            assert_eq!(a, next);
            next = b;
        }
        assert_eq!(next, n);
        assert!(Shard::parse("3/2").is_err());
        assert!(Shard::parse("x").is_err());
        assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 1, count: 4 });
    }
}
