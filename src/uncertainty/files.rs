//! A study run end to end as data: the options, the run of one shard (or the whole study)
//! into its mergeable [`StudyState`], and the shard files read back and merged. The study
//! computes; it does not draw or write: `output::uncertainty` writes `summary.json`,
//! `poses.csv`, the shard file, the maps and the figure.

use std::path::PathBuf;

use super::eval::{EvalError, Study};
use super::state::{MergeError, Over, StudyState};
use super::study::{fig4_poses, grid_poses, StudyError};
use crate::scenario::Scenario;
use crate::units::num::{Count, Sig};

/// Why an uncertainty study could not run, or its shards not be read or merged.
#[derive(Debug, thiserror::Error)]
pub enum FilesError {
    /// The scenario's soil has no scatter; the scenario's name.
    #[error("scenario `{0}` has no [soil.uncertainty]: give the soil a scatter (docs/uncertainty.md), e.g. --set soil.uncertainty.n.distribution=normal --set soil.uncertainty.n.sd=0.05")]
    NoScatter(String),
    /// `--samples 0`.
    #[error("--samples must be at least 1")]
    NoSamples,
    /// `--samples` above the range of `soil.uncertainty.samples`; the value given.
    #[error("--samples {} must be at most {} (the range of soil.uncertainty.samples)", Count(*.0 as f64), Count(MAX_SAMPLES as f64))]
    TooManySamples(u64),
    /// More shards than samples: some shard would be empty.
    #[error("--shard {index}/{count}: {count} shards of {samples} samples would leave shards empty; use at most {samples} shards")]
    EmptyShards {
        /// The shard's index.
        index: u64,
        /// Shards asked for.
        count: u64,
        /// Samples of the study.
        samples: u64,
    },
    /// More points per sample than `--max-poses` (a route's stages).
    #[error("--over route: the route of {} m at --stage-m {} would make {} stages per sample, above the limit of {} (--max-poses); use a longer --stage-m or raise the limit with --max-poses", Sig(*length_m), Sig(*stage_m), Count(*stages), Count(*limit as f64))]
    TooManyStages {
        /// The route's length, m.
        length_m: f64,
        /// The stage length, m.
        stage_m: f64,
        /// Stages per sample.
        stages: f64,
        /// The limit.
        limit: u64,
    },
    /// More pose-samples in this run than `--max-pose-samples`.
    #[error("the study would evaluate {} pose-samples ({} {points} x {} samples{shard}), above the limit of {} per run; use fewer --samples or points, split it with --shard i/N, or raise the limit with --max-pose-samples", Count(*work), Count(*per_sample as f64), Count(*samples as f64), Count(*limit as f64))]
    TooMuchWork {
        /// Pose-samples of this run.
        work: f64,
        /// Points per sample.
        per_sample: u64,
        /// `poses` or `route stages`.
        points: &'static str,
        /// Samples of this run.
        samples: u64,
        /// ` in this shard`, or empty.
        shard: &'static str,
        /// The limit.
        limit: u64,
    },
    /// The study's poses could not be made.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A pose could not be prepared for sampling.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// The route study could not be prepared.
    #[error(transparent)]
    Route(#[from] super::route::RouteStudyError),
    /// The shards do not merge.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// A shard file could not be read or parsed.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A shard file that is not a regular file or is too large (the message names it).
    #[error("{0}")]
    Input(String),
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The poses to study.
    pub over: Over,
    /// Replace the scenario's `samples` and `seed`.
    pub samples: Option<u64>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Pose grid steps (deg, m) and the most poses it may hold.
    pub step_deg: f64,
    /// Extension step of the pose grid, m.
    pub ext_step_m: f64,
    /// Refuse a pose grid of more poses than this.
    pub max_poses: u64,
    /// Route stage step (m).
    pub stage_m: f64,
    /// Most pose-samples (points x samples) this run evaluates; `None`: the default for the
    /// study ([`default_max_pose_samples`]).
    pub max_pose_samples: Option<u64>,
    /// `(index, count)`.
    pub shard: (u64, u64),
    /// Requested 95% half-width for the sample-count estimate.
    pub half_width: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            over: Over::Fig4,
            samples: None,
            seed: None,
            step_deg: super::study::DEFAULT_STEP_DEG,
            ext_step_m: super::study::DEFAULT_EXT_STEP_M,
            max_poses: super::study::DEFAULT_MAX_POSES,
            stage_m: 1.0,
            max_pose_samples: None,
            shard: (0, 1),
            half_width: 0.01,
        }
    }
}

/// Most samples of a study (`--samples`, `soil.uncertainty.samples`: 1 to 1e9).
pub const MAX_SAMPLES: u64 = 1_000_000_000;

/// Default of `--max-pose-samples` for the fast path (`fig4`, `pose-grid` without coupled
/// sinkage): about 0.3 s per 1e6 pose-samples per core, so about 50 minutes on one core.
pub const DEFAULT_MAX_POSE_SAMPLES: u64 = 10_000_000_000;
/// Default of `--max-pose-samples` where every point of every sample is a full solve (`route`,
/// one drive step each; `model.sinkage_in_statics`): a hundredth of the fast path's.
pub const DEFAULT_MAX_POSE_SAMPLES_EXACT: u64 = 100_000_000;

