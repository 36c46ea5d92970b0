//! The rut field and the multi-pass rule (MODEL.md section 8): the soil's memory of the deepest
//! sinkage made so far, `z_prev`, and what a wheel pays to sink deeper than that.
//!
//! [`RutField`] holds `z_prev` on square cells (about 2 cm, an argument) laid on the world
//! from its origin: cell `(i, j)` covers `[i c, (i+1) c) x [j c, (j+1) c)`. Cells live in
//! tiles of [`TILE_CELLS`] x [`TILE_CELLS`], kept in a hash map by tile index and allocated on
//! the first write, so a route's swept band costs only the tiles it crosses; an unwritten cell
//! reads 0 (virgin soil).
//!
//! A tire touches the field through its [`Footprint`], the contact patch as an oriented
//! rectangle (centre, heading, contact length along the heading, contact width across). A cell
//! belongs to a footprint when its centre lies inside the rectangle; a footprint too small to
//! hold any cell centre is the one cell under its centre. A rear dual pair is one footprint of
//! the pair's contact width, as the tire model sees it (MODEL.md section 7: one tire of twice the
//! width); the gap between the two tires is not modelled.
//!
//! [`multi_pass`] is Bekker's simple multi-pass rule, without rebound: a wheel whose virgin
//! sinkage `z0` exceeds the mean `z_prev` over its footprint compacts the soil from `z_prev` to
//! `z0` and pays that work, `R_c = b (kc/d + kphi) (z0^(n+1) - z_prev^(n+1)) / (n+1)`; one that
//! does not rides in the rut (`R_c = 0`, sinkage `z_prev`). Flexing (and bulldozing) are
//! unchanged. After the pass `z_prev = max(z_prev, z0)` over the footprint ([`RutField::stamp`]).
//!
//! A wheel must not read its own rut: its footprint one step later overlaps the one it just
//! left. [`WheelTrack`] holds a wheel's stamps back until the wheel has rolled clear of them;
//! other wheels (the rear duals behind the front tires) and later passes see them.

use std::collections::{HashMap, VecDeque};
use std::hash::{BuildHasherDefault, Hasher};

use glam::DVec2;
use serde::Serialize;

use crate::physics::model::Soil;
use crate::physics::num::Sig;
use crate::physics::terra::{kc_divisor, TireState};

/// Cells along each side of a tile. 32 x 32 cells of f64 is 8 KiB, 0.64 m square at 2 cm: a
/// 0.2-0.5 m wide wheel band touches one or two tile rows, so little memory goes to cells
/// no wheel crosses (docs/route.md has the count for a 1 km route).
pub const TILE_CELLS: usize = 32;

const TILE_LEN: usize = TILE_CELLS * TILE_CELLS;

/// Finest cell a rut field accepts (m).
pub(crate) const MIN_CELL_M: f64 = 1e-3;

/// Largest contact length or width a footprint accepts (m).
pub(crate) const MAX_FOOTPRINT_M: f64 = 10.0;

/// Farthest from the world origin a footprint's centre may lie (m), so cell indices stay exact.
pub(crate) const MAX_COORDINATE_M: f64 = 1e7;

