//! Heat maps over two grid axes, binned past a cap on their cells.

use serde::{Deserialize, Serialize};

use crate::physics::PoseVar;

/// Most heat-map cells along theta1 (x) and along theta3 or ext (y): a finer grid puts
/// `factor` consecutive grid values in one cell, so the maps' memory does not grow with the grid.
pub const MAP_MAX_X: usize = 512;
/// Most map cells along y.
pub const MAP_MAX_Y: usize = 256;

/// How a grid axis of `n` values maps onto map cells: `factor` consecutive values per cell
/// (the last cell may hold fewer), `factor` the least that keeps the cells within `max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Binning {
    /// Values on the grid axis.
    pub n: usize,
    /// Consecutive grid values per cell.
    pub factor: usize,
    /// Cells along the axis.
    pub cells: usize,
}

impl Binning {
    /// The binning of `n` values into at most `max` cells.
    pub fn new(n: usize, max: usize) -> Binning {
        let factor = n.div_ceil(max.max(1)).max(1);
        Binning {
            n,
            factor,
            cells: n.div_ceil(factor),
        }
    }

    /// The cell of grid value `i`.
    #[inline(always)]
    pub fn cell(&self, i: usize) -> usize {
        i / self.factor
    }

    /// Grid indices of cell `c`.
    pub fn range(&self, c: usize) -> std::ops::Range<usize> {
        c * self.factor..((c + 1) * self.factor).min(self.n)
    }
}

/// A 2-D map over two grid axes (row-major, `x` fastest); `None` where no pose counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Map2 {
    /// The quantity and its unit (`margin (m)`).
    pub quantity: String,
    /// The pose variable along x.
    pub x_var: PoseVar,
    /// The pose variable along y.
    pub y_var: PoseVar,
    /// Cells along x and y.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// How the x axis's grid values fall into cells.
    pub x_bins: Binning,
    /// How the y axis's grid values fall into cells.
    pub y_bins: Binning,
    /// What the other variables are: a reduction ("min over ...") or a slice ("at ...");
    /// where a cell holds several grid values, the margin maps keep the least and the R_x map
    /// the largest of them.
    pub over: String,
    /// The cells, `cells[ix + nx * iy]`; `None` where no pose counts.
    pub cells: Vec<Option<f64>>,
}

/// A 2-D count map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountMap2 {
    /// The pose variable along x.
    pub x_var: PoseVar,
    /// The pose variable along y.
    pub y_var: PoseVar,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// How the x axis's grid values fall into cells.
    pub x_bins: Binning,
    /// How the y axis's grid values fall into cells.
    pub y_bins: Binning,
    /// Rollover poses per cell, `[ix + nx * iy]`.
    pub rollover: Vec<u64>,
    /// Evaluated poses per cell.
    pub evaluated: Vec<u64>,
}

/// Where the slices of the heat maps are taken: outer axis index fixed for each outer axis
/// (theta3 free in the theta1 x theta3 slice).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SliceSpec {
    /// Each outer variable and the index of its fixed value.
    pub fixed: Vec<(PoseVar, u32)>,
}