/// The default limit of pose-samples of a study over `over`, with or without coupled sinkage.
pub fn default_max_pose_samples(over: Over, coupled_sinkage: bool) -> u64 {
    if over == Over::Route || coupled_sinkage {
        DEFAULT_MAX_POSE_SAMPLES_EXACT
    } else {
        DEFAULT_MAX_POSE_SAMPLES
    }
}

/// Progress: called with the samples done and the samples of the run.
pub type Progress<'a> = &'a (dyn Fn(u64, u64) + Sync);

/// Runs one shard (or the whole study) of a scenario and returns its state (nothing is
/// written: `output::uncertainty::run_study` writes it).
pub fn run_state(
    sc: &Scenario,
    o: &RunOptions,
    progress: Progress,
) -> Result<StudyState, FilesError> {
    let mut scatter = sc
        .uncertainty
        .clone()
        .ok_or_else(|| FilesError::NoScatter(sc.name.clone()))?;
    if let Some(n) = o.samples {
        scatter.samples = n;
    }
    if let Some(s) = o.seed {
        scatter.seed = s;
    }
    if scatter.samples == 0 {
        return Err(FilesError::NoSamples);
    }
    if scatter.samples > MAX_SAMPLES {
        return Err(FilesError::TooManySamples(scatter.samples));
    }
    if o.shard.1 > scatter.samples {
        return Err(FilesError::EmptyShards {
            index: o.shard.0,
            count: o.shard.1,
            samples: scatter.samples,
        });
    }
    let total = {
        let [a, b] = super::state::sample_range(scatter.samples, o.shard.0, o.shard.1);
        b - a
    };
    let limit = o
        .max_pose_samples
        .unwrap_or_else(|| default_max_pose_samples(o.over, sc.machine.options.sinkage_in_statics));
    // The work of this run, counted before any pose is solved.
    let check_work = |per_sample: u64, points: &'static str| {
        let work = per_sample as f64 * total as f64;
        if work > limit as f64 {
            return Err(FilesError::TooMuchWork {
                work,
                per_sample,
                points,
                samples: total,
                shard: if o.shard.1 > 1 { " in this shard" } else { "" },
                limit,
            });
        }
        Ok(())
    };
    let run = |study: &dyn super::eval::Sampler| {
        StudyState::run(
            study,
            &sc.name,
            &sc.resolved_toml(),
            o.over,
            o.shard.0,
            o.shard.1,
            &|done| progress(done, total),
        )
    };
    if o.over == Over::Route {
        let (length_m, stages) = super::route::stage_count(sc, o.stage_m)?;
        if stages > o.max_poses as f64 {
            return Err(FilesError::TooManyStages {
                length_m,
                stage_m: o.stage_m,
                stages,
                limit: o.max_poses,
            });
        }
        check_work(stages as u64, "route stages")?;
        let study = super::route::RouteStudy::new(sc, &scatter, o.stage_m)?;
        let mut s = run(&study);
        s.route_m = Some(study.distances_m.clone());
        return Ok(s);
    }
    let poses = match o.over {
        Over::PoseGrid => grid_poses(
            &sc.machine,
            crate::sweep::grid::GridSpec {
                step_deg: o.step_deg,
                ext_step_m: o.ext_step_m,
            },
            o.max_poses,
        )?,
        _ => fig4_poses(&sc.machine, &sc.pose),
    };
    check_work(poses.poses.len() as u64, "poses")?;
    let study = Study::new(&sc.machine, &scatter, poses.poses)?;
    let mut s = run(&study);
    s.grid_deg = poses.grid_deg;
    Ok(s)
}

/// The shard file name.
pub fn shard_file(index: u64, count: u64) -> String {
    format!("shard-{index}-of-{count}.json")
}

/// Largest uncertainty shard file a merge reads: a study keeps per-sample rows up to
/// `MAX_PER_SAMPLE` (2e7) pose-samples, 240 MB of base64, and a pose grid of `--max-poses`
/// 2e6 poses adds about 500 MB of poses and counts.
pub const MAX_SHARD_FILE_BYTES: u64 = 1 << 30;

/// Reads shard files: only regular files are opened (a FIFO would block, a device would not
/// end), at most [`MAX_SHARD_FILE_BYTES`] each, and every one is checked to hold together
/// ([`StudyState::validate`]).
pub(crate) fn read_states(files: &[PathBuf]) -> Result<Vec<(String, StudyState)>, FilesError> {
    files
        .iter()
        .map(|p| {
            let bytes = crate::input::read_capped(p, MAX_SHARD_FILE_BYTES)
                .map_err(|e| FilesError::Input(e.to_string()))?;
            let name = p.display().to_string();
            Ok((name.clone(), parse_state(&name, &bytes)?))
        })
        .collect()
}

/// Parses and validates the bytes of one shard file; `name` names it in errors.
pub fn parse_state(name: &str, bytes: &[u8]) -> Result<StudyState, FilesError> {
    let s: StudyState = serde_json::from_slice(bytes).map_err(|e| FilesError::Read {
        path: PathBuf::from(name),
        message: format!("not an uncertainty shard file: {e}"),
    })?;
    s.validate(name)?;
    Ok(s)
}

/// Reads and merges shard files into the whole study's state (see `read_states` and
/// [`StudyState::merge`]).
pub fn merge_states(files: &[PathBuf]) -> Result<StudyState, FilesError> {
    let states = read_states(files)?;
    Ok(StudyState::merge(&states)?)
}
