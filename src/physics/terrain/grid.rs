//! A height grid: elevations at the nodes of a regular square lattice in the world frame,
//! bilinear between nodes (MODEL.md section 8).
//!
//! Node `(row, col)` lies at `origin_m + (col * cell_m, row * cell_m)`: row 0 is the southern
//! edge (smallest y), column 0 the western edge (smallest x). The grid is defined on the
//! rectangle spanned by its nodes, [`HeightGrid::extent`]; file formats that store rows north
//! first (ESRI ASCII grids, images) are flipped when they are read, in `scenario`.

use glam::DVec2;

use super::Surface;

/// Why a height grid could not be built. Each says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// Fewer than 2 rows or columns of nodes.
    #[error("a height grid needs at least 2 rows and 2 columns of nodes (got {rows} x {cols})")]
    TooSmall {
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// A cell size that is not positive and finite.
    #[error("the cell size must be a positive finite number of metres (got {cell_m})")]
    BadCell {
        /// The cell size given, m.
        cell_m: f64,
    },
    /// An origin that is not finite.
    #[error("the origin must be finite (got [{x}, {y}])")]
    BadOrigin {
        /// The origin's x, m.
        x: f64,
        /// The origin's y, m.
        y: f64,
    },
    /// The heights do not fill rows x columns.
    #[error("{rows} rows x {cols} columns need {} heights (got {got})", rows * cols)]
    WrongLength {
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
        /// Heights given.
        got: usize,
    },
    /// A node height that is NaN or infinite.
    #[error("the height at row {row}, column {col} (from 0, row 0 the southern one) is {value}: every node needs a finite height (fill no-data cells before loading)")]
    NotFinite {
        /// The node's row, from 0 (row 0 the southern one).
        row: usize,
        /// The node's column, from 0 (column 0 the western one).
        col: usize,
        /// The height found.
        value: f64,
    },
}

/// Elevations (m) on a square lattice of nodes; bilinear between them.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    rows: usize,
    cols: usize,
    cell_m: f64,
    origin_m: DVec2,
    /// Row-major, row 0 first (south).
    heights_m: Vec<f64>,
}

impl HeightGrid {
    /// A grid of `rows x cols` nodes, `cell_m` apart, node `(0, 0)` at `origin_m`, heights
    /// row-major from the southern row. Every height must be finite.
    pub fn new(
        rows: usize,
        cols: usize,
        cell_m: f64,
        origin_m: DVec2,
        heights_m: Vec<f64>,
    ) -> Result<Self, GridError> {
        if rows < 2 || cols < 2 {
            return Err(GridError::TooSmall { rows, cols });
        }
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(GridError::BadCell { cell_m });
        }
        if !origin_m.is_finite() {
            return Err(GridError::BadOrigin {
                x: origin_m.x,
                y: origin_m.y,
            });
        }
        if rows.checked_mul(cols) != Some(heights_m.len()) {
            return Err(GridError::WrongLength {
                rows,
                cols,
                got: heights_m.len(),
            });
        }
        if let Some(i) = heights_m.iter().position(|h| !h.is_finite()) {
            return Err(GridError::NotFinite {
                row: i / cols,
                col: i % cols,
                value: heights_m[i],
            });
        }
        Ok(Self {
            rows,
            cols,
            cell_m,
            origin_m,
            heights_m,
        })
    }

    /// Rows of nodes (at least 2), south to north.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns of nodes (at least 2), west to east.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Node spacing, m (the same along x and y).
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// World position of node `(0, 0)`, the south-west corner.
    pub fn origin_m(&self) -> DVec2 {
        self.origin_m
    }

    #[cfg(test)]
    /// The height of node `(row, col)`, if it exists.
    pub(crate) fn node_m(&self, row: usize, col: usize) -> Option<f64> {
        (row < self.rows && col < self.cols).then(|| self.heights_m[row * self.cols + col])
    }

    /// World position of the north-east node.
    pub(crate) fn far_corner_m(&self) -> DVec2 {
        self.origin_m
            + DVec2::new(
                (self.cols - 1) as f64 * self.cell_m,
                (self.rows - 1) as f64 * self.cell_m,
            )
    }

    /// The cell holding `at` and the position inside it, `(row, col, u, v)` with `u, v` in
    /// `[0, 1]`. A point outside the extent is taken at the nearest edge point.
    fn locate(&self, at: DVec2) -> (usize, usize, f64, f64) {
        let axis = |x: f64, n: usize| -> (usize, f64) {
            let last = (n - 1) as f64;
            // Not-a-number becomes 0 here, never an index out of range.
            let s = if x.is_nan() { 0.0 } else { x.clamp(0.0, last) };
            let i = (s.floor() as usize).min(n - 2);
            (i, s - i as f64)
        };
        let p = (at - self.origin_m) / self.cell_m;
        let (col, u) = axis(p.x, self.cols);
        let (row, v) = axis(p.y, self.rows);
        (row, col, u, v)
    }

    fn corners(&self, row: usize, col: usize) -> [f64; 4] {
        let i = row * self.cols + col;
        let h = &self.heights_m;
        [h[i], h[i + 1], h[i + self.cols], h[i + self.cols + 1]]
    }
}

