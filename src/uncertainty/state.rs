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
    /// The sweep's grid in theta1 and theta3 (its steps), the rest at `[pose]`.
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
    /// Per pose, the sum over non-failed samples of total R_x rounded to micronewtons.
    pub rx_sum_micro_n: Vec<u64>,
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
    #[error("{file}: {what} differs from {first}'s; shards of one study must share the scenario, the poses, samples, seed and shard count")]
    Mismatch {
        /// The file.
        file: String,
        /// The first file, which it is compared with.
        first: String,
        /// What differs (`scenario`, `poses`, `samples`, ...).
        what: &'static str,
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
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicU64, Ordering};
        let scatter = study.scatter();
        let [start, end] = sample_range(scatter.samples, index, count);
        let n_poses = study.poses().len();
        let keep = (scatter.samples as u128 * n_poses as u128) <= MAX_PER_SAMPLE as u128;
        const CHUNK: u64 = 32;
        let done = AtomicU64::new(0);
        let chunks: Vec<u64> = (start..end).step_by(CHUNK as usize).collect();
        let parts: Vec<StudyState> = chunks
            .par_iter()
            .map(|&a| {
                let b = (a + CHUNK).min(end);
                let mut part =
                    StudyState::empty(scenario, scenario_toml, over, study, index, count);
                part.sample_range = [a, b];
                let mut flags = Vec::new();
                let mut rx = Vec::new();
                for j in a..b {
                    let o = study.sample(j);
                    let tires = study.machine().tires.len() as u64;
                    part.tire_series += o.series_tires as u64;
                    part.tire_exact += tires - o.series_tires as u64;
                    for p in 0..n_poses {
                        part.counts[p].add_flags(o.flags[p]);
                        if o.flags[p] & FAILED == 0 {
                            part.rx_sum_micro_n[p] += (o.rx_n[p] * 1e6).round() as u64;
                        }
                    }
                    if keep {
                        flags.extend_from_slice(&o.flags);
                        rx.extend(o.rx_n.iter().flat_map(|x| x.to_le_bytes()));
                    }
                }
                part.flags_b64 = b64().encode(&flags);
                part.rx_b64 = b64().encode(&rx);
                progress(done.fetch_add(b - a, Ordering::Relaxed) + (b - a));
                part
            })
            .collect();
        let mut s = StudyState::empty(scenario, scenario_toml, over, study, index, count);
        s.sample_range = [start, end];
        let mut flags = Vec::new();
        let mut rx = Vec::new();
        for part in &parts {
            s.absorb(part, &mut flags, &mut rx);
        }
        s.flags_b64 = b64().encode(&flags);
        s.rx_b64 = b64().encode(&rx);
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

    /// Adds a following part (its samples right after ours) to this state.
    fn absorb(&mut self, part: &StudyState, flags: &mut Vec<u8>, rx: &mut Vec<u8>) {
        for (a, b) in self.counts.iter_mut().zip(&part.counts) {
            a.add(b);
        }
        for (a, b) in self.rx_sum_micro_n.iter_mut().zip(&part.rx_sum_micro_n) {
            *a += b;
        }
        self.tire_series += part.tire_series;
        self.tire_exact += part.tire_exact;
        // Rows decoded here were encoded by this crate; broken ones are caught by `merge`.
        flags.extend(b64().decode(&part.flags_b64).unwrap_or_default());
        rx.extend(b64().decode(&part.rx_b64).unwrap_or_default());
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

    /// Merges the shards of one study, given in any order, into the whole study's state.
    /// `files` names each state in errors.
    pub fn merge(states: &[(String, StudyState)]) -> Result<StudyState, MergeError> {
        let (first_name, first) = states.first().ok_or(MergeError::Empty)?;
        for (file, s) in states {
            if s.format != FORMAT {
                return Err(MergeError::Format {
                    file: file.clone(),
                    found: s.format.clone(),
                });
            }
            let what = if s.scenario_toml != first.scenario_toml {
                Some("the resolved scenario")
            } else if s.over != first.over || s.poses != first.poses || s.route_m != first.route_m {
                Some("the poses (--over and the grid)")
            } else if s.samples != first.samples {
                Some("the sample count")
            } else if s.seed != first.seed {
                Some("the seed")
            } else if s.shard[1] != first.shard[1] {
                Some("the shard count")
            } else {
                None
            };
            if let Some(what) = what {
                return Err(MergeError::Mismatch {
                    file: file.clone(),
                    first: first_name.clone(),
                    what,
                });
            }
        }
        let count = first.shard[1];
        let mut by_index: Vec<Option<&(String, StudyState)>> = vec![None; count as usize];
        for e in states {
            let (file, s) = e;
            let index = s.shard[0];
            let [start, end] = sample_range(s.samples, index, count);
            if index >= count || s.sample_range != [start, end] {
                return Err(MergeError::Range {
                    file: file.clone(),
                    index,
                    count,
                    start: s.sample_range[0],
                    end: s.sample_range[1],
                });
            }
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
        merged
            .counts
            .iter_mut()
            .for_each(|c| *c = EventCounts::default());
        merged.rx_sum_micro_n.iter_mut().for_each(|c| *c = 0);
        merged.tire_series = 0;
        merged.tire_exact = 0;
        let mut flags = Vec::new();
        let mut rx = Vec::new();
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
            for (what, text) in [("outcome rows", &s.flags_b64), ("R_x rows", &s.rx_b64)] {
                if b64().decode(text).is_err() {
                    return Err(MergeError::Rows {
                        file: file.clone(),
                        why: format!("{what} are not base64"),
                    });
                }
            }
            merged.absorb(s, &mut flags, &mut rx);
        }
        merged.flags_b64 = b64().encode(&flags);
        merged.rx_b64 = b64().encode(&rx);
        Ok(merged)
    }
}

fn b64() -> base64::engine::GeneralPurpose {
    base64::engine::general_purpose::STANDARD
}
