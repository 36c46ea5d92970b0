//! What every accumulator of one sweep shares: histogram ranges (from a coarse probe), the
//! front's column width, the map slices and caps, and the grid fingerprint.

use super::maps::{SliceSpec, MAP_MAX_X, MAP_MAX_Y};
use crate::physics::PoseVar;
use crate::sweep::grid::PoseGrid;
use crate::sweep::kernel::{Kernel, Status};
use crate::sweep::simd::SupportedIsa;

/// Layout shared by every accumulator of one sweep.
pub(crate) struct Layout {
    pub fingerprint: String,
    pub n_pairs: usize,
    /// Histogram ranges: margin, total R_x, each wheel's load (see [`Layout::fit_ranges`]).
    pub margin_range: (f64, f64),
    pub rx_range: (f64, f64),
    pub load_range: [(f64, f64); 4],
    /// One tire's R_x under the whole weight: the front's R_x columns span `[0, rx_hi)`.
    pub rx_hi: f64,
    pub slice: SliceSpec,
    /// Most map cells along x and y (default [`MAP_MAX_X`], [`MAP_MAX_Y`]).
    pub map_max: (usize, usize),
    /// The instruction set of the accumulators' hot loops (the kernel's).
    pub isa: SupportedIsa,
}

impl Layout {
    /// `slice_at`: the pose whose outer values fix the slices (ext is set to its maximum).
    pub fn new(kernel: &Kernel, slice_at: &crate::physics::Pose) -> Layout {
        let grid = kernel.grid;
        let m_hi = kernel.max_margin_m();
        let rx_hi = kernel
            .tables
            .iter()
            .filter_map(|t| t.response(kernel.normal_n).ok())
            .map(|s| s.rolling_resistance_n)
            .fold(0.0, f64::max);
        let fixed = grid
            .outer
            .iter()
            .filter(|a| a.var != PoseVar::Theta3)
            .map(|a| {
                let i = if a.var == PoseVar::Ext {
                    a.values.len() - 1
                } else {
                    PoseGrid::nearest(a, slice_at.get(a.var))
                };
                (a.var, i as u32)
            })
            .collect();
        Layout {
            fingerprint: fingerprint(grid),
            n_pairs: kernel.interference.n_pairs(),
            margin_range: (-m_hi, m_hi),
            rx_range: (0.0, if rx_hi > 0.0 { rx_hi } else { 1.0 }),
            load_range: [(0.0, kernel.normal_n); 4],
            rx_hi: if rx_hi > 0.0 { rx_hi } else { 1.0 },
            slice: SliceSpec { fixed },
            map_max: (MAP_MAX_X, MAP_MAX_Y),
            isa: kernel.isa,
        }
    }

    /// Narrows the histogram ranges to what the poses use, from a sweep of `probe` (the same
    /// machine on a coarse grid): each range becomes the probe's least and largest value widened
    /// by a quarter of their spread on both sides, kept within the bounds every pose obeys
    /// (loads and R_x not below zero, loads not above the weight, margins not above the
    /// support polygon's inradius). Poses outside still count, in the under- and overflow bins.
    /// The probe is a function of the scenario and the grid only, so every shard of a sweep
    /// gets the same ranges. Without a probe pose in equilibrium the bounds stay as they are.
    pub(crate) fn fit_ranges(&mut self, probe: &Kernel) {
        let n1 = probe.grid.n_theta1();
        let mut lo = [f64::INFINITY; 6];
        let mut hi = [f64::NEG_INFINITY; 6];
        let mut s = probe.scratch();
        for o in 0..probe.grid.n_outer() {
            let b = probe.outer(o, &mut s);
            for j in 0..n1 {
                if b.status[j] != Status::Ok {
                    continue;
                }
                // The margin histogram counts rollover poses too; the others do not.
                let vals = [
                    b.margin_m[j],
                    b.rx_n[j],
                    b.load_n[0][j],
                    b.load_n[1][j],
                    b.load_n[2][j],
                    b.load_n[3][j],
                ];
                let n = if b.rollover[j] { 1 } else { 6 };
                for q in 0..n {
                    if vals[q].is_finite() {
                        lo[q] = lo[q].min(vals[q]);
                        hi[q] = hi[q].max(vals[q]);
                    }
                }
            }
        }
        let widen = |q: usize, floor: f64, ceil: f64, current: (f64, f64)| {
            if !(lo[q].is_finite() && hi[q].is_finite()) {
                return current;
            }
            let pad = 0.25 * (hi[q] - lo[q]) + 1e-9 * hi[q].abs().max(lo[q].abs()).max(1e-9);
            let (a, b) = ((lo[q] - pad).max(floor), (hi[q] + pad).min(ceil));
            if b > a {
                (a, b)
            } else {
                current
            }
        };
        self.margin_range = widen(0, f64::NEG_INFINITY, self.margin_range.1, self.margin_range);
        self.rx_range = widen(1, 0.0, f64::INFINITY, self.rx_range);
        let w = probe.normal_n;
        for i in 0..4 {
            self.load_range[i] = widen(2 + i, 0.0, w, self.load_range[i]);
        }
    }
}

/// The probe grid of [`Layout::fit_ranges`]: 5 deg and 0.5 m, or the sweep's own steps if
/// coarser.
pub(crate) fn probe_spec(spec: crate::sweep::grid::GridSpec) -> crate::sweep::grid::GridSpec {
    crate::sweep::grid::GridSpec {
        step_deg: spec.step_deg.max(5.0),
        ext_step_m: spec.ext_step_m.max(0.5),
    }
}

/// A string that two sweeps share only if they ran on the same grid and machine layout.
pub(crate) fn fingerprint(grid: &PoseGrid) -> String {
    let mut s = format!(
        "step_deg={} ext_step_m={} theta1:{}[{},{}]",
        grid.spec.step_deg,
        grid.spec.ext_step_m,
        grid.n_theta1(),
        grid.theta1.values[0],
        grid.theta1.values[grid.n_theta1() - 1]
    );
    for a in &grid.outer {
        s += &format!(
            " {}:{}[{},{}]",
            a.var.field_name(),
            a.values.len(),
            a.values[0],
            a.values[a.values.len() - 1]
        );
    }
    s
}
