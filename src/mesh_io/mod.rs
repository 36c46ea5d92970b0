//! Mesh files read into plain triangle data: the layer below both the scenario (which reads
//! and checks the files a scenario names, when it loads) and the scene (which places and draws
//! them). Neither reaches into the other for a mesh: the scenario hands the scene a
//! [`TriangleMesh`], and the scene turns it into its own [`crate::scene::Mesh`] when it places
//! it.
//!
//! - [`gltf`]: glTF 2.0 files (`.glb`, `.gltf`).

pub mod gltf;

/// One vertex of a mesh read from a file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshVertex {
    /// Position (m), in the truck's axes (x forwards, y left, z up).
    pub position: [f32; 3],
    /// Unit normal, outwards.
    pub normal: [f32; 3],
    /// Linear RGB albedo, each 0 to 1.
    pub rgb: [f32; 3],
}

/// An indexed triangle list read from a file, not yet placed in the scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriangleMesh {
    /// The vertices.
    pub vertices: Vec<MeshVertex>,
    /// Three indices into `vertices` per triangle.
    pub indices: Vec<u32>,
}

impl TriangleMesh {
    /// Triangles in the mesh.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The smallest and largest coordinate on each axis over the vertices (m); `None` for a
    /// mesh without vertices.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = self.vertices.first()?.position;
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| {
            let p = v.position;
            (
                [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
            )
        }))
    }

    fn push_vertex(&mut self, position: glam::Vec3, normal: glam::Vec3, rgb: [f32; 3]) -> u32 {
        let i = self.vertices.len() as u32;
        self.vertices.push(MeshVertex {
            position: position.to_array(),
            normal: normal.to_array(),
            rgb,
        });
        i
    }
}