/// Errors of the rut field and the multi-pass rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RutError {
    /// A rut grid cell size that is too small or not finite.
    #[error("rut grid cell size {} m: give a finite cell size of at least {} m (about 0.02 m is the intended size)", Sig(*cell_m), Sig(MIN_CELL_M))]
    BadCellSize {
        /// The cell size given, m.
        cell_m: f64,
    },
    /// A footprint size outside its range.
    #[error("tire footprint {quantity} {} m: give a finite value from 0 to {} m", Sig(*value_m), Sig(MAX_FOOTPRINT_M))]
    BadFootprintSize {
        /// Which size (`width`, `length`).
        quantity: &'static str,
        /// The value given, m.
        value_m: f64,
    },
    /// A footprint centre or heading that is not finite (or too far out).
    #[error("tire footprint at ({}, {}) m, heading {} rad: give a finite centre within {} m of the world origin and a finite heading", Sig(centre_in_world.x), Sig(centre_in_world.y), Sig(*heading_rad), Sig(MAX_COORDINATE_M))]
    BadFootprintPlace {
        /// The footprint's centre, world x and y, m.
        centre_in_world: DVec2,
        /// The heading, rad.
        heading_rad: f64,
    },
    /// A depth below 0 or not finite.
    #[error("{quantity} {} m: a depth must be finite and 0 or more", Sig(*value_m))]
    BadDepth {
        /// Which depth (`sinkage`, `rut depth`).
        quantity: &'static str,
        /// The value given, m.
        value_m: f64,
    },
    /// A patch of zero width or kc divisor for a wheel that sinks.
    #[error("multi-pass compaction: contact width {} m and kc divisor {} m must be above 0 for a wheel that sinks", Sig(*width_m), Sig(*divisor_m))]
    BadPatch {
        /// Contact width, m.
        width_m: f64,
        /// Bekker's kc divisor (the smaller patch dimension), m.
        divisor_m: f64,
    },
    /// The multi-pass compaction resistance came out NaN or infinite.
    #[error("multi-pass compaction resistance is not a finite number (z0 {} m, z_prev {} m)", Sig(*virgin_sinkage_m), Sig(*rut_depth_m))]
    NotFinite {
        /// The virgin-soil sinkage z0 at this load, m.
        virgin_sinkage_m: f64,
        /// The rut depth z_prev left by earlier passes, m.
        rut_depth_m: f64,
    },
    /// The field holds its limit of tiles and a stamp needed another.
    #[error("the rut field would need more than {limit} tiles of {} m square ({} MiB; the wheels crossed that much new ground): drive a shorter route, or raise the limit with --max-rut-tiles", Sig(*tile_m), Sig(*limit as f64 * TILE_BYTES as f64 / 1048576.0))]
    TooManyTiles {
        /// The limit, tiles.
        limit: usize,
        /// A tile's side, m.
        tile_m: f64,
    },
}

/// Bytes of one tile's cells.
pub const TILE_BYTES: usize = TILE_LEN * std::mem::size_of::<f64>();

/// The most tiles a [`RutField::new`] field allocates: 65 536 tiles of 8 KiB, 512 MiB (at
/// 2 cm cells about 16 km of route: a 1 km route of two wheel tracks takes about 4 000).
/// [`RutField::with_max_tiles`] sets another limit.
pub const DEFAULT_MAX_TILES: usize = 65_536;

/// A tire's contact patch on the ground, as an oriented rectangle in world XY.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    centre_in_world: DVec2,
    heading_rad: f64,
    /// Unit vector along the heading.
    along: DVec2,
    half_length_m: f64,
    half_width_m: f64,
}

impl Footprint {
    /// A patch centred at `centre_in_world` (the wheel's ground point), `length_m` along the
    /// heading and `width_m` across it.
    pub fn new(
        centre_in_world: DVec2,
        heading_rad: f64,
        length_m: f64,
        width_m: f64,
    ) -> Result<Footprint, RutError> {
        for (quantity, value_m) in [("contact length", length_m), ("contact width", width_m)] {
            if !(0.0..=MAX_FOOTPRINT_M).contains(&value_m) {
                return Err(RutError::BadFootprintSize { quantity, value_m });
            }
        }
        let placed = centre_in_world.is_finite()
            && centre_in_world.abs().max_element() <= MAX_COORDINATE_M
            && heading_rad.is_finite();
        if !placed {
            return Err(RutError::BadFootprintPlace {
                centre_in_world,
                heading_rad,
            });
        }
        Ok(Footprint {
            centre_in_world,
            heading_rad,
            along: DVec2::from_angle(heading_rad),
            half_length_m: 0.5 * length_m,
            half_width_m: 0.5 * width_m,
        })
    }

    /// A tire's patch from its solved state: contact length along the heading, contact width
    /// (for a dual pair, the pair's) across.
    pub fn of_tire(
        centre_in_world: DVec2,
        heading_rad: f64,
        state: &TireState,
    ) -> Result<Footprint, RutError> {
        Footprint::new(
            centre_in_world,
            heading_rad,
            state.contact_length_m,
            state.contact_width_m,
        )
    }

    pub(crate) fn centre_in_world(&self) -> DVec2 {
        self.centre_in_world
    }

