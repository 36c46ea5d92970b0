//! Bytes in, a mesh or an error out, never a panic: the glTF loader (the GLB container, the
//! JSON's indices and node graph checked before the gltf crate sees them, accessors, buffers,
//! `data:` URIs; external buffers are refused, there is no folder). An accepted mesh must have
//! triangles, indices inside its vertices and finite positions. Run with
//! `cargo +nightly fuzz run gltf_load` from the repository root (docs/scenario.md).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match boomsim::mesh_io::gltf::from_bytes("fuzz.glb", data, None) {
        Ok(m) => {
            assert!(m.triangle_count() > 0);
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
            assert!(m
                .vertices
                .iter()
                .all(|v| v.position.iter().chain(&v.normal).all(|c| c.is_finite())));
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.glb: ")),
    }
});
