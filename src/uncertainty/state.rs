//! The mergeable result of a study or of one shard of its samples, and the merge.
//!
//! A shard covers samples `[i S / N, (i + 1) S / N)`. Its state holds, per pose, the event
//! counts (integers), the sum of R_x in micronewtons (an integer, for the mean) and, where the
//! study is small enough (`MAX_PER_SAMPLE` pose-samples), every sample's outcome bits and
//! R_x in sample order (for percentiles and the convergence report). Counts and sums add, and
//! per-sample rows are concatenated in sample order, so merging the N shards in any order gives
//! the single run's state bit for bit; floats survive the JSON round trip exactly (the R_x rows
//! are stored as little-endian f64 in base64).

use base64::Engine;
use serde::{Deserialize, Serialize};

use super::eval::{Sampler, FAILED, IMMOBILISED, LATERAL, LONGITUDINAL, ROLLOVER};

/// Format tag of shard files.
pub(crate) const FORMAT: &str = "boomsim-uncertainty-1";
/// Most pose-samples whose per-sample rows a state keeps (9 bytes each, 240 MB of base64 at
/// most; the Fig. 4 sweep at 1e4 samples is 3.9e6, at 5e4 samples 1.9e7). Past it a state
/// keeps the counts and the R_x sums only: probabilities, intervals and mean R_x, no
/// percentiles or convergence table.
pub(crate) const MAX_PER_SAMPLE: u64 = 20_000_000;

/// Which poses a study covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Over {
    /// The Fig. 4 sweep: theta1 over its joint limits by 1 deg, the rest at `[pose]`.
    Fig4,
    /// The sweep's whole grid: every joint by --step-deg and ext by --ext-step-m (maps over
    /// theta1 x theta3, each cell the worst over theta2, theta4 and ext).
    PoseGrid,
    /// The scenario's `[route]`, one point per drive stage.
    Route,
}

impl Over {
    /// The name `--over` takes (`fig4`, `pose-grid`, `route`).
    pub fn name(self) -> &'static str {
        match self {
            Over::Fig4 => "fig4",
            Over::PoseGrid => "pose-grid",
            Over::Route => "route",
        }
    }
}

/// Events counted per pose, over the samples covered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EventCounts {
    /// Samples where a wheel sinks past its limit.
    pub immobilised: u64,
    /// Samples where the longitudinal mobility margin is below 1.
    pub longitudinal_mobility_lost: u64,
    /// Samples where the lateral mobility margin is below 1.
    pub lateral_mobility_lost: u64,
    /// Samples that roll over.
    pub rollover: u64,
    /// Samples where the model refused the pose (not counted in the others).
    pub failed: u64,
}

impl EventCounts {
    fn add_flags(&mut self, f: u8) {
        if f & FAILED != 0 {
            self.failed += 1;
            return;
        }
        self.immobilised += (f & IMMOBILISED != 0) as u64;
        self.longitudinal_mobility_lost += (f & LONGITUDINAL != 0) as u64;
        self.lateral_mobility_lost += (f & LATERAL != 0) as u64;
        self.rollover += (f & ROLLOVER != 0) as u64;
    }

    fn add(&mut self, o: &EventCounts) {
        self.immobilised += o.immobilised;
        self.longitudinal_mobility_lost += o.longitudinal_mobility_lost;
        self.lateral_mobility_lost += o.lateral_mobility_lost;
        self.rollover += o.rollover;
        self.failed += o.failed;
    }
}