    /// The heading the footprint's length points along, rad (world frame, from +x towards +y).
    pub fn heading_rad(&self) -> f64 {
        self.heading_rad
    }

    /// Footprint length along the heading, m.
    pub fn length_m(&self) -> f64 {
        2.0 * self.half_length_m
    }

    pub(crate) fn width_m(&self) -> f64 {
        2.0 * self.half_width_m
    }

    /// Whether a world point lies inside the rectangle (edges included).
    pub fn contains(&self, point_in_world: DVec2) -> bool {
        let d = point_in_world - self.centre_in_world;
        d.dot(self.along).abs() <= self.half_length_m
            && d.perp_dot(self.along).abs() <= self.half_width_m
    }

    /// Whether the two rectangles share a point (separating-axis test; touching counts).
    pub fn overlaps(&self, other: &Footprint) -> bool {
        let gap = other.centre_in_world - self.centre_in_world;
        let axes = [
            self.along,
            self.along.perp(),
            other.along,
            other.along.perp(),
        ];
        axes.iter()
            .all(|&n| gap.dot(n).abs() <= self.half_extent_on(n) + other.half_extent_on(n))
    }

    /// Half the rectangle's extent projected on the unit vector `n`.
    fn half_extent_on(&self, n: DVec2) -> f64 {
        self.half_length_m * self.along.dot(n).abs()
            + self.half_width_m * self.along.perp().dot(n).abs()
    }

    /// Range of `dx` (offset from the centre along world x) where the row at offset `dy` is
    /// inside the rectangle, or `None`.
    fn row_span(&self, dy: f64) -> Option<(f64, f64)> {
        let (ux, uy) = (self.along.x, self.along.y);
        // along = dx ux + dy uy in [-a, a]; across = -dx uy + dy ux in [-b, b].
        let (lo1, hi1) = slab(ux, dy * uy, self.half_length_m)?;
        let (lo2, hi2) = slab(-uy, dy * ux, self.half_width_m)?;
        let (lo, hi) = (lo1.max(lo2), hi1.min(hi2));
        (lo <= hi).then_some((lo, hi))
    }
}

/// The `x` with `|k x + c| <= h`, as an interval (unbounded when `k = 0` and `|c| <= h`).
fn slab(k: f64, c: f64, h: f64) -> Option<(f64, f64)> {
    if k == 0.0 {
        return (c.abs() <= h).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (a, b) = ((-h - c) / k, (h - c) / k);
    Some((a.min(b), a.max(b)))
}

/// A run of cells in one tile row: tile index, row within the tile, first and last column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    tile: (i64, i64),
    row: usize,
    first: usize,
    last: usize,
}

/// The deepest sinkage so far on a sparse grid of square cells.
#[derive(Debug, Clone)]
pub struct RutField {
    cell_m: f64,
    /// Tile index to its place in `cells`.
    tiles: Tiles,
    /// The allocated tiles, in the order they were first written.
    cells: Vec<Box<Tile>>,
    /// The most tiles allocated.
    max_tiles: usize,
    /// A stamp needed a tile beyond `max_tiles` (its cells were not raised): see
    /// [`RutField::check_full`].
    overflowed: bool,
}

/// Two fields are equal when they hold the same depths: the same tiles with the same cells,
/// whatever order the tiles were allocated in.
impl PartialEq for RutField {
    fn eq(&self, other: &RutField) -> bool {
        self.cell_m == other.cell_m
            && self.tiles.len() == other.tiles.len()
            && self.tiles.iter().all(|(key, &at)| {
                other
                    .tiles
                    .get(key)
                    .is_some_and(|&o| self.cells[at] == other.cells[o])
            })
    }
}

type Tile = [f64; TILE_LEN];

type Tiles = HashMap<(i64, i64), usize, BuildHasherDefault<TileHasher>>;

/// A multiply-rotate hash for tile indices (the FxHash recipe): the keys are small integers
/// chosen by the route, not by an adversary, and the default SipHash was a large share of a
/// route step.
#[derive(Debug, Clone, Copy, Default)]
struct TileHasher(u64);

impl TileHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for TileHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.add(u64::from(b));
        }
    }

    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }
}

