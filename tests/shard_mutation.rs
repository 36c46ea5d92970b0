//! A seeded mutator over shard files (issue 20): a sweep shard and an uncertainty shard,
//! each mutated a few hundred ways (numbers made huge, negative, 2^63 or fractional; strings
//! and base64 rows cut; array entries dropped, repeated or swapped; keys removed; the bytes
//! truncated or flipped). Every case must be refused naming the file, or parse into a state
//! that merges and reports without a panic. `BOOMSIM_MUTATION_SEED=N` replays one case.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use boomsim::scenario;
use boomsim::sweep::grid::{GridSpec, Shard};
use boomsim::sweep::report::ShardFile;
use boomsim::sweep::run::SweepOptions;
use boomsim::uncertainty::eval::Study;
use boomsim::uncertainty::state::{Over, StudyState};
use serde_json::Value;

mod mutation_support;
use mutation_support::Rng;

/// JSON pointers of every value in `v` (containers and leaves).
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| pointers(x, format!("{at}/{k}"), out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| pointers(x, format!("{at}/{i}"), out)),
        _ => {}
    }
}

/// One mutation of `v`; what it did.
fn mutate(rng: &mut Rng, v: &mut Value) -> String {
    let mut ptrs = Vec::new();
    pointers(v, String::new(), &mut ptrs);
    let p = ptrs[1 + rng.below(ptrs.len() - 1)].clone();
    let target = v.pointer_mut(&p).expect("a pointer of the value");
    let what = match target {
        Value::Number(_) | Value::Bool(_) | Value::Null => {
            let choices: [Value; 9] = [
                Value::from(0u64),
                Value::from(1u64 << 63),
                Value::from(u64::MAX),
                Value::from(-1i64),
                Value::from(1e300),
                Value::from(-2.5),
                Value::from(0.5),
                Value::Null,
                Value::from("x"),
            ];
            *target = choices[rng.below(choices.len())].clone();
            format!("{p} = {target}")
        }
        Value::String(s) => {
            let cut = rng.below(s.len() + 1);
            let mut t: String = s.chars().take(cut).collect();
            if rng.below(3) == 0 {
                t.push('!');
            }
            *s = t;
            format!("{p} cut to {cut} chars")
        }
        Value::Array(a) => {
            let n = a.len();
            match rng.below(4) {
                0 if n > 0 => {
                    a.remove(rng.below(n));
                    format!("{p}: an entry dropped")
                }
                1 if n > 0 => {
                    let x = a[rng.below(n)].clone();
                    a.push(x);
                    format!("{p}: an entry repeated")
                }
                2 if n > 1 => {
                    a.swap(0, n - 1);
                    format!("{p}: first and last swapped")
                }
                _ => {
                    a.clear();
                    format!("{p}: emptied")
                }
            }
        }
        Value::Object(m) => {
            let keys: Vec<String> = m.keys().cloned().collect();
            if keys.is_empty() {
                return format!("{p}: empty object left");
            }
            let k = &keys[rng.below(keys.len())];
            m.remove(k);
            format!("{p}/{k} removed")
        }
    };
    what
}

/// The good shards: a sweep of paper-fig4 at 30 deg, 1 m in two shards, and a 12-sample
/// uncertainty study over every 20th pose of the Fig. 4 sweep in two shards.
fn good_shards() -> ([ShardFile; 2], [StudyState; 2]) {
    let sc = scenario::load(
        "paper-fig4",
        &[
            "soil.uncertainty.samples=12".into(),
            "soil.uncertainty.n.distribution=normal".into(),
            "soil.uncertainty.n.sd=0.08".into(),
        ],
    )
    .unwrap();
    let sweep = |i| {
        let shard = Shard::new(i, 2).unwrap();
        let opts = SweepOptions {
            grid: GridSpec {
                step_deg: 30.0,
                ext_step_m: 1.0,
            },
            shard,
            ..Default::default()
        };
        let out = boomsim::sweep::run::sweep(&sc.machine, &sc.pose, opts).unwrap();
        ShardFile::new(out, &sc.name, &sc.origin, &sc.resolved_toml(), shard)
    };
    let scatter = sc.uncertainty.as_ref().unwrap();
    let poses: Vec<_> = boomsim::uncertainty::study::fig4_poses(&sc.machine, &sc.pose)
        .poses
        .into_iter()
        .step_by(20)
        .collect();
    let study = Study::new(&sc.machine, scatter, poses).unwrap();
    let state = |i| {
        StudyState::run(
            &study,
            &sc.name,
            &sc.resolved_toml(),
            Over::Fig4,
            i,
            2,
            &|_| {},
        )
    };
    ([sweep(0), sweep(1)], [state(0), state(1)])
}

