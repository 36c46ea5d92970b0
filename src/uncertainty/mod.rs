//! Soil uncertainty (MODEL.md section 10): Monte-Carlo over the soil's Bekker parameters.
//!
//! - [`rng`]: the counter-based generator; sample j's numbers depend only on `(seed, j)`.
//! - [`scatter`]: per-parameter distributions (truncated normal, lognormal, uniform), the
//!   correlation by Cholesky, and the draw of a sample's soil.
//! - [`curve`]: one tire's response at the study's loads on one sampled soil (a Chebyshev
//!   series in ln W through exact solves, or exact solves).
//! - [`eval`]: per sample, per pose, the events (immobilised, loss of longitudinal or lateral
//!   mobility, rollover) and the total rolling resistance.
//! - [`state`]: the mergeable state of a study or of a shard of its samples, and the merge.
//! - [`report`]: probabilities with Wilson intervals, R_x percentiles, convergence.
//! - `stats`: the Wilson interval, percentiles, sample counts for a width.
//! - [`study`]: the poses of `--over fig4` and `--over pose-grid`, and the pose-grid maps.
//! - [`files`]: a run end to end into its state, and shard files read and merged. The study
//!   computes; `output::uncertainty` writes its files and `output::figure::uncertainty` draws
//!   the Fig. 4 view with Wilson bands.

pub mod curve;
pub mod eval;
pub mod files;
pub mod report;
pub mod rng;
pub mod route;
pub mod scatter;
pub mod state;
pub(crate) mod stats;
pub mod study;

pub(crate) use scatter::{Distribution, Marginal, Param, Scatter};
pub use state::{Over, StudyState};
