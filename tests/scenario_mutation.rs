//! A seeded mutator over the shipped presets' TOML: delete, duplicate, zero, negate, huge, tiny,
//! scaled, NaN, infinite, wrong type, swap, truncate. Every mutated text goes through the loader and,
//! when accepted, through `solve_pose` at the scenario pose and the keyframes. Asserted for
//! every case: no panic; a refusal names a field or a line; an accepted scenario's solve
//! record holds only finite numbers, and a physics error has a message.
//!
//! Routes and grids too: the route presets (`right-of-way`, `second-pass`) are among the
//! presets, and three grid bases ([`GRID_BASES`]: the terrain demo on its ESRI ASCII height
//! grid, a 16-bit PNG height grid, an ASCII label grid with a legend) are written to a temporary
//! folder beside a copy of their scenario, the scenario's text or the grid file's text (bytes,
//! for the PNG) mutated. An accepted scenario with a route is also solved at a random route
//! distance through the library (`report::drive::solve_at`, what `solve --at-m` runs): the
//! record must be finite, and a refusal must have a message. Refusals naming a row or a column
//! of a grid file name a place too.
//!
//! A failure prints the seed and the mutations; `BOOMSIM_MUTATION_SEED=N` replays one case,
//! `BOOMSIM_MUTATION_CASES=N` runs more (the default keeps the debug test under a few seconds).
//! A refusal made while driving names its route distance (`route at 30.72 m: ...`) instead.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use boomsim::physics::solve_pose;
use boomsim::report::{drive, ensure_finite, SolveRecord};
use boomsim::scenario::{self, Scenario, PRESETS};

mod mutation_support;
use mutation_support::Rng;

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
    let cell = ["row ", "column "].iter().any(|w| {
        msg.split(w)
            .skip(1)
            .any(|r| r.starts_with(|c: char| c.is_ascii_digit()))
    });
    field || line || file_line || cell
}

/// A mutation base beside the presets: a scenario and the grid file it reads.
struct GridBase {
    name: &'static str,
    /// The scenario's text; it names the grid by `file`.
    text: String,
    /// The grid file's name and bytes.
    file: &'static str,
    bytes: Vec<u8>,
    /// The grid is text (mutated like a scenario) rather than bytes (a PNG).
    is_text: bool,
}

const PAPER: &str = include_str!("../assets/scenarios/paper-fig4.toml");

/// A label grid of 6 x 6 cells of 5 m from (0, 0), two soils and no-data (0).
const LABELS_ASC: &str = "ncols 6\nnrows 6\nxllcorner 0\nyllcorner 0\ncellsize 5\nNODATA_value 0\n\
    1 1 2 2 0 1\n1 2 2 1 1 1\n2 2 1 1 0 2\n1 1 1 2 2 2\n0 1 2 2 1 1\n1 1 1 1 2 2\n";

/// The grid bases: the terrain demo on `assets/terrain/field.asc`, the paper preset on the PNG
/// dome (`assets/terrain/dome.png`) with a short route over it, and the paper preset with a
/// label-grid soil map and a route through it. Each loads and drives unmutated (a test below).
#[allow(non_snake_case)]
fn GRID_BASES() -> &'static [GridBase] {
    static BASES: std::sync::OnceLock<Vec<GridBase>> = std::sync::OnceLock::new();
    BASES.get_or_init(|| {
        let asset = |p: &str| {
            std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(p))
                .unwrap_or_else(|e| panic!("{p}: {e}"))
        };
        let demo = String::from_utf8(asset("assets/scenarios/terrain-demo.toml")).unwrap();
        assert!(demo.contains("\"../terrain/field.asc\""));
        vec![
            GridBase {
                name: "terrain-demo + field.asc",
                text: demo.replace("\"../terrain/field.asc\"", "\"field.asc\""),
                file: "field.asc",
                bytes: asset("assets/terrain/field.asc"),
                is_text: true,
            },
            GridBase {
                name: "paper-fig4 + dome.png + route",
                text: format!(
                    "{PAPER}\n[terrain]\nfile = \"dome.png\"\nvertical_scale_m = 0.0001\n\
                     vertical_offset_m = 2.0\ncell_m = 0.5\norigin_m = [-8.0, -8.0]\n\n\
                     [route]\nwaypoints_m = [[-3.0, -1.0], [3.0, 1.0]]\nspeed_m_per_s = 1.0\n"
                ),
                file: "dome.png",
                bytes: asset("assets/terrain/dome.png"),
                is_text: false,
            },
            GridBase {
                name: "paper-fig4 + soils.asc label grid + route",
                text: format!(
                    "{PAPER}\n[soil_map]\nfile = \"soils.asc\"\n\
                     legend = {{ 1 = \"dry-sand\", 2 = \"lean-clay-32\" }}\n\n\
                     [route]\nwaypoints_m = [[6.0, 6.0], [24.0, 8.0], [24.0, 24.0]]\n\
                     speed_m_per_s = 1.5\ncorner_radius_m = 3.0\n"
                ),
                file: "soils.asc",
                bytes: LABELS_ASC.as_bytes().to_vec(),
                is_text: true,
            },
        ]
    })
}