/// One study's (or shard's) mergeable state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyState {
    /// The file format tag.
    pub format: String,
    /// The scenario's name.
    pub scenario: String,
    /// The resolved scenario (TOML): a merge refuses shards of another.
    pub scenario_toml: String,
    /// The poses studied: the figure's, a pose grid or a route.
    pub over: Over,
    /// `model.sinkage_in_statics`: loads, and so rollover, depend on the soil.
    pub coupled_sinkage: bool,
    /// For a pose grid, its theta1 and theta3 values (deg); pose `i1 + n1 * i3`.
    pub grid_deg: Option<(Vec<f64>, Vec<f64>)>,
    /// For a route, each stage's route distance (m).
    pub route_m: Option<Vec<f64>>,
    /// Samples in the whole study.
    pub samples: u64,
    /// The random seed (the same seed gives the same samples).
    pub seed: u64,
    /// `[index, count]` of the shard; a merged or unsharded state is `[0, 1]`.
    pub shard: [u64; 2],
    /// Samples `[start, end)` covered.
    pub sample_range: [u64; 2],
    /// The poses, radians and metres: `[theta1, theta2, theta3, theta4, ext]`.
    pub poses: Vec<[f64; 5]>,
    /// Events per pose, in pose order.
    pub counts: Vec<EventCounts>,
    /// Per pose, the sum over non-failed samples of total R_x rounded to micronewtons (128
    /// bits: 1e9 samples of 1e6 N each are 1e21 uN, past a u64).
    pub rx_sum_micro_n: Vec<u128>,
    /// Per sample (sample-major), each pose's outcome bits, base64; empty when too large.
    pub flags_b64: String,
    /// Per sample (sample-major), each pose's total R_x as little-endian f64, base64.
    pub rx_b64: String,
    /// Tire responses from the series, and solved load by load (counts over samples x tires).
    pub tire_series: u64,
    /// Tire responses solved load by load (samples x tires).
    pub tire_exact: u64,
}

/// The samples `[start, end)` of shard `index` of `count`.
pub(crate) fn sample_range(samples: u64, index: u64, count: u64) -> [u64; 2] {
    let at = |i: u64| ((i as u128 * samples as u128) / count as u128) as u64;
    [at(index), at(index + 1)]
}

/// Whether a study of `samples` samples over `n_poses` points keeps its per-sample rows (at
/// most [`MAX_PER_SAMPLE`] pose-samples).
pub(crate) fn keeps_rows(samples: u64, n_poses: usize) -> bool {
    (samples as u128 * n_poses as u128) <= MAX_PER_SAMPLE as u128
}

/// What a run accumulates over some of its samples.
struct Part {
    counts: Vec<EventCounts>,
    rx_sum_micro_n: Vec<u128>,
    tire_series: u64,
    tire_exact: u64,
    flags: Vec<u8>,
    rx: Vec<u8>,
}

impl Part {
    fn new(n_poses: usize) -> Part {
        Part {
            counts: vec![EventCounts::default(); n_poses],
            rx_sum_micro_n: vec![0; n_poses],
            tire_series: 0,
            tire_exact: 0,
            flags: Vec::new(),
            rx: Vec::new(),
        }
    }

    fn add(&mut self, o: &super::eval::SampleOutcome, tires: u64, keep: bool) {
        self.tire_series += o.series_tires as u64;
        self.tire_exact += tires - o.series_tires as u64;
        for (p, &f) in o.flags.iter().enumerate() {
            self.counts[p].add_flags(f);
            if f & FAILED == 0 {
                self.rx_sum_micro_n[p] += (o.rx_n[p] * 1e6).round() as u128;
            }
        }
        if keep {
            self.flags.extend_from_slice(&o.flags);
            self.rx.extend(o.rx_n.iter().flat_map(|x| x.to_le_bytes()));
        }
    }

    /// Adds a following part (its samples after ours).
    fn absorb(&mut self, o: Part) {
        for (a, b) in self.counts.iter_mut().zip(&o.counts) {
            a.add(b);
        }
        for (a, b) in self.rx_sum_micro_n.iter_mut().zip(&o.rx_sum_micro_n) {
            *a += b;
        }
        self.tire_series += o.tire_series;
        self.tire_exact += o.tire_exact;
        self.flags.extend(o.flags);
        self.rx.extend(o.rx);
    }
}

