//! Bytes in, a shard or an error naming the file out, never a panic: the sweep's and the
//! uncertainty study's shard parsers (JSON, format tag, internal consistency), and for an
//! accepted file the report a merge would write (the sweep's summary and maps, the
//! uncertainty summary). Run with `cargo +nightly fuzz run shard_load` from the repository
//! root (docs/cluster.md).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz-shard.json");
    match boomsim::sweep::report::ShardFile::parse(path, data) {
        Ok(f) => {
            let s = boomsim::sweep::report::summary(&f, Vec::new());
            assert!(s.poses_total == f.accum.poses_total);
            let _ = boomsim::sweep::report::maps(&f);
            let _ = boomsim::sweep::report::front_rows(&f);
        }
        Err(e) => assert!(e.to_string().contains("fuzz-shard.json"), "{e}"),
    }
    match boomsim::uncertainty::files::parse_state("fuzz-shard.json", data) {
        Ok(s) => {
            let merged = boomsim::uncertainty::StudyState::merge(&[("fuzz-shard.json".into(), s)]);
            if let Ok(m) = merged {
                let _ = boomsim::uncertainty::report::summarise(&m, 0.01);
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz-shard.json"), "{e}"),
    }
});