impl RutField {
    /// An empty (virgin) field with square cells of `cell_m`.
    pub fn new(cell_m: f64) -> Result<RutField, RutError> {
        if !(cell_m.is_finite() && cell_m >= MIN_CELL_M) {
            return Err(RutError::BadCellSize { cell_m });
        }
        Ok(RutField {
            cell_m,
            tiles: Tiles::default(),
            cells: Vec::new(),
            max_tiles: DEFAULT_MAX_TILES,
            overflowed: false,
        })
    }

    /// The field with at most `max_tiles` tiles (memory `max_tiles` x [`TILE_BYTES`]).
    pub fn with_max_tiles(mut self, max_tiles: usize) -> RutField {
        self.max_tiles = max_tiles;
        self
    }

    /// The most tiles this field allocates.
    pub fn max_tiles(&self) -> usize {
        self.max_tiles
    }

    /// Refuses a field that needed more tiles than its limit ([`RutError::TooManyTiles`]):
    /// the stamps that needed them were dropped, so a drive must stop at that step.
    pub fn check_full(&self) -> Result<(), RutError> {
        if self.overflowed {
            return Err(RutError::TooManyTiles {
                limit: self.max_tiles,
                tile_m: self.cell_m * TILE_CELLS as f64,
            });
        }
        Ok(())
    }

    /// Cell size of the rut grid, m.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Tiles allocated so far.
    pub fn tile_count(&self) -> usize {
        self.tiles.len()
    }

    /// Bytes held by the allocated tiles' cells.
    pub fn allocated_bytes(&self) -> usize {
        self.tiles.len() * std::mem::size_of::<[f64; TILE_LEN]>()
    }

    /// `z_prev` of the cell containing a world point (0 where nothing was written).
    pub fn depth_at_m(&self, point_in_world: DVec2) -> f64 {
        let (i, j) = (self.index(point_in_world.x), self.index(point_in_world.y));
        let (tile, row, col) = split(i, j);
        self.tiles
            .get(&tile)
            .map_or(0.0, |&t| self.cells[t][row * TILE_CELLS + col])
    }

    /// Mean `z_prev` over the cells of a footprint (unwritten cells count as 0).
    pub fn mean_depth_m(&self, footprint: &Footprint) -> f64 {
        let (mut sum, mut count) = (0.0, 0usize);
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        // Successive runs mostly fall in the tile before.
        let mut cached: Option<((i64, i64), Option<&Tile>)> = None;
        self.for_each_run(footprint, |run| {
            let cells = run.last - run.first + 1;
            count += cells;
            let tile = match cached {
                Some((key, tile)) if key == run.tile => tile,
                _ => {
                    let tile = self.tiles.get(&run.tile).map(|&t| &*self.cells[t]);
                    cached = Some((run.tile, tile));
                    tile
                }
            };
            match tile {
                Some(tile) => {
                    let at = run.row * TILE_CELLS;
                    // In registers over the run (the same additions in the same order).
                    // Cells hold finite depths >= 0 (`stamp` and `hold` check them), so these
                    // comparisons are `f64::min` and `max` without their NaN handling.
                    let (mut s, mut lo, mut hi) = (sum, min, max);
                    for &z in &tile[at + run.first..=at + run.last] {
                        s += z;
                        if z < lo {
                            lo = z;
                        }
                        if z > hi {
                            hi = z;
                        }
                    }
                    (sum, min, max) = (s, lo, hi);
                }
                None => {
                    min = min.min(0.0);
                    max = max.max(0.0);
                }
            }
        });
        // The mean of equal depths must be that depth, so that a wheel in a rut of its own
        // sinkage rides in it; summing can round it an ulp below. A mean lies between the
        // smallest and the largest value, so bounding it only undoes rounding.
        (sum / count as f64).clamp(min, max)
    }

    /// `z_prev = max(z_prev, z0_m)` over a footprint's cells.
    pub fn stamp(&mut self, footprint: &Footprint, z0_m: f64) -> Result<(), RutError> {
        if !(z0_m.is_finite() && z0_m >= 0.0) {
            return Err(RutError::BadDepth {
                quantity: "stamped sinkage",
                value_m: z0_m,
            });
        }
        self.raise(footprint, z0_m);
        self.check_full()
    }