/// Why uncertainty shards could not be merged. Each names the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// No shard file given.
    #[error("no shard files given")]
    Empty,
    /// A file of another format.
    #[error("{file}: not an uncertainty shard file of this version (format `{found}`, expected `{FORMAT}`)")]
    Format {
        /// The file.
        file: String,
        /// Its format tag.
        found: String,
    },
    /// A shard of another study.
    #[error("{file}: {what} differs from {first}'s{values}; shards of one study must share the scenario, the poses, samples, seed and shard count")]
    Mismatch {
        /// The file.
        file: String,
        /// The first file, which it is compared with.
        first: String,
        /// What differs (`scenario`, `poses`, `samples`, ...).
        what: &'static str,
        /// Both values with their files (` (4 in a.json, 8 in b.json)`), or empty.
        values: String,
    },
    /// A file that does not hold together (counts above its samples, sizes that disagree).
    #[error("{file}: not a consistent uncertainty shard: {why}")]
    Invalid {
        /// The file.
        file: String,
        /// What is wrong.
        why: String,
    },
    /// Two files of one shard.
    #[error("shard {index}/{count} is given twice: {a} and {b}")]
    Duplicate {
        /// The shard's index, from 0.
        index: u64,
        /// Shards in the study.
        count: u64,
        /// One file.
        a: String,
        /// The other file.
        b: String,
    },
    /// A shard missing from the merge.
    #[error("shard {index}/{count} is missing (samples {start}..{end}); run it with --shard {index}/{count}")]
    Missing {
        /// The shard's index, from 0.
        index: u64,
        /// Shards in the study.
        count: u64,
        /// Its first sample.
        start: u64,
        /// Its end sample (exclusive).
        end: u64,
    },
    /// A file whose sample range is not its shard's.
    #[error("{file}: the sample range {start}..{end} is not that of shard {index}/{count}")]
    Range {
        /// The file.
        file: String,
        /// The shard's index, from 0.
        index: u64,
        /// Shards in the study.
        count: u64,
        /// The range's first sample.
        start: u64,
        /// The range's end (exclusive).
        end: u64,
    },
    /// The per-sample rows do not decode or do not fit.
    #[error("{file}: broken per-sample rows ({why})")]
    Rows {
        /// The file.
        file: String,
        /// What is wrong.
        why: String,
    },
}

impl StudyState {
    /// Runs shard `index` of `count` of a study (all samples for `0, 1`), in parallel over
    /// samples; `progress` is called with the samples done so far.
    pub fn run(
        study: &dyn Sampler,
        scenario: &str,
        scenario_toml: &str,
        over: Over,
        index: u64,
        count: u64,
        progress: &(dyn Fn(u64) + Sync),
    ) -> StudyState {
        let keep = keeps_rows(study.scatter().samples, study.poses().len());
        Self::run_keeping(
            study,
            scenario,
            scenario_toml,
            over,
            index,
            count,
            keep,
            progress,
        )
    }

