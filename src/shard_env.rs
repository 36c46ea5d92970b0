//! The shard of a run, from `--shard i/N` or from the environment a cluster's job engine sets,
//! for `boomsim sweep` and `boomsim uncertainty` alike (docs/cluster.md).
//!
//! `--shard env` reads both from the environment; `--shard env/N` reads the index and takes
//! the count N (a Kubernetes Indexed Job does not export its completion count):
//! - Slurm job arrays (`sbatch --array=0-15`): index `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN`
//!   (`MIN` taken as 0 when unset), count `SLURM_ARRAY_TASK_COUNT`, else `MAX - MIN + 1`. An
//!   array with a step (`--array=0-15:4`, `SLURM_ARRAY_TASK_STEP` > 1) is refused: its task ids
//!   are not consecutive shards.
//! - Kubernetes Indexed Jobs (`completionMode: Indexed`): index `JOB_COMPLETION_INDEX`, count
//!   from `env/N` or `BOOMSIM_SHARD_COUNT`.
//!
//! The environment is read only when asked (`env`): a run inside an array for other reasons
//! is not split behind its back.

/// Most shards a run may be split into (`--shard i/N`, `env/N` and the engines' counts), and
/// a shard file may claim: far more than any array a cluster runs, and small enough that a
/// merge's table of shards stays small. Each command also refuses shards that would be empty
/// (an uncertainty study of fewer samples, a sweep of fewer outer tuples: docs/cluster.md).
pub const MAX_SHARDS: u64 = 1_000_000;

/// Why the shard could not be found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardEnvError {
    /// A `--shard` text of no known form; the text given.
    #[error("--shard must read `i/N` (e.g. 0/4), `env` or `env/N`, got `{0}`")]
    Syntax(String),
    /// A shard index not in `0..count`, or a count of 0.
    #[error("--shard {index}/{count}: the index must be in 0..count and count >= 1")]
    Range {
        /// The index.
        index: u64,
        /// The count.
        count: u64,
    },
    /// A count above [`MAX_SHARDS`].
    #[error("--shard {index}/{count}: at most {MAX_SHARDS} shards")]
    TooMany {
        /// The index.
        index: u64,
        /// The count.
        count: u64,
    },
    /// `--shard env` without a shard in the environment.
    #[error("--shard env: no shard in the environment (set by a Slurm array: SLURM_ARRAY_TASK_ID; by a Kubernetes Indexed Job: JOB_COMPLETION_INDEX)")]
    NoEnvironment,
    /// An environment variable that is not a whole number.
    #[error("--shard env: `{var}` = `{value}` is not a whole number")]
    NotANumber {
        /// The variable.
        var: &'static str,
        /// Its value.
        value: String,
    },
    /// A Slurm array without a task count.
    #[error("--shard env: the Slurm array has no SLURM_ARRAY_TASK_COUNT nor SLURM_ARRAY_TASK_MAX to count its tasks")]
    SlurmCount,
    /// A Slurm array stepping by more than 1; the step.
    #[error("--shard env: the Slurm array steps by {0} (SLURM_ARRAY_TASK_STEP); use consecutive task ids (--array=0-N)")]
    SlurmStep(u64),
    /// A Slurm task id below the array's first id.
    #[error("--shard env: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}: not a task of this array")]
    SlurmIdBelowMin {
        /// The task id.
        id: u64,
        /// The array's first id.
        min: u64,
    },
    /// A Slurm task id above the array's last id.
    #[error("--shard env: SLURM_ARRAY_TASK_ID {id} is above SLURM_ARRAY_TASK_MAX {max}: not a task of this array")]
    SlurmIdAboveMax {
        /// The task id.
        id: u64,
        /// The array's last id.
        max: u64,
    },
    /// A Slurm array whose last id is below its first.
    #[error("--shard env: SLURM_ARRAY_TASK_MAX {max} is below SLURM_ARRAY_TASK_MIN {min}: the array's range is reversed")]
    SlurmReversed {
        /// The array's first id.
        min: u64,
        /// The array's last id.
        max: u64,
    },
    /// A Kubernetes index without a count.
    #[error("--shard env: JOB_COMPLETION_INDEX gives the index only: give the count as --shard env/N or BOOMSIM_SHARD_COUNT")]
    KubernetesCount,
    /// The count given and the environment's differ.
    #[error("--shard env/{flag}: the environment says {env} shards ({var})")]
    CountDiffers {
        /// The count given.
        flag: u64,
        /// The environment's count.
        env: u64,
        /// The variable it came from.
        var: &'static str,
    },
}