const FILE: &str = "mutant-shard-1-of-2.json";

/// One case: mutate the second shard's JSON (or its bytes), parse it, and if it is accepted,
/// merge it with the first and report. `Err` describes a panic or an error without the file.
fn case(
    seed: u64,
    bytes: &[u8],
    parse_merge: &dyn Fn(&[u8]) -> Result<(), String>,
) -> Result<bool, String> {
    let mut rng = Rng(seed);
    let mut v: Value = serde_json::from_slice(bytes).unwrap();
    let mut muts = Vec::new();
    let text = if rng.below(5) == 0 {
        // Bytes: a truncation or a flipped byte.
        let mut b = bytes.to_vec();
        if rng.below(2) == 0 {
            let n = rng.below(b.len());
            b.truncate(n);
            muts.push(format!("truncated to {n} bytes"));
        } else {
            let i = rng.below(b.len());
            b[i] ^= 1 << rng.below(8);
            muts.push(format!("byte {i} flipped"));
        }
        b
    } else {
        for _ in 0..1 + rng.below(2) {
            muts.push(mutate(&mut rng, &mut v));
        }
        serde_json::to_vec(&v).unwrap()
    };
    match catch_unwind(AssertUnwindSafe(|| parse_merge(&text))) {
        Ok(Ok(())) => Ok(true),
        Ok(Err(e)) if e.contains(FILE) => Ok(false),
        Ok(Err(e)) => Err(format!(
            "seed {seed} ({muts:?}): refused without the file: {e}"
        )),
        Err(_) => Err(format!("seed {seed} ({muts:?}): panicked")),
    }
}

#[test]
fn mutated_shard_files_are_refused_naming_the_file_or_merge_cleanly() {
    let (sweeps, states) = good_shards();
    let sweep_bytes = sweeps[1].to_json().into_bytes();
    let state_bytes = serde_json::to_vec(&states[1]).unwrap();
    let sweep_case = |b: &[u8]| -> Result<(), String> {
        let f = ShardFile::parse(Path::new(FILE), b).map_err(|e| e.to_string())?;
        let mut m = sweeps[0].clone();
        if m.merge(&f).is_ok() {
            let s = boomsim::sweep::report::summary(&m, Vec::new());
            assert!(s.poses_total <= m.grid().n_poses());
            let _ = boomsim::sweep::report::maps(&m);
            let _ = boomsim::sweep::report::front_rows(&m);
        }
        Ok(())
    };
    let state_case = |b: &[u8]| -> Result<(), String> {
        let s = boomsim::uncertainty::files::parse_state(FILE, b).map_err(|e| e.to_string())?;
        let both = [
            ("first.json".to_string(), states[0].clone()),
            (FILE.to_string(), s),
        ];
        if let Ok(m) = StudyState::merge(&both) {
            let r = boomsim::uncertainty::report::summarise(&m, 0.01);
            assert_eq!(r.samples, 12);
        }
        Ok(())
    };
    // The unmutated files pass.
    sweep_case(&sweep_bytes).unwrap();
    state_case(&state_bytes).unwrap();
    let seeds: Vec<u64> = match std::env::var("BOOMSIM_MUTATION_SEED") {
        Ok(s) => vec![s.parse().expect("a seed")],
        Err(_) => (0..200).collect(),
    };
    let mut failures = Vec::new();
    let mut accepted = [0usize; 2];
    for &seed in &seeds {
        for (k, (bytes, f)) in [
            (
                &sweep_bytes,
                &sweep_case as &dyn Fn(&[u8]) -> Result<(), String>,
            ),
            (&state_bytes, &state_case),
        ]
        .into_iter()
        .enumerate()
        {
            match case(seed.wrapping_mul(2).wrapping_add(k as u64), bytes, f) {
                Ok(ok) => accepted[k] += ok as usize,
                Err(e) => failures.push(e),
            }
        }
    }
    eprintln!(
        "{} cases per format; accepted: sweep {}, uncertainty {}",
        seeds.len(),
        accepted[0],
        accepted[1]
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // Most mutations break a file; some (a time, a scenario name) leave it valid.
    if seeds.len() > 1 {
        assert!(
            accepted[0] < seeds.len() && accepted[1] < seeds.len(),
            "{accepted:?}"
        );
    }
}