    /// [`Self::run`], keeping the per-sample rows or not (`keep`): with them the parts are
    /// concatenated in sample order, without them folded in any order.
    #[allow(clippy::too_many_arguments)]
    fn run_keeping(
        study: &dyn Sampler,
        scenario: &str,
        scenario_toml: &str,
        over: Over,
        index: u64,
        count: u64,
        keep: bool,
        progress: &(dyn Fn(u64) + Sync),
    ) -> StudyState {
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicU64, Ordering};
        let scatter = study.scatter();
        let [start, end] = sample_range(scatter.samples, index, count);
        let n_poses = study.poses().len();
        let tires = study.machine().tires.len() as u64;
        const CHUNK: u64 = 32;
        let done = AtomicU64::new(0);
        let n_chunks = (end - start).div_ceil(CHUNK);
        // One chunk of samples into a part: counts, sums and (when kept) its rows.
        let run_chunk = |mut part: Part, c: u64| {
            let a = start + c * CHUNK;
            let b = (a + CHUNK).min(end);
            for j in a..b {
                let o = study.sample(j);
                part.add(&o, tires, keep);
            }
            progress(done.fetch_add(b - a, Ordering::Relaxed) + (b - a));
            part
        };
        let mut s = StudyState::empty(scenario, scenario_toml, over, study, index, count);
        s.sample_range = [start, end];
        let whole = if keep {
            // The rows must be concatenated in sample order: one part per chunk, in order (at
            // most MAX_PER_SAMPLE pose-samples in all, so the parts are bounded).
            let parts: Vec<Part> = (0..n_chunks)
                .into_par_iter()
                .map(|c| run_chunk(Part::new(n_poses), c))
                .collect();
            let mut whole = Part::new(n_poses);
            for p in parts {
                whole.absorb(p);
            }
            whole
        } else {
            // Counts and integer sums only: order-free, so a few accumulators (one per
            // rayon split) whatever the sample count; memory does not grow with the samples.
            (0..n_chunks)
                .into_par_iter()
                .fold(|| Part::new(n_poses), run_chunk)
                .reduce(
                    || Part::new(n_poses),
                    |mut a, b| {
                        a.absorb(b);
                        a
                    },
                )
        };
        s.counts = whole.counts;
        s.rx_sum_micro_n = whole.rx_sum_micro_n;
        s.tire_series = whole.tire_series;
        s.tire_exact = whole.tire_exact;
        s.flags_b64 = b64().encode(&whole.flags);
        s.rx_b64 = b64().encode(&whole.rx);
        s
    }

    fn empty(
        scenario: &str,
        scenario_toml: &str,
        over: Over,
        study: &dyn Sampler,
        index: u64,
        count: u64,
    ) -> StudyState {
        let n = study.poses().len();
        StudyState {
            format: FORMAT.into(),
            scenario: scenario.into(),
            scenario_toml: scenario_toml.into(),
            over,
            coupled_sinkage: study.machine().options.sinkage_in_statics,
            grid_deg: None,
            route_m: None,
            samples: study.scatter().samples,
            seed: study.scatter().seed,
            shard: [index, count],
            sample_range: [0, 0],
            poses: study
                .poses()
                .iter()
                .map(|p| {
                    [
                        p.theta1_rad,
                        p.theta2_rad,
                        p.theta3_rad,
                        p.theta4_rad,
                        p.ext_m,
                    ]
                })
                .collect(),
            counts: vec![EventCounts::default(); n],
            rx_sum_micro_n: vec![0; n],
            flags_b64: String::new(),
            rx_b64: String::new(),
            tire_series: 0,
            tire_exact: 0,
        }
    }

    /// Samples covered.
    pub fn covered(&self) -> u64 {
        self.sample_range[1] - self.sample_range[0]
    }

    /// The per-sample rows: outcome bits and R_x, sample-major; `None` when not kept.
    pub fn rows(&self) -> Option<(Vec<u8>, Vec<f64>)> {
        let flags = b64().decode(&self.flags_b64).ok()?;
        let rx: Vec<f64> = b64()
            .decode(&self.rx_b64)
            .ok()?
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        let want = self.covered() as usize * self.poses.len();
        (flags.len() == want && rx.len() == want && want > 0).then_some((flags, rx))
    }

    /// Checks that a state read from a file holds together (`file` names it): the shard and
    /// its sample range, one count and one sum per pose, no count above the samples covered,
    /// the per-sample rows present exactly when the study keeps them, their decoded lengths
    /// those of the samples and poses, and the counts those of the rows.
    pub fn validate(&self, file: &str) -> Result<(), MergeError> {
        let bad = |why: String| {
            Err(MergeError::Invalid {
                file: file.to_string(),
                why,
            })
        };
        if self.format != FORMAT {
            return Err(MergeError::Format {
                file: file.to_string(),
                found: self.format.clone(),
            });
        }
        let [index, count] = self.shard;
        if count == 0 || count > crate::shard_env::MAX_SHARDS || index >= count {
            return bad(format!(
                "shard {index}/{count}: the count must be 1 to {} and the index below it",
                crate::shard_env::MAX_SHARDS
            ));
        }
        if self.samples == 0 || count > self.samples {
            return bad(format!(
                "{count} shards of {} samples: every shard must hold at least one sample",
                self.samples
            ));
        }
        if self.sample_range != sample_range(self.samples, index, count) {
            return Err(MergeError::Range {
                file: file.to_string(),
                index,
                count,
                start: self.sample_range[0],
                end: self.sample_range[1],
            });
        }
        let n = self.poses.len();
        if n == 0 {
            return bad("no poses".into());
        }
        if self.counts.len() != n || self.rx_sum_micro_n.len() != n {
            return bad(format!(
                "{} poses but {} event counts and {} R_x sums (one of each per pose)",
                n,
                self.counts.len(),
                self.rx_sum_micro_n.len()
            ));
        }
        if let Some(i) = self
            .poses
            .iter()
            .position(|p| p.iter().any(|v| !v.is_finite()))
        {
            return bad(format!("pose {i} is not finite"));
        }
        if let Some(r) = &self.route_m {
            if r.len() != n || r.iter().any(|d| !d.is_finite()) {
                return bad(format!(
                    "route_m holds {} distances for {n} poses (one finite distance per pose)",
                    r.len()
                ));
            }
        }
        if let Some((t1, t3)) = &self.grid_deg {
            if t1.is_empty() || t3.is_empty() || t1.iter().chain(t3).any(|v| !v.is_finite()) {
                return bad(
                    "grid_deg needs finite theta1 and theta3 values, at least one each".into(),
                );
            }
        }
        let covered = self.covered();
        for (p, c) in self.counts.iter().enumerate() {
            let events = [
                c.immobilised,
                c.longitudinal_mobility_lost,
                c.lateral_mobility_lost,
                c.rollover,
            ];
            if c.failed > covered || events.iter().any(|&e| e > covered - c.failed) {
                return bad(format!(
                    "pose {p}: counts {} failed, events {:?} of {covered} samples (failed at most the samples, each event at most the samples not failed)",
                    c.failed, events
                ));
            }
        }
        match self.tire_series.checked_add(self.tire_exact) {
            Some(t) if t % covered == 0 => {}
            _ => {
                return bad(format!(
                    "tire_series {} + tire_exact {} is not a whole number of tires per sample over {covered} samples",
                    self.tire_series, self.tire_exact
                ))
            }
        }
        let decode = |what: &str, text: &str| {
            b64().decode(text).map_err(|e| MergeError::Rows {
                file: file.to_string(),
                why: format!("{what} are not base64: {e}"),
            })
        };
        let flags = decode("outcome rows (flags_b64)", &self.flags_b64)?;
        let rx = decode("R_x rows (rx_b64)", &self.rx_b64)?;
        let rows = |why: String| {
            Err(MergeError::Rows {
                file: file.to_string(),
                why,
            })
        };
        if !keeps_rows(self.samples, n) {
            if !flags.is_empty() || !rx.is_empty() {
                return rows(format!(
                    "{} samples x {n} poses is above {MAX_PER_SAMPLE} pose-samples, whose rows are not kept, yet the file holds some",
                    self.samples
                ));
            }
            return Ok(());
        }
        let want = covered as usize * n;
        if flags.len() != want || rx.len() != 8 * want {
            return rows(format!(
                "{} outcome bytes and {} R_x bytes decoded, expected {want} and {} ({covered} samples x {n} poses)",
                flags.len(),
                rx.len(),
                8 * want
            ));
        }
        let mut counts = vec![EventCounts::default(); n];
        let mut sums = vec![0u128; n];
        for (k, (&f, x)) in flags.iter().zip(rx.chunks_exact(8)).enumerate() {
            let p = k % n;
            if f >= 2 * FAILED {
                return rows(format!(
                    "outcome byte {k} is {f}: not a set of outcome bits"
                ));
            }
            counts[p].add_flags(f);
            let x = f64::from_le_bytes(x.try_into().expect("8 bytes"));
            if f & FAILED == 0 {
                if !(x.is_finite() && x >= 0.0) {
                    return rows(format!("R_x {x} of a solved pose (row {k})"));
                }
                sums[p] = sums[p].saturating_add((x * 1e6).round() as u128);
            }
        }
        if counts != self.counts || sums != self.rx_sum_micro_n {
            return rows("the counts or the R_x sums are not those of the rows".into());
        }
        Ok(())
    }

    /// Merges the shards of one study, given in any order, into the whole study's state.
    /// `files` names each state in errors; each state is validated first ([`Self::validate`]).
    pub fn merge(states: &[(String, StudyState)]) -> Result<StudyState, MergeError> {
        let (first_name, first) = states.first().ok_or(MergeError::Empty)?;
        for (file, s) in states {
            s.validate(file)?;
            let what = if s.scenario_toml != first.scenario_toml {
                Some(("the resolved scenario", String::new(), String::new()))
            } else if s.over != first.over {
                Some(("--over", first.over.name().into(), s.over.name().into()))
            } else if s.poses != first.poses || s.route_m != first.route_m {
                Some((
                    "the poses (the grid or the route's stages)",
                    format!("{} poses", first.poses.len()),
                    format!("{} poses", s.poses.len()),
                ))
            } else if s.samples != first.samples {
                Some((
                    "the sample count",
                    first.samples.to_string(),
                    s.samples.to_string(),
                ))
            } else if s.seed != first.seed {
                Some(("the seed", first.seed.to_string(), s.seed.to_string()))
            } else if s.shard[1] != first.shard[1] {
                Some((
                    "the shard count",
                    first.shard[1].to_string(),
                    s.shard[1].to_string(),
                ))
            } else {
                None
            };
            if let Some((what, a, b)) = what {
                return Err(MergeError::Mismatch {
                    file: file.clone(),
                    first: first_name.clone(),
                    what,
                    values: if a.is_empty() {
                        String::new()
                    } else {
                        format!(" ({a} in {first_name}, {b} in {file})")
                    },
                });
            }
        }
        let count = first.shard[1];
        // At most MAX_SHARDS entries (validated).
        let mut by_index: Vec<Option<&(String, StudyState)>> = vec![None; count as usize];
        for e in states {
            let (file, s) = e;
            let index = s.shard[0];
            if let Some((a, _)) = by_index[index as usize] {
                return Err(MergeError::Duplicate {
                    index,
                    count,
                    a: a.clone(),
                    b: file.clone(),
                });
            }
            by_index[index as usize] = Some(e);
        }
        let mut merged = first.clone();
        merged.shard = [0, 1];
        merged.sample_range = [0, first.samples];
        let mut whole = Part::new(first.poses.len());
        for (index, e) in by_index.iter().enumerate() {
            let Some((file, s)) = e else {
                let [start, end] = sample_range(first.samples, index as u64, count);
                return Err(MergeError::Missing {
                    index: index as u64,
                    count,
                    start,
                    end,
                });
            };
            let overflow = || MergeError::Invalid {
                file: file.clone(),
                why: "its R_x sums or tire counts overflow the merged totals".into(),
            };
            for (a, b) in whole.rx_sum_micro_n.iter_mut().zip(&s.rx_sum_micro_n) {
                *a = a.checked_add(*b).ok_or_else(overflow)?;
            }
            whole.tire_series = whole
                .tire_series
                .checked_add(s.tire_series)
                .ok_or_else(overflow)?;
            whole.tire_exact = whole
                .tire_exact
                .checked_add(s.tire_exact)
                .ok_or_else(overflow)?;
            // Counts cannot overflow: each is at most its shard's samples (validated).
            for (a, b) in whole.counts.iter_mut().zip(&s.counts) {
                a.add(b);
            }
            whole
                .flags
                .extend(b64().decode(&s.flags_b64).unwrap_or_default());
            whole.rx.extend(b64().decode(&s.rx_b64).unwrap_or_default());
        }
        merged.counts = whole.counts;
        merged.rx_sum_micro_n = whole.rx_sum_micro_n;
        merged.tire_series = whole.tire_series;
        merged.tire_exact = whole.tire_exact;
        merged.flags_b64 = b64().encode(&whole.flags);
        merged.rx_b64 = b64().encode(&whole.rx);
        Ok(merged)
    }
}