    /// `stamp` for a depth known to be finite and non-negative.
    fn raise(&mut self, footprint: &Footprint, z0_m: f64) {
        if z0_m == 0.0 {
            return;
        }
        let (tiles, cells) = (&mut self.tiles, &mut self.cells);
        let (max_tiles, overflowed) = (self.max_tiles, &mut self.overflowed);
        // Successive runs mostly fall in the tile before: look it up once.
        let mut cached: Option<((i64, i64), usize)> = None;
        Self::runs(self.cell_m, footprint, |run| {
            let place = match cached {
                Some((key, place)) if key == run.tile => place,
                _ => {
                    let place = match tiles.get(&run.tile) {
                        Some(&p) => p,
                        None if cells.len() >= max_tiles => {
                            *overflowed = true;
                            return;
                        }
                        None => {
                            cells.push(Box::new([0.0; TILE_LEN]));
                            tiles.insert(run.tile, cells.len() - 1);
                            cells.len() - 1
                        }
                    };
                    cached = Some((run.tile, place));
                    place
                }
            };
            let tile = &mut cells[place];
            let at = run.row * TILE_CELLS;
            for z in &mut tile[at + run.first..=at + run.last] {
                *z = z.max(z0_m);
            }
        });
    }

    fn index(&self, coordinate_m: f64) -> i64 {
        floor_i64(coordinate_m / self.cell_m)
    }

    fn for_each_run(&self, footprint: &Footprint, f: impl FnMut(Run)) {
        Self::runs(self.cell_m, footprint, f)
    }

    /// The footprint's cells as runs within tile rows, row by row.
    fn runs(cell_m: f64, fp: &Footprint, mut f: impl FnMut(Run)) {
        let c = fp.centre_in_world;
        let half_y = fp.half_length_m * fp.along.y.abs() + fp.half_width_m * fp.along.x.abs();
        // Cell k's centre is at (k + 0.5) cell_m.
        let first_row = ceil_i64((c.y - half_y) / cell_m - 0.5);
        let last_row = floor_i64((c.y + half_y) / cell_m - 0.5);
        let mut any = false;
        for j in first_row..=last_row {
            let dy = (j as f64 + 0.5) * cell_m - c.y;
            let Some((lo, hi)) = fp.row_span(dy) else {
                continue;
            };
            let first_col = ceil_i64((c.x + lo) / cell_m - 0.5);
            let last_col = floor_i64((c.x + hi) / cell_m - 0.5);
            let mut i = first_col;
            while i <= last_col {
                let (tile, row, col) = split(i, j);
                let last = (TILE_CELLS - 1).min(col + (last_col - i) as usize);
                f(Run {
                    tile,
                    row,
                    first: col,
                    last,
                });
                any = true;
                i += (last - col + 1) as i64;
            }
        }
        if !any {
            let i = floor_i64(c.x / cell_m);
            let j = floor_i64(c.y / cell_m);
            let (tile, row, col) = split(i, j);
            f(Run {
                tile,
                row,
                first: col,
                last: col,
            });
        }
    }
}

/// `x.floor() as i64`, without the libm call that `floor` is on x86-64's baseline (no
/// rounding instruction): the same value for every `f64` (a test).
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// `x.ceil() as i64`, as [`floor_i64`].
#[inline]
fn ceil_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) < x {
        t.saturating_add(1)
    } else {
        t
    }
}

/// Tile index, row and column within the tile of cell `(i, j)`.
fn split(i: i64, j: i64) -> ((i64, i64), usize, usize) {
    let n = TILE_CELLS as i64;
    (
        (i.div_euclid(n), j.div_euclid(n)),
        j.rem_euclid(n) as usize,
        i.rem_euclid(n) as usize,
    )
}

/// One wheel's stamps, held back until the wheel has rolled clear of them, so that a wheel
/// reads the ruts of other wheels and earlier passes but never the one it is making. Per step:
/// [`WheelTrack::release`] with the new footprint, read [`RutField::mean_depth_m`] over it,
/// solve, [`WheelTrack::hold`] the footprint with its virgin sinkage; at the end of a pass,
/// [`WheelTrack::flush`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WheelTrack {
    held: VecDeque<(Footprint, f64)>,
}

