//! A seeded mutator over a valid, hand-built GLB (two nodes, an indexed primitive with normals
//! and a material): numbers in its JSON replaced by edge values (past the arrays, negative,
//! huge, fractional), strings by hostile URIs and types, the node graph rewired (shared
//! children, cycles, roots with parents), the JSON truncated or spliced, and the container's
//! bytes flipped, overwritten or cut. Each case must not panic; a refusal must come through the
//! scenario loader as one issue at `truck.parts[0].mesh` naming the file, and an accepted mesh
//! must hold only finite positions and normals and indices inside its vertices. One to three
//! mutations per case, 300 cases by default (`BOOMSIM_GLTF_MUTATION_CASES`), a failure prints
//! its seed (`BOOMSIM_GLTF_MUTATION_SEED=N` replays one case). The same loader is fuzzed for
//! longer by `fuzz/fuzz_targets/gltf_load.rs` (docs/scenario.md, "Testing the loader").

use boomsim::mesh_io::gltf::{self, MAX_TRIANGLES};
use boomsim::mesh_io::TriangleMesh;
use boomsim::scenario::{self, ScenarioError};

mod mutation_support;
use mutation_support::Rng;

/// Positions (3 x VEC3), normals (3 x VEC3), indices (3 x u16 and 2 bytes of padding).
fn base_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    for _ in 0..3 {
        for v in [0.0f32, 0.0, 1.0] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

const BASE_JSON: &str = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"children":[1],"translation":[0,0.5,0]},{"mesh":0,"scale":[1,1,1]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2,"material":0,"mode":4}]}],
"materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.9,0.1,0.1,1]}}],
"accessors":[
 {"bufferView":0,"byteOffset":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
 {"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"},
 {"bufferView":2,"componentType":5123,"count":3,"type":"SCALAR"}],
"bufferViews":[
 {"buffer":0,"byteOffset":0,"byteLength":36,"byteStride":12},
 {"buffer":0,"byteOffset":36,"byteLength":36},
 {"buffer":0,"byteOffset":72,"byteLength":6}],
"buffers":[{"byteLength":80}]}"#;

fn pack_glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut json = json.to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(bin);
    out
}

/// Byte ranges of the JSON's number tokens and of its string values' contents.
fn tokens(json: &str) -> (Vec<std::ops::Range<usize>>, Vec<std::ops::Range<usize>>) {
    let b = json.as_bytes();
    let (mut numbers, mut strings) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'"' {
            let start = i + 1;
            i = start;
            while i < b.len() && b[i] != b'"' {
                i += 1;
            }
            // A value, not a key: the next non-blank byte is not ':'.
            let next = b
                .get(i + 1..)
                .unwrap_or(&[])
                .iter()
                .find(|c| !c.is_ascii_whitespace());
            if next != Some(&b':') {
                strings.push(start..i);
            }
            i += 1;
        } else if b[i] == b'-' || b[i].is_ascii_digit() {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b"-+.eE".contains(&b[i])) {
                i += 1;
            }
            numbers.push(start..i);
        } else {
            i += 1;
        }
    }
    (numbers, strings)
}

const NUMBERS: &[&str] = &[
    "0",
    "1",
    "2",
    "3",
    "7",
    "-1",
    "255",
    "65535",
    "4294967295",
    "4294967296",
    "18446744073709551616",
    "1e308",
    "-1e308",
    "3e38",
    "0.5",
    "1e-45",
    "5126",
    "5123",
    "5121",
    "5125",
    "5120",
    "34962",
    "0",
    "1",
];

const STRINGS: &[&str] = &[
    "%a\u{2603}.bin",
    "%",
    "%zz",
    "%41.bin",
    "../up.bin",
    "/etc/hostname",
    "x.bin",
    "data:application/octet-stream;base64,@@@",
    "data:;base64,AAAA",
    "SCALAR",
    "VEC2",
    "VEC4",
    "MAT4",
    "\u{202e}",
    "",
    "2.0",
    "1.0",
    "3.0",
];