/// Shard `(index, count)` from a `--shard` argument, reading `env` for `env` and `env/N`.
pub fn resolve(
    arg: &str,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(u64, u64), ShardEnvError> {
    let syntax = || ShardEnvError::Syntax(arg.to_string());
    let num = |s: &str| s.trim().parse::<u64>().map_err(|_| syntax());
    let (index, count) = if let Some(rest) = arg.trim().strip_prefix("env") {
        let flag_count = match rest.strip_prefix('/') {
            Some(n) => Some(num(n)?),
            None if rest.is_empty() => None,
            None => return Err(syntax()),
        };
        from_env(flag_count, env)?
    } else {
        let (a, b) = arg.split_once('/').ok_or_else(syntax)?;
        (num(a)?, num(b)?)
    };
    if count == 0 || index >= count {
        return Err(ShardEnvError::Range { index, count });
    }
    if count > MAX_SHARDS {
        return Err(ShardEnvError::TooMany { index, count });
    }
    Ok((index, count))
}

/// The process's own environment.
pub fn process_env(var: &str) -> Option<String> {
    std::env::var(var).ok()
}

fn from_env(
    flag_count: Option<u64>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(u64, u64), ShardEnvError> {
    let get = |var: &'static str| -> Result<Option<u64>, ShardEnvError> {
        match env(var) {
            None => Ok(None),
            Some(v) if v.trim().is_empty() => Ok(None),
            Some(value) => value
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| ShardEnvError::NotANumber { var, value }),
        }
    };
    let check = |n: u64, var: &'static str| match flag_count {
        Some(f) if f != n => Err(ShardEnvError::CountDiffers {
            flag: f,
            env: n,
            var,
        }),
        _ => Ok(n),
    };
    if let Some(id) = get("SLURM_ARRAY_TASK_ID")? {
        if let Some(step) = get("SLURM_ARRAY_TASK_STEP")?.filter(|&s| s != 1) {
            return Err(ShardEnvError::SlurmStep(step));
        }
        let min = get("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let max = get("SLURM_ARRAY_TASK_MAX")?;
        if id < min {
            return Err(ShardEnvError::SlurmIdBelowMin { id, min });
        }
        if let Some(max) = max {
            if max < min {
                return Err(ShardEnvError::SlurmReversed { min, max });
            }
            if id > max {
                return Err(ShardEnvError::SlurmIdAboveMax { id, max });
            }
        }
        let count = match (get("SLURM_ARRAY_TASK_COUNT")?, max) {
            (Some(n), _) => check(n, "SLURM_ARRAY_TASK_COUNT")?,
            (None, Some(max)) => check((max - min).saturating_add(1), "SLURM_ARRAY_TASK_MAX")?,
            (None, None) => flag_count.ok_or(ShardEnvError::SlurmCount)?,
        };
        return Ok((id - min, count));
    }
    if let Some(index) = get("JOB_COMPLETION_INDEX")? {
        let count = match (flag_count, get("BOOMSIM_SHARD_COUNT")?) {
            (Some(f), Some(e)) if f != e => {
                return Err(ShardEnvError::CountDiffers {
                    flag: f,
                    env: e,
                    var: "BOOMSIM_SHARD_COUNT",
                })
            }
            (Some(f), _) => f,
            (None, Some(e)) => e,
            (None, None) => return Err(ShardEnvError::KubernetesCount),
        };
        return Ok((index, count));
    }
    Err(ShardEnvError::NoEnvironment)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(a, _)| *a == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn flags_and_syntax() {
        let none = with(&[]);
        assert_eq!(resolve("2/7", &none), Ok((2, 7)));
        assert_eq!(
            resolve("7/7", &none),
            Err(ShardEnvError::Range { index: 7, count: 7 })
        );
        assert!(matches!(
            resolve("2-7", &none),
            Err(ShardEnvError::Syntax(_))
        ));
        assert!(matches!(
            resolve("envx", &none),
            Err(ShardEnvError::Syntax(_))
        ));
        assert_eq!(resolve("env", &none), Err(ShardEnvError::NoEnvironment));
        assert_eq!(resolve("999999/1000000", &none), Ok((999_999, 1_000_000)));
        assert_eq!(
            resolve("3/18446744073709551615", &none),
            Err(ShardEnvError::TooMany {
                index: 3,
                count: u64::MAX
            })
        );
    }

    #[test]
    fn slurm_arrays() {
        // sbatch --array=0-6: Slurm sets ID, COUNT, MIN, MAX (and STEP 1).
        let e = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "7"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "6"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ];
        assert_eq!(resolve("env", &with(&e)), Ok((3, 7)));
        assert_eq!(
            resolve("env/8", &with(&e)),
            Err(ShardEnvError::CountDiffers {
                flag: 8,
                env: 7,
                var: "SLURM_ARRAY_TASK_COUNT"
            })
        );
        // --array=1-7 with only MIN and MAX: index from 0.
        let e = [
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
        ];
        assert_eq!(resolve("env", &with(&e)), Ok((0, 7)));
        // An id below MIN, above MAX, or MAX below MIN: refused, not shard 0.
        let e = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
        ];
        assert_eq!(
            resolve("env", &with(&e)),
            Err(ShardEnvError::SlurmIdBelowMin { id: 2, min: 5 })
        );
        let e = [
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
        ];
        assert_eq!(
            resolve("env", &with(&e)),
            Err(ShardEnvError::SlurmIdAboveMax { id: 12, max: 9 })
        );
        let e = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
        ];
        assert_eq!(
            resolve("env", &with(&e)),
            Err(ShardEnvError::SlurmReversed { min: 5, max: 3 })
        );
        let e = [("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_STEP", "4")];
        assert_eq!(resolve("env", &with(&e)), Err(ShardEnvError::SlurmStep(4)));
        let e = [("SLURM_ARRAY_TASK_ID", "x")];
        assert!(matches!(
            resolve("env", &with(&e)),
            Err(ShardEnvError::NotANumber { .. })
        ));
    }

    #[test]
    fn kubernetes_indexed_jobs() {
        let e = [("JOB_COMPLETION_INDEX", "4")];
        assert_eq!(resolve("env/5", &with(&e)), Ok((4, 5)));
        assert_eq!(
            resolve("env", &with(&e)),
            Err(ShardEnvError::KubernetesCount)
        );
        assert_eq!(
            resolve("env/4", &with(&e)),
            Err(ShardEnvError::Range { index: 4, count: 4 })
        );
        let e = [("JOB_COMPLETION_INDEX", "4"), ("BOOMSIM_SHARD_COUNT", "8")];
        assert_eq!(resolve("env", &with(&e)), Ok((4, 8)));
    }
}