impl WheelTrack {
    /// A track with no passes yet.
    pub fn new() -> WheelTrack {
        WheelTrack::default()
    }

    /// Stamps, oldest first, every held footprint that `current` no longer overlaps, stopping
    /// at the first that it still does.
    pub fn release(&mut self, field: &mut RutField, current: &Footprint) {
        while let Some((footprint, z0_m)) = self.held.front() {
            if footprint.overlaps(current) {
                break;
            }
            // Held depths were checked by `hold`.
            field.raise(footprint, *z0_m);
            self.held.pop_front();
        }
    }

    /// Keeps a footprint and its virgin sinkage for stamping once the wheel has left it.
    pub fn hold(&mut self, footprint: Footprint, z0_m: f64) -> Result<(), RutError> {
        if !(z0_m.is_finite() && z0_m >= 0.0) {
            return Err(RutError::BadDepth {
                quantity: "stamped sinkage",
                value_m: z0_m,
            });
        }
        // Standing still: the same footprint again is held once, with the deeper sinkage.
        match self.held.back_mut() {
            Some((last, z)) if *last == footprint => *z = z.max(z0_m),
            _ => self.held.push_back((footprint, z0_m)),
        }
        Ok(())
    }

    /// Stamps everything still held (the end of a pass).
    pub fn flush(&mut self, field: &mut RutField) {
        for (footprint, z0_m) in self.held.drain(..) {
            field.raise(&footprint, z0_m);
        }
    }

    /// Footprints held, not yet stamped.
    pub(crate) fn held_count(&self) -> usize {
        self.held.len()
    }
}

/// A wheel's pass over ground that may carry a rut.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RutPass {
    /// The sinkage the wheel would make in virgin soil, `z0` (MODEL.md section 4 or eq. 8).
    pub virgin_sinkage_m: f64,
    /// Mean deepest sinkage so far over the footprint, before this pass, `z_prev`.
    pub rut_depth_m: f64,
    /// The sinkage to report: `z0`, or `z_prev` where the wheel rides in the rut.
    pub sinkage_m: f64,
    /// Compaction resistance of this pass (N): the work from `z_prev` to `z0`, or 0 in the rut.
    pub compaction_resistance_n: f64,
    /// `z0 <= z_prev`: the wheel rides in the rut and compacts nothing.
    pub in_rut: bool,
}

impl RutPass {
    /// The pass's rolling resistance `R_x` (N): its compaction, plus the tire's flexing and
    /// bulldozing resistance, which the rut does not change.
    pub fn rolling_resistance_n(&self, state: &TireState) -> f64 {
        self.compaction_resistance_n + state.flexing_resistance_n + state.bulldozing_resistance_n
    }
}

/// Bekker's simple multi-pass rule (no rebound) for a patch of contact width `width_m` and kc
/// divisor `divisor_m` ([`kc_divisor`]): the compaction work from `rut_depth_m` (`z_prev`) to
/// `virgin_sinkage_m` (`z0`), `b (kc/d + kphi) (z0^(n+1) - z_prev^(n+1)) / (n+1)`, or nothing
/// where `z0 <= z_prev`. With `z_prev = 0` it is eq. 12.
pub fn multi_pass(
    soil: &Soil,
    width_m: f64,
    divisor_m: f64,
    virgin_sinkage_m: f64,
    rut_depth_m: f64,
) -> Result<RutPass, RutError> {
    for (quantity, value_m) in [
        ("virgin sinkage", virgin_sinkage_m),
        ("rut depth", rut_depth_m),
    ] {
        if !(value_m.is_finite() && value_m >= 0.0) {
            return Err(RutError::BadDepth { quantity, value_m });
        }
    }
    if virgin_sinkage_m <= rut_depth_m {
        return Ok(RutPass {
            virgin_sinkage_m,
            rut_depth_m,
            sinkage_m: rut_depth_m,
            compaction_resistance_n: 0.0,
            in_rut: true,
        });
    }
    if !(width_m > 0.0 && divisor_m > 0.0) {
        return Err(RutError::BadPatch { width_m, divisor_m });
    }
    let n1 = soil.n + 1.0;
    let work =
        width_m * soil.modulus(divisor_m) * (virgin_sinkage_m.powf(n1) - rut_depth_m.powf(n1)) / n1;
    if !work.is_finite() {
        return Err(RutError::NotFinite {
            virgin_sinkage_m,
            rut_depth_m,
        });
    }
    Ok(RutPass {
        virgin_sinkage_m,
        rut_depth_m,
        sinkage_m: virgin_sinkage_m,
        compaction_resistance_n: work,
        in_rut: false,
    })
}