fn b64() -> base64::engine::GeneralPurpose {
    base64::engine::general_purpose::STANDARD
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The folded path (a study too large to keep its rows) gives the ordered path's counts,
    /// sums and tire counts exactly, without rows; and both validate.
    #[test]
    fn folded_counts_equal_the_ordered_run() {
        let sets: Vec<String> = [
            "soil.uncertainty.samples=70",
            "soil.uncertainty.n.distribution=normal",
            "soil.uncertainty.n.sd=0.1",
        ]
        .map(String::from)
        .to_vec();
        let sc = crate::scenario::load("paper-fig4", &sets).unwrap();
        let scatter = sc.uncertainty.as_ref().unwrap();
        let poses = super::super::study::fig4_poses(&sc.machine, &sc.pose)
            .poses
            .into_iter()
            .step_by(40)
            .collect();
        let study = super::super::eval::Study::new(&sc.machine, scatter, poses).unwrap();
        let run = |keep| StudyState::run_keeping(&study, "t", "", Over::Fig4, 1, 2, keep, &|_| {});
        let (kept, folded) = (run(true), run(false));
        assert!(!kept.flags_b64.is_empty() && folded.flags_b64.is_empty());
        assert!(kept.rx_sum_micro_n.iter().all(|&x| x > 0));
        assert_eq!(kept.counts, folded.counts);
        assert_eq!(kept.rx_sum_micro_n, folded.rx_sum_micro_n);
        assert_eq!(
            (kept.tire_series, kept.tire_exact),
            (folded.tire_series, folded.tire_exact)
        );
        kept.validate("kept").unwrap();
    }

    /// The R_x sums hold what a u64 of micronewtons cannot: two samples of 1e13 N at a pose
    /// are 2e19 uN (u64::MAX is 1.8e19), summed exactly, not wrapped or saturated.
    #[test]
    fn rx_sums_past_a_u64_of_micronewtons_are_exact() {
        let o = super::super::eval::SampleOutcome {
            flags: vec![0],
            rx_n: vec![1e13],
            series_tires: 0,
        };
        let mut part = Part::new(1);
        part.add(&o, 4, false);
        let mut other = Part::new(1);
        other.add(&o, 4, false);
        part.absorb(other);
        assert!(part.rx_sum_micro_n[0] > u128::from(u64::MAX));
        assert_eq!(part.rx_sum_micro_n[0], 20_000_000_000_000_000_000);
    }
}