/// Applies one random mutation to binary grid bytes (a PNG): a byte flipped or set, the file
/// cut short, the header's width or height made huge or zero.
fn mutate_bytes(rng: &mut Rng, bytes: &mut Vec<u8>) -> String {
    if bytes.is_empty() {
        return "none".into();
    }
    match rng.below(5) {
        0 | 1 => {
            let i = rng.below(bytes.len());
            let bit = 1u8 << rng.below(8);
            bytes[i] ^= bit;
            format!("byte {i} ^= {bit:#04x}")
        }
        2 => {
            let i = rng.below(bytes.len());
            let v = [0u8, 0xff, 0x7f, 0x80][rng.below(4)];
            bytes[i] = v;
            format!("byte {i} = {v:#04x}")
        }
        3 => {
            let at = rng.below(bytes.len());
            bytes.truncate(at);
            format!("truncated at byte {at}")
        }
        // PNG: IHDR width at bytes 16..20, height at 20..24 (big-endian).
        _ => {
            let at = if rng.below(2) == 0 { 16 } else { 20 };
            let v: u32 = [0, 1, 0x7fff_ffff, 0xffff_ffff, 1 << 20][rng.below(5)];
            if bytes.len() >= at + 4 {
                bytes[at..at + 4].copy_from_slice(&v.to_be_bytes());
            }
            format!("IHDR {} = {v}", if at == 16 { "width" } else { "height" })
        }
    }
}

/// A refusal made while driving (a footing beyond the model's attitude, say) names its place
/// on the route: `route at 30.72 m: ...`.
fn names_a_route_distance(msg: &str) -> bool {
    msg.split("route at ")
        .skip(1)
        .any(|r| r.starts_with(|c: char| c.is_ascii_digit() || c == '-') && r.contains(" m"))
}

/// The library's `solve --at-m`: an accepted scenario with a route, solved at `frac` of its
/// length (at most 9 steps, whatever the length). The record must be finite with an attitude
/// the model covers (|pitch|, |roll| <= 45 deg); a refusal must have a message, and name a field
/// or line (a refusal at load time would).
fn check_route(s: &Scenario, frac: f64) -> Result<&'static str, String> {
    if s.route.is_none() {
        return Ok("accepted");
    }
    let refused = |what: String| -> Result<&'static str, String> {
        if what.trim().is_empty() {
            Err("route refused with no message".into())
        } else if names_a_place(&what) || names_a_route_distance(&what) {
            Ok("accepted, route refused when driven")
        } else {
            Err(format!("route refused without a field or line: {what}"))
        }
    };
    let length_m = match drive::route_of(s) {
        Ok(r) => r.length_m(),
        Err(e) => return refused(e.to_string()),
    };
    if !(length_m.is_finite() && length_m > 0.0) {
        return Err(format!("route of length {length_m} m accepted"));
    }
    let at_m = frac * length_m;
    let step_m = (length_m / 8.0).max(1e-3);
    match drive::solve_at(s, step_m, at_m) {
        Ok(rec) => {
            if let Err(e) = ensure_finite(&rec) {
                return Err(format!("non-finite route record at {at_m} m: {e}"));
            }
            if rec.pitch_deg.abs() > 45.0 + 1e-9 || rec.roll_deg.abs() > 45.0 + 1e-9 {
                return Err(format!(
                    "attitude beyond the model at {at_m} m: pitch {} deg, roll {} deg, margin {} m",
                    rec.pitch_deg, rec.roll_deg, rec.solve.stability_margin_m
                ));
            }
            Ok("accepted, route solved")
        }
        Err(e) => refused(e.to_string()),
    }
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

