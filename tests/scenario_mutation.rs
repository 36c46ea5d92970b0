//! A seeded mutator over the shipped presets' TOML: delete, duplicate, zero, negate, huge, tiny,
//! scaled, NaN, infinite, wrong type, swap, truncate. Every mutated text goes through the loader and,
//! when accepted, through `solve_pose` at the scenario pose and the keyframes. Asserted for
//! every case: no panic; a refusal names a field or a line; an accepted scenario's solve
//! record holds only finite numbers, and a physics error has a message.
//!
//! A failure prints the seed and the mutations; `BOOMSIM_MUTATION_SEED=N` replays one case,
//! `BOOMSIM_MUTATION_CASES=N` runs more (the default keeps the debug test under a few seconds).

use std::panic::{catch_unwind, AssertUnwindSafe};

use boomsim::physics::solve_pose;
use boomsim::report::{ensure_finite, SolveRecord};
use boomsim::scenario::{self, PRESETS};

/// SplitMix64: small, seedable, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Byte ranges of the numbers written in `text` (outside comments and strings).
fn number_tokens(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut in_str, mut in_comment) = (0, false, false);
    while i < b.len() {
        let ch = b[i];
        if ch == b'\n' {
            in_comment = false;
            in_str = false;
            i += 1;
            continue;
        }
        if in_comment {
            i += 1;
            continue;
        }
        if in_str {
            if ch == b'"' {
                in_str = false;
            }
            i += 1;
            continue;
        }
        match ch {
            b'#' => in_comment = true,
            b'"' => in_str = true,
            _ => {}
        }
        let starts_number = (ch.is_ascii_digit() || ch == b'-')
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts_number && !in_comment && !in_str {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || matches!(b[i], b'.' | b'e' | b'E' | b'_')
                    || (matches!(b[i], b'-' | b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            if b[start..i].iter().any(u8::is_ascii_digit) {
                out.push(start..i);
            }
            continue;
        }
        i += 1;
    }
    out
}

/// Lines of the form `key = value`, as (line index, byte offset of the value in the line).
fn assignments(lines: &[String]) -> Vec<(usize, usize)> {
    lines
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            let t = l.trim_start();
            if t.starts_with('#') || t.starts_with('[') {
                return None;
            }
            l.find(" = ").map(|at| (i, at + 3))
        })
        .collect()
}

const REPLACEMENTS: &[&str] = &[
    "0",
    "0.0",
    "1e300",
    "-1e300",
    "1e-300",
    "-1e-300",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "\"text\"",
    "true",
    "[]",
    "{}",
    "[1.0, 2.0]",
    "1e20",
    "-1",
    "1e6",
    "3.0e-7",
];

const FACTORS: &[f64] = &[0.01, 0.1, 0.5, 0.9, 0.99, 1.01, 1.1, 2.0, 3.0, 10.0, 100.0];

