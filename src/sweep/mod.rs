//! Whole pose-space sweeps and the advisor.
//!
//! - [`grid`]: the pose grid within the joint limits, and shards of it.
//! - [`tire_table`]: each tire's response against load, tabulated once with a checked error.
//! - [`interference`]: boom against truck parts, ground and itself (parry3d), per pose and in
//!   bulk over theta1.
//! - [`kernel`]: the fast per-pose evaluation (precomputed statics, theta1 as a sin/cos table)
//!   and the direct reference it must equal.
//! - [`reduce`]: streaming, mergeable results (envelopes, histograms, Pareto front, maps).
//! - [`run`]: the parallel driver; [`report`]: JSON, CSV and heat-map PNGs; [`advise`]: the
//!   pose that best meets a goal.
//! - [`simd`]: the instruction-set choice ([`simd::Isa`]) and the hand-written vector code.
//! - `fixture` (tests, and the `fixtures` feature): a hand-made reference-like machine and a
//!   seeded generator for tests and benchmarks.

pub mod advise;
pub mod bench;
#[cfg(any(test, feature = "fixtures"))]
pub mod fixture;
pub mod grid;
pub mod interference;
pub mod kernel;
pub mod reduce;
pub mod report;
mod rng;
pub mod run;
pub mod simd;
pub mod tire_table;