const GRAPHS: &[(&str, &str)] = &[
    (r#""children":[1]"#, r#""children":[1,1]"#),
    (r#""children":[1]"#, r#""children":[0]"#),
    (r#""children":[1]"#, r#""children":[1,0]"#),
    (r#""children":[1]"#, r#""children":[2]"#),
    (r#""children":[1]"#, r#""children":1"#),
    (r#""nodes":[0]"#, r#""nodes":[0,1]"#),
    (r#""nodes":[0]"#, r#""nodes":[1]"#),
    (r#""nodes":[0]"#, r#""nodes":[0,0]"#),
    (r#""mesh":0"#, r#""mesh":0,"children":[0]"#),
    (r#""scale":[1,1,1]"#, r#""scale":[1e30,1e30,1e30]"#),
    (
        r#""scale":[1,1,1]"#,
        r#""matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,0]"#,
    ),
    (r#""POSITION":0"#, r#""POSITION":0,"TEXCOORD_0":9"#),
    (r#""indices":2"#, r#""indices":0"#),
    (r#""mode":4"#, r#""mode":0"#),
    (r#""byteStride":12"#, r#""byteStride":4"#),
    (r#""count":3"#, r#""count":0"#),
    (r#""count":3"#, r#""count":4294967295"#),
    (
        r#"{"byteLength":80}"#,
        r#"{"byteLength":80,"uri":"%a\u2603.bin"}"#,
    ),
    (
        r#""type":"VEC3","min""#,
        r#""type":"VEC3","sparse":{"count":1,"indices":{"bufferView":2,"componentType":5123},"values":{"bufferView":9}},"min""#,
    ),
];

/// Applies one mutation to the JSON text or (`bytes`, after packing) to the container; returns
/// its description.
fn mutate_json(rng: &mut Rng, json: &mut String) -> String {
    let (numbers, strings) = tokens(json);
    match rng.below(6) {
        0 | 1 if !numbers.is_empty() => {
            let r = numbers[rng.below(numbers.len())].clone();
            let v = rng.pick(NUMBERS);
            let was = json[r.clone()].to_string();
            json.replace_range(r, v);
            format!("number {was} -> {v}")
        }
        2 if !strings.is_empty() => {
            let r = strings[rng.below(strings.len())].clone();
            let v = rng.pick(STRINGS);
            let was = json[r.clone()].to_string();
            json.replace_range(r, v);
            format!("string {was:?} -> {v:?}")
        }
        3 => {
            let (from, to) = GRAPHS[rng.below(GRAPHS.len())];
            *json = json.replacen(from, to, 1);
            format!("{from} -> {to}")
        }
        4 => {
            let at = rng.below(json.len());
            let at = (0..=at)
                .rev()
                .find(|&i| json.is_char_boundary(i))
                .unwrap_or(0);
            json.truncate(at);
            format!("JSON cut at {at}")
        }
        _ => {
            let at = rng.below(json.len());
            let at = (0..=at)
                .rev()
                .find(|&i| json.is_char_boundary(i))
                .unwrap_or(0);
            let c = rng.pick(&["{", "}", "[", "]", ",", ":", "\"", "-", "0", "\u{2603}"]);
            json.insert_str(at, c);
            format!("{c:?} inserted at {at}")
        }
    }
}

fn mutate_bytes(rng: &mut Rng, bytes: &mut Vec<u8>) -> String {
    match rng.below(3) {
        0 => {
            let at = rng.below(bytes.len());
            let bit = rng.below(8);
            bytes[at] ^= 1 << bit;
            format!("bit {bit} of byte {at} flipped")
        }
        1 => {
            let at = rng.below(bytes.len() / 4) * 4;
            let v: u32 = [
                0,
                1,
                3,
                36,
                0xFFFF_FFFF,
                0x8000_0000,
                bytes.len() as u32 + 4,
            ][rng.below(7)];
            bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
            format!("u32 at {at} -> {v}")
        }
        _ => {
            let at = rng.below(bytes.len());
            bytes.truncate(at);
            format!("file cut at {at}")
        }
    }
}

/// The liftoff preset with part 0 drawn by `dir/m.glb`.
fn load_with_mesh(dir: &std::path::Path) -> Result<scenario::Scenario, ScenarioError> {
    let (_, text) = scenario::read_source("liftoff").unwrap();
    let mut t: toml::Table = text.parse().unwrap();
    let parts = t["truck"].as_table_mut().unwrap()["parts"]
        .as_array_mut()
        .unwrap();
    parts[0]
        .as_table_mut()
        .unwrap()
        .insert("mesh".into(), "m.glb".into());
    let origin = dir.join("scn.toml");
    scenario::from_text(origin.to_str().unwrap(), &toml::to_string(&t).unwrap(), &[])
}

fn check_mesh(m: &TriangleMesh) -> Result<(), String> {
    let n = m.triangle_count();
    if n == 0 || n > MAX_TRIANGLES || !m.indices.len().is_multiple_of(3) {
        return Err(format!("accepted with {n} triangles"));
    }
    if let Some(i) = m.indices.iter().find(|&&i| i as usize >= m.vertices.len()) {
        return Err(format!("index {i} past {} vertices", m.vertices.len()));
    }
    for v in &m.vertices {
        let len = v.normal.iter().map(|c| c * c).sum::<f32>().sqrt();
        if !v.position.iter().all(|c| c.is_finite()) || !(len - 1.0).abs().lt(&1e-3) {
            return Err(format!("accepted a vertex {v:?}"));
        }
        if !v.rgb.iter().all(|c| (0.0..=1.0).contains(c)) {
            return Err(format!("accepted a colour {:?}", v.rgb));
        }
    }
    Ok(())
}

/// Every how many cases one goes through the scenario loader too (a case of the file loader
/// alone is some 0.1 ms, a scenario load some 10 ms in the debug profile).
const SCENARIO_EVERY: u64 = 6;

/// One case: `Ok(true)` accepted, `Ok(false)` refused as it should be.
fn run_case(seed: u64, dir: &std::path::Path) -> Result<bool, String> {
    let mut rng = Rng(seed);
    let mut json = BASE_JSON.to_string();
    let mut bytes_mutations = Vec::new();
    let mut log = Vec::new();
    for _ in 0..1 + rng.below(3) {
        if rng.below(4) == 0 {
            bytes_mutations.push(rng.next());
        } else {
            log.push(mutate_json(&mut rng, &mut json));
        }
    }
    let mut bytes = pack_glb(json.as_bytes(), &base_bin());
    for s in bytes_mutations {
        let mut r = Rng(s);
        log.push(mutate_bytes(&mut r, &mut bytes));
    }
    let fail = |m: String| format!("seed {seed} ({}): {m}", log.join("; "));
    let direct = std::panic::catch_unwind(|| gltf::from_bytes("m.glb", &bytes, None))
        .map_err(|_| fail("the loader panicked".into()))?;
    let e = match direct {
        Ok(m) => {
            check_mesh(&m).map_err(fail)?;
            None
        }
        Err(e) => {
            let e = e.to_string();
            if !e.starts_with("m.glb: ") || e.contains('\n') || e.len() > 600 {
                return Err(fail(format!(
                    "a message that does not name the file in one line: {e}"
                )));
            }
            Some(e)
        }
    };
    // Every few cases, the whole way: through the scenario loader.
    if !seed.is_multiple_of(SCENARIO_EVERY) {
        return Ok(e.is_none());
    }
    std::fs::write(dir.join("m.glb"), &bytes).unwrap();
    let loaded = std::panic::catch_unwind(|| load_with_mesh(dir))
        .map_err(|_| fail("the scenario loader panicked".into()))?;
    match (e, loaded) {
        (None, Ok(sc)) => {
            let placed = sc.video.part_meshes[0]
                .as_ref()
                .ok_or_else(|| fail("no mesh".into()))?;
            check_mesh(&placed.mesh).map_err(fail)?;
            Ok(true)
        }
        (Some(_), Err(ScenarioError::Invalid { issues, .. })) => {
            let [issue] = &issues[..] else {
                return Err(fail(format!("{} issues: {issues:?}", issues.len())));
            };
            let file = format!("{}: ", dir.join("m.glb").display());
            if issue.field != "truck.parts[0].mesh" || !issue.message.starts_with(&file) {
                return Err(fail(format!(
                    "refused at {}: {}",
                    issue.field, issue.message
                )));
            }
            Ok(false)
        }
        // The extent check refuses what the file loader accepts.
        (None, Err(ScenarioError::Invalid { issues, .. }))
            if issues.len() == 1 && issues[0].message.contains("beyond the box") =>
        {
            Ok(false)
        }
        (d, l) => Err(fail(format!(
            "the loader and the scenario disagree: {:?} / {:?}",
            d,
            l.map(|_| ()).map_err(|e| e.to_string())
        ))),
    }
}

#[test]
fn mutated_glbs_are_refused_at_the_mesh_field_or_load_sanely() {
    let dir = tempfile::tempdir().unwrap();
    if let Some(seed) = std::env::var("BOOMSIM_GLTF_MUTATION_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        println!("{:?}", run_case(seed, dir.path()));
        return;
    }
    let cases: u64 = std::env::var("BOOMSIM_GLTF_MUTATION_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let t0 = std::time::Instant::now();
    let mut accepted = 0;
    let mut failures = Vec::new();
    for seed in 0..cases {
        match run_case(0x617C_0000 + seed, dir.path()) {
            Ok(true) => accepted += 1,
            Ok(false) => {}
            Err(e) => failures.push(e),
        }
    }
    println!(
        "{cases} cases, {accepted} accepted, {:.2} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // The mutator reaches both sides: some cases still load, most do not.
    assert!(
        accepted > 0 && accepted < cases,
        "{accepted} of {cases} accepted"
    );
}

#[test]
fn the_base_glb_loads() {
    let m = gltf::from_bytes("m.glb", &pack_glb(BASE_JSON.as_bytes(), &base_bin()), None).unwrap();
    assert_eq!(m.triangle_count(), 1);
    check_mesh(&m).unwrap();
}