/// Applies one random mutation to `text`; returns its description.
fn mutate(rng: &mut Rng, text: &mut String) -> String {
    let kind = rng.below(8);
    match kind {
        // A number replaced (zero, negated, huge, tiny, NaN, inf, wrong type).
        0..=3 => {
            let toks = number_tokens(text);
            if toks.is_empty() {
                return "none".into();
            }
            let r = toks[rng.below(toks.len())].clone();
            let old = text[r.clone()].to_string();
            let new = match rng.below(8) {
                0 | 1 => match old.strip_prefix('-') {
                    Some(pos) => pos.to_string(),
                    None => format!("-{old}"),
                },
                // Scaled: mostly legal, often unusual; what reaches the physics.
                2..=4 => match old.replace('_', "").parse::<f64>() {
                    Ok(x) => format!("{:?}", x * FACTORS[rng.below(FACTORS.len())]),
                    Err(_) => "0".to_string(),
                },
                _ => REPLACEMENTS[rng.below(REPLACEMENTS.len())].to_string(),
            };
            let line = text[..r.start].matches('\n').count() + 1;
            text.replace_range(r, &new);
            format!("line {line}: number {old} -> {new}")
        }
        // A line deleted or duplicated.
        4 | 5 => {
            let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
            if lines.is_empty() {
                return "none".into();
            }
            let i = rng.below(lines.len());
            let d = if kind == 4 {
                let l = lines.remove(i);
                format!("line {}: deleted `{l}`", i + 1)
            } else {
                let l = lines[i].clone();
                lines.insert(i, l.clone());
                format!("line {}: duplicated `{l}`", i + 1)
            };
            *text = lines.join("\n");
            d
        }
        // Two values swapped, or a whole value replaced.
        6 => {
            let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
            let a = assignments(&lines);
            if a.len() < 2 {
                return "none".into();
            }
            let (i, ai) = a[rng.below(a.len())];
            if rng.below(2) == 0 {
                let (j, aj) = a[rng.below(a.len())];
                let vi = lines[i][ai..].to_string();
                let vj = lines[j][aj..].to_string();
                lines[i].replace_range(ai.., &vj);
                lines[j].replace_range(aj.., &vi);
                *text = lines.join("\n");
                format!("lines {} and {}: values swapped", i + 1, j + 1)
            } else {
                let new = REPLACEMENTS[rng.below(REPLACEMENTS.len())];
                lines[i].replace_range(ai.., new);
                *text = lines.join("\n");
                format!("line {}: value -> {new}", i + 1)
            }
        }
        // The text cut short.
        _ => {
            if text.is_empty() {
                return "none".into();
            }
            let mut at = rng.below(text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text.truncate(at);
            format!("truncated at byte {at}")
        }
    }
}

/// Does a refusal say where: a field, a `file:line`, or a line number?
fn names_a_place(msg: &str) -> bool {
    let field = msg
        .split("field `")
        .skip(1)
        .any(|rest| !rest.starts_with('`') && rest.contains('`'));
    let line = msg.contains("line ")
        && msg
            .split("line ")
            .skip(1)
            .any(|r| r.starts_with(|c: char| c.is_ascii_digit()));
    let file_line = msg
        .split("case.toml:")
        .skip(1)
        .any(|r| r.starts_with(|c: char| c.is_ascii_digit()));
    field || line || file_line
}

/// Reproducers from issue 11, run like the mutated cases (preset, `--set` arguments).
const FIXED_CASES: &[(&str, &[&str])] = &[
    (
        "paper-fig4",
        &["boom.payload_kg=300", "pose.theta1_deg=49.84028058607223"],
    ),
    ("liftoff", &["truck.parts[3].max_m=[1e300, 1.19, 1.95]"]),
    ("liftoff", &["truck.parts[3].max_m=[30, 1.19, 1.95]"]),
    ("paper-fig4", &["a.b.c.d=0"]),
];

/// The rules for one text with overrides; `t_frac` picks two more animation times to solve.
fn check(text: &str, sets: &[String], t_frac: [f64; 2]) -> Result<&'static str, String> {
    let s = match scenario::from_text("case.toml", text, sets) {
        Err(e) => {
            let msg = e.to_string();
            if !names_a_place(&msg) {
                return Err(format!("refusal names no field or line: {msg}"));
            }
            return Ok("refused");
        }
        Ok(s) => s,
    };
    let mut poses = vec![s.pose];
    poses.extend(s.animation.keyframes.iter().take(3).map(|k| k.1));
    let d = s.animation.duration_s();
    poses.extend(t_frac.map(|f| s.animation.pose_at(f * d)));
    for p in poses {
        match solve_pose(&s.machine, &p) {
            Ok(r) => {
                if let Err(e) = ensure_finite(&SolveRecord::from(&r)) {
                    return Err(format!("non-finite output at {p:?}: {e}"));
                }
            }
            Err(e) => {
                if e.to_string().trim().is_empty() {
                    return Err(format!("physics error with no message at {p:?}"));
                }
            }
        }
    }
    Ok("accepted")
}