/// The rules for one text with overrides; `t_frac` picks two more animation times to solve
/// (and the first, a route distance).
fn check(text: &str, sets: &[String], t_frac: [f64; 2]) -> Result<&'static str, String> {
    check_at("case.toml", text, sets, t_frac)
}

/// [`check`] of a text whose file would be `origin` (grid files are read beside it).
fn check_at(
    origin: &str,
    text: &str,
    sets: &[String],
    t_frac: [f64; 2],
) -> Result<&'static str, String> {
    let s = match scenario::from_text(origin, text, sets) {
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
    check_route(&s, t_frac[0])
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
    let pick = rng.below(PRESETS.len() + GRID_BASES().len());
    if let Some(g) = pick.checked_sub(PRESETS.len()) {
        return run_grid_case(seed, &mut rng, &GRID_BASES()[g]);
    }
    let (name, base) = PRESETS[pick];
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

/// One mutated case of a grid base: the scenario's text or the grid file mutated, both written
/// to a fresh folder, the scenario loaded from there.
fn run_grid_case(seed: u64, rng: &mut Rng, g: &GridBase) -> Result<&'static str, String> {
    let mut text = g.text.clone();
    let mut bytes = g.bytes.clone();
    let n = 1 + rng.below(3);
    let on_grid = rng.below(2) == 0;
    let muts = catch_unwind(AssertUnwindSafe(|| {
        (0..n)
            .map(|_| match (on_grid, g.is_text) {
                (false, _) => mutate(rng, &mut text),
                (true, true) => {
                    let mut t = String::from_utf8(std::mem::take(&mut bytes)).unwrap();
                    let d = mutate(rng, &mut t);
                    bytes = t.into_bytes();
                    format!("{}: {d}", g.file)
                }
                (true, false) => format!("{}: {}", g.file, mutate_bytes(rng, &mut bytes)),
            })
            .collect::<Vec<String>>()
    }))
    .map_err(|_| format!("seed {seed}: the mutator itself panicked"))?;
    let t_frac = [0, 1].map(|_| (rng.next() >> 11) as f64 / (1u64 << 53) as f64);
    let id = format!("seed {seed}, base {}, mutations {muts:?}", g.name);
    let dir = tempfile::tempdir().map_err(|e| format!("{id}: temp dir: {e}"))?;
    let origin = dir.path().join("case.toml");
    std::fs::write(&origin, &text).map_err(|e| format!("{id}: {e}"))?;
    std::fs::write(dir.path().join(g.file), &bytes).map_err(|e| format!("{id}: {e}"))?;
    let origin = origin.display().to_string();
    guarded(&id, || check_at(&origin, &text, &[], t_frac))
}

#[test]
fn the_grid_bases_load_and_drive_unmutated() {
    for g in GRID_BASES() {
        let dir = tempfile::tempdir().unwrap();
        let origin = dir.path().join("case.toml");
        std::fs::write(&origin, &g.text).unwrap();
        std::fs::write(dir.path().join(g.file), &g.bytes).unwrap();
        let s = scenario::from_text(&origin.display().to_string(), &g.text, &[])
            .unwrap_or_else(|e| panic!("{}: {e}", g.name));
        assert!(s.route.is_some(), "{}", g.name);
        assert!(s.terrain.is_some() || s.soil_map.is_some(), "{}", g.name);
        for frac in [0.0, 0.5, 1.0] {
            let r = check_route(&s, frac).unwrap_or_else(|e| panic!("{}: {e}", g.name));
            assert_eq!(r, "accepted, route solved", "{}", g.name);
        }
    }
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
    // The mutator must reach both sides: some cases accepted, most refused; and routes are
    // driven.
    if seeds.len() >= 1000 {
        let accepted: usize = tally
            .iter()
            .filter(|(k, _)| k.starts_with("accepted"))
            .map(|(_, n)| n)
            .sum();
        assert!(accepted > seeds.len() / 20, "{tally:?}");
        assert!(
            tally.get("accepted, route solved").copied().unwrap_or(0) > seeds.len() / 50,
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