impl Surface for HeightGrid {
    /// Bilinear between the four nodes around `at`; outside the extent, the height at the
    /// nearest edge point (callers stay inside: the scenario refuses routes that leave it).
    fn elevation_m(&self, at_in_world: DVec2) -> f64 {
        let (row, col, u, v) = self.locate(at_in_world);
        let [h00, h10, h01, h11] = self.corners(row, col);
        let south = h00 + u * (h10 - h00);
        let north = h01 + u * (h11 - h01);
        south + v * (north - south)
    }

    /// The bilinear patch's exact gradient (on a cell edge, that of the cell to the south-west
    /// of it; outside the extent, that of the nearest edge cell).
    fn gradient(&self, at_in_world: DVec2) -> DVec2 {
        let (row, col, u, v) = self.locate(at_in_world);
        let [h00, h10, h01, h11] = self.corners(row, col);
        let dx = (1.0 - v) * (h10 - h00) + v * (h11 - h01);
        let dy = (1.0 - u) * (h01 - h00) + u * (h11 - h10);
        DVec2::new(dx, dy) / self.cell_m
    }

    fn extent(&self) -> Option<(DVec2, DVec2)> {
        Some((self.origin_m, self.far_corner_m()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid sampled from `f` at its nodes.
    fn sampled(
        rows: usize,
        cols: usize,
        cell: f64,
        o: DVec2,
        f: impl Fn(DVec2) -> f64,
    ) -> HeightGrid {
        let mut h = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                h.push(f(o + DVec2::new(c as f64, r as f64) * cell));
            }
        }
        HeightGrid::new(rows, cols, cell, o, h).unwrap()
    }

    #[test]
    fn bilinear_is_exact_on_planes_and_on_the_xy_saddle() {
        let o = DVec2::new(-3.0, 7.5);
        // Bilinear interpolation reproduces a + b x + c y + d x y exactly.
        let f = |p: DVec2| 1.25 + 0.05 * p.x - 0.12 * p.y + 0.003 * p.x * p.y;
        let g = sampled(9, 13, 0.75, o, f);
        for k in 0..200 {
            let t = k as f64;
            let p = o + DVec2::new((t * 0.37) % 9.0, (t * 0.61) % 6.0);
            let want = f(p);
            let got = g.elevation_m(p);
            assert!((got - want).abs() < 1e-12, "at {p}: {got} vs {want}");
        }
        // On a plane the gradient is exact too.
        let plane = |p: DVec2| 2.0 + 0.05 * p.x - 0.12 * p.y;
        let g = sampled(5, 6, 2.0, o, plane);
        let d = g.gradient(o + DVec2::new(3.3, 4.1));
        assert!((d - DVec2::new(0.05, -0.12)).length() < 1e-12, "{d}");
    }

    #[test]
    fn nodes_are_returned_as_given_and_rows_run_north() {
        let g = HeightGrid::new(
            2,
            3,
            1.0,
            DVec2::ZERO,
            vec![0.0, 1.0, 2.0, 10.0, 11.0, 12.0],
        )
        .unwrap();
        assert_eq!(g.elevation_m(DVec2::new(2.0, 0.0)), 2.0);
        assert_eq!(g.elevation_m(DVec2::new(0.0, 1.0)), 10.0);
        assert_eq!(g.elevation_m(DVec2::new(0.5, 0.5)), 5.5);
        assert_eq!(g.extent(), Some((DVec2::ZERO, DVec2::new(2.0, 1.0))));
        assert_eq!(g.node_m(1, 2), Some(12.0));
        assert_eq!(g.node_m(2, 0), None);
        // Outside: the nearest edge point, never NaN or a panic.
        assert_eq!(g.elevation_m(DVec2::new(-5.0, 9.0)), 10.0);
        assert_eq!(g.elevation_m(DVec2::new(f64::NAN, 0.0)), 0.0);
    }

    #[test]
    fn bad_grids_are_refused_with_the_place() {
        let o = DVec2::ZERO;
        assert_eq!(
            HeightGrid::new(1, 5, 1.0, o, vec![0.0; 5]),
            Err(GridError::TooSmall { rows: 1, cols: 5 })
        );
        assert!(matches!(
            HeightGrid::new(2, 2, 0.0, o, vec![0.0; 4]),
            Err(GridError::BadCell { .. })
        ));
        assert!(matches!(
            HeightGrid::new(2, 2, -1.0, o, vec![0.0; 4]),
            Err(GridError::BadCell { .. })
        ));
        assert_eq!(
            HeightGrid::new(2, 3, 1.0, o, vec![0.0; 5]),
            Err(GridError::WrongLength {
                rows: 2,
                cols: 3,
                got: 5
            })
        );
        let mut h = vec![0.0; 6];
        h[4] = f64::NAN;
        let e = HeightGrid::new(2, 3, 1.0, o, h).unwrap_err();
        assert!(
            matches!(e, GridError::NotFinite { row: 1, col: 1, .. }),
            "{e:?}"
        );
    }
}