/// [`check`] with panics caught; `Err` names the case by `id`.
fn guarded(
    id: &str,
    f: impl FnOnce() -> Result<&'static str, String>,
) -> Result<&'static str, String> {
    let what = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(k)) => return Ok(k),
        Ok(Err(what)) => what,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            format!("panic: {msg}")
        }
    };
    Err(format!("{id}: {what}"))
}

/// One mutated case: `Err(report)` when it breaks a rule.
fn run_case(seed: u64) -> Result<&'static str, String> {
    let mut rng = Rng(seed);
    let (name, base) = PRESETS[rng.below(PRESETS.len())];
    let mut text = base.to_string();
    let n = 1 + rng.below(3);
    let muts = catch_unwind(AssertUnwindSafe(|| {
        (0..n)
            .map(|_| mutate(&mut rng, &mut text))
            .collect::<Vec<String>>()
    }))
    .map_err(|_| format!("seed {seed}: the mutator itself panicked"))?;
    let t_frac = [0, 1].map(|_| (rng.next() >> 11) as f64 / (1u64 << 53) as f64);
    let id = format!("seed {seed}, preset {name}, mutations {muts:?}");
    guarded(&id, || check(&text, &[], t_frac))
}

#[test]
fn the_issue_reproducers_are_refused_clearly_or_solved_finitely() {
    for (preset, sets) in FIXED_CASES {
        let text = PRESETS.iter().find(|p| p.0 == *preset).unwrap().1;
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let id = format!("preset {preset}, --set {sets:?}");
        if let Err(e) = guarded(&id, || check(text, &sets, [0.0, 1.0])) {
            panic!("{e}");
        }
    }
}

#[test]
fn mutated_presets_are_refused_clearly_or_solved_finitely() {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    let seeds: Vec<u64> = match env("BOOMSIM_MUTATION_SEED") {
        Some(s) => vec![s],
        None => (0..env("BOOMSIM_MUTATION_CASES").unwrap_or(3000)).collect(),
    };
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let started = std::time::Instant::now();
    // Two threads (the CI box has two cores), each taking every other seed.
    let results: Vec<Result<&'static str, String>> = std::thread::scope(|sc| {
        let parts: Vec<_> = (0..2)
            .map(|t| {
                let seeds = &seeds;
                sc.spawn(move || {
                    seeds
                        .iter()
                        .skip(t)
                        .step_by(2)
                        .map(|&s| run_case(s))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        parts
            .into_iter()
            .flat_map(|h| h.join().expect("a mutation thread"))
            .collect()
    });
    let mut failures = Vec::new();
    let mut tally = std::collections::BTreeMap::<&str, usize>::new();
    for r in results {
        match r {
            Ok(k) => *tally.entry(k).or_default() += 1,
            Err(f) => failures.push(f),
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "{} cases in {:.1} s: {tally:?}, {} failures",
        seeds.len(),
        started.elapsed().as_secs_f64(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {} cases broke a rule; the first:\n{}",
        failures.len(),
        seeds.len(),
        failures
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    // The mutator must reach both sides: some cases accepted, most refused.
    if seeds.len() >= 1000 {
        assert!(
            tally.get("accepted").copied().unwrap_or(0) > seeds.len() / 20,
            "{tally:?}"
        );
        assert!(
            tally.get("refused").copied().unwrap_or(0) > seeds.len() / 5,
            "{tally:?}"
        );
    }
}

#[test]
fn the_mutator_finds_numbers_but_not_names_or_comments() {
    let t = "theta1_deg = [-15.0, 370.0] # 19.5 in\nname = \"a1 2\"\nx = 1e-3\n";
    let toks: Vec<&str> = number_tokens(t).into_iter().map(|r| &t[r]).collect();
    assert_eq!(toks, ["-15.0", "370.0", "1e-3"]);
    assert!(names_a_place("case.toml:12: field `soil.n` must be"));
    assert!(names_a_place("TOML parse error at line 3, column 1"));
    assert!(!names_a_place("case.toml: field `` is wrong"));
}