/// [`multi_pass`] for a solved tire: its contact width, kc divisor and virgin sinkage.
pub fn pass_over_rut(
    state: &TireState,
    soil: &Soil,
    rut_depth_m: f64,
) -> Result<RutPass, RutError> {
    multi_pass(
        soil,
        state.contact_width_m,
        kc_divisor(state.contact_width_m, state.contact_length_m),
        state.sinkage_m,
        rut_depth_m,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::reference::medium_mineral_soil;

    #[test]
    fn multi_pass_from_virgin_soil_is_eq12() {
        let soil = medium_mineral_soil();
        let (b, d, z0) = (0.2, 0.2, 0.08);
        let pass = multi_pass(&soil, b, d, z0, 0.0).unwrap();
        let eq12 = crate::physics::terra::resistance::compaction_n(&soil, b, d, z0);
        assert!((pass.compaction_resistance_n - eq12).abs() <= 1e-12 * eq12);
        assert!(!pass.in_rut);
        assert_eq!(pass.sinkage_m, z0);
    }

    #[test]
    fn multi_pass_is_the_work_between_the_depths() {
        // For n = 1 the work is b (kc/d + kphi) (z0^2 - zp^2) / 2, by hand.
        let mut soil = medium_mineral_soil();
        soil.n = 1.0;
        let (b, d, z0, zp) = (0.1, 0.25, 0.05, 0.03);
        let want = b * (soil.kc / d + soil.kphi) * (z0 * z0 - zp * zp) / 2.0;
        let got = multi_pass(&soil, b, d, z0, zp).unwrap();
        assert!((got.compaction_resistance_n - want).abs() <= 1e-12 * want);
    }

    #[test]
    fn a_wheel_in_a_deeper_rut_rides_in_it() {
        let soil = medium_mineral_soil();
        let pass = multi_pass(&soil, 0.2, 0.2, 0.05, 0.07).unwrap();
        assert!(pass.in_rut);
        assert_eq!(pass.compaction_resistance_n, 0.0);
        assert_eq!(pass.sinkage_m, 0.07);
        // An unloaded wheel (no patch) sinks nothing and pays nothing, in a rut or not.
        assert_eq!(
            multi_pass(&soil, 0.0, 0.0, 0.0, 0.0)
                .unwrap()
                .compaction_resistance_n,
            0.0
        );
    }

    #[test]
    fn bad_depths_are_refused() {
        let soil = medium_mineral_soil();
        assert!(multi_pass(&soil, 0.2, 0.2, f64::NAN, 0.0).is_err());
        assert!(multi_pass(&soil, 0.2, 0.2, 0.1, -1e-3).is_err());
        assert!(multi_pass(&soil, 0.0, 0.2, 0.1, 0.0).is_err());
    }

    /// Cells of a footprint by brute force: every cell in a generous box whose centre is inside.
    fn brute_force_cells(cell_m: f64, fp: &Footprint) -> Vec<(i64, i64)> {
        let r = fp.half_length_m + fp.half_width_m + cell_m;
        let c = fp.centre_in_world;
        let lo = ((c - r) / cell_m).floor();
        let hi = ((c + r) / cell_m).ceil();
        let mut cells = Vec::new();
        for j in lo.y as i64..=hi.y as i64 {
            for i in lo.x as i64..=hi.x as i64 {
                let centre = DVec2::new(i as f64 + 0.5, j as f64 + 0.5) * cell_m;
                if fp.contains(centre) {
                    cells.push((i, j));
                }
            }
        }
        cells
    }

    fn run_cells(cell_m: f64, fp: &Footprint) -> Vec<(i64, i64)> {
        let n = TILE_CELLS as i64;
        let mut cells = Vec::new();
        RutField::runs(cell_m, fp, |run| {
            for col in run.first..=run.last {
                cells.push((run.tile.0 * n + col as i64, run.tile.1 * n + run.row as i64));
            }
        });
        cells.sort_by_key(|&(i, j)| (j, i));
        cells
    }

    #[test]
    fn floor_and_ceil_to_integers_are_those_of_std() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            2.0 - 1e-16,
            -2.0 + 1e-16,
            1e-300,
            -1e-300,
            4503599627370495.5,
            -4503599627370495.5,
            9007199254740993.0,
            9.3e18,
            -9.3e18,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::EPSILON,
        ];
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            xs.push((unit - 0.5) * 2e6);
            xs.push(f64::from_bits(state));
        }
        for x in xs {
            assert_eq!(floor_i64(x), x.floor() as i64, "floor {x:e}");
            assert_eq!(ceil_i64(x), x.ceil() as i64, "ceil {x:e}");
        }
    }

    #[test]
    fn footprint_cells_are_those_whose_centres_are_inside() {
        // Seeded pseudo-random footprints, some straddling tiles and negative coordinates.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let cell_m = 0.02;
        for _ in 0..200 {
            let centre = DVec2::new(next() * 4.0 - 2.0, next() * 4.0 - 2.0);
            let fp = Footprint::new(
                centre,
                next() * 7.0 - 3.5,
                0.05 + 0.4 * next(),
                0.05 + 0.3 * next(),
            )
            .unwrap();
            let want = brute_force_cells(cell_m, &fp);
            assert!(!want.is_empty());
            assert_eq!(run_cells(cell_m, &fp), want, "{fp:?}");
        }
    }

    #[test]
    fn a_footprint_smaller_than_a_cell_is_the_cell_under_it() {
        let fp = Footprint::new(DVec2::new(0.013, -0.001), 0.3, 0.001, 0.001).unwrap();
        assert_eq!(run_cells(0.02, &fp), vec![(0, -1)]);
    }

    #[test]
    fn overlap_is_the_separating_axis_test() {
        use std::f64::consts::FRAC_PI_4;
        let a = Footprint::new(DVec2::ZERO, 0.0, 0.4, 0.2).unwrap();
        let touching = Footprint::new(DVec2::new(0.4, 0.0), 0.0, 0.4, 0.2).unwrap();
        let apart = Footprint::new(DVec2::new(0.4 + 1e-9, 0.0), 0.0, 0.4, 0.2).unwrap();
        assert!(a.overlaps(&touching) && touching.overlaps(&a));
        assert!(!a.overlaps(&apart) && !apart.overlaps(&a));
        // A square turned 45 deg, its corner 0.01 m short of a's side, and then past it.
        let half_diag = 0.1 * std::f64::consts::SQRT_2;
        let short = Footprint::new(DVec2::new(0.0, 0.1 + half_diag + 0.01), FRAC_PI_4, 0.2, 0.2);
        let past = Footprint::new(DVec2::new(0.0, 0.1 + half_diag - 0.01), FRAC_PI_4, 0.2, 0.2);
        assert!(!a.overlaps(&short.unwrap()));
        assert!(a.overlaps(&past.unwrap()));
    }

    #[test]
    fn bad_footprints_and_cells_are_refused() {
        assert!(RutField::new(0.0).is_err());
        assert!(RutField::new(f64::NAN).is_err());
        assert!(Footprint::new(DVec2::ZERO, 0.0, -0.1, 0.1).is_err());
        assert!(Footprint::new(DVec2::ZERO, 0.0, 0.1, f64::INFINITY).is_err());
        assert!(Footprint::new(DVec2::new(f64::NAN, 0.0), 0.0, 0.1, 0.1).is_err());
        assert!(Footprint::new(DVec2::new(2e7, 0.0), 0.0, 0.1, 0.1).is_err());
        let mut field = RutField::new(0.02).unwrap();
        let fp = Footprint::new(DVec2::ZERO, 0.0, 0.1, 0.1).unwrap();
        assert!(field.stamp(&fp, -0.01).is_err());
        assert!(field.stamp(&fp, f64::NAN).is_err());
        assert_eq!(field.tile_count(), 0);
    }
}
