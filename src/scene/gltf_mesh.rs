//! User meshes: a glTF 2.0 file (`.glb`, or `.gltf` with its buffers embedded as `data:` URIs
//! or in files beside it) read into the crate's [`Mesh`], for a part or link that names one
//! (`mesh = "file.glb"`, `docs/scenario.md`). Only what the scene draws is read: triangle
//! positions, normals (computed per face when the file has none) and each primitive's base
//! colour factor (linear RGB, as glTF stores it). Textures, skins, animations, cameras and
//! lights are ignored.
//!
//! Axes: glTF is +Y up, +Z forward, +X to the asset's left; the truck frame is x forwards, y to
//! the left, z up. A glTF point `(x, y, z)` is therefore the truck-frame point `(z, x, y)` (a
//! rotation, not a mirror), before the scenario's `mesh_transform` is applied.
//!
//! Bounded: files over `MAX_FILE_BYTES` (the file and each external buffer) and meshes over
//! [`MAX_TRIANGLES`] triangles are refused, as are files that do not parse, primitives whose
//! indices point past their vertices, non-finite positions and files with no triangles at all.
//! Errors name the file; the scenario loader adds the field.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat4, Vec3};

use super::mesh::{Layer, Material, Mesh};

/// Largest glTF file, and largest external buffer, read (bytes): 64 MiB.
pub(crate) const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Most triangles one user mesh may have: a detailed truck model is some 10^5.
pub const MAX_TRIANGLES: usize = 500_000;

/// Deepest node hierarchy walked (a deeper one is taken as malformed).
const MAX_NODE_DEPTH: usize = 64;

/// Colour of primitives without a material (the glTF default is white; a light grey reads
/// better under the sun).
const DEFAULT_RGB: [f32; 3] = [0.8, 0.8, 0.8];

/// Why a glTF file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum GltfMeshError {
    /// The file (or a buffer it names) could not be read.
    #[error("{file}: cannot read: {error}")]
    Io {
        /// The path as written.
        file: String,
        /// The system's reason.
        error: std::io::Error,
    },
    /// A folder, device or other non-regular file.
    #[error("{file}: is {what}; a mesh must be a regular .glb or .gltf file")]
    NotAFile {
        /// The path as written.
        file: String,
        /// What it is instead (`a directory`, ...).
        what: String,
    },
    /// Larger than 64 MiB.
    #[error("{file}: is {len} bytes, more than the {MAX_FILE_BYTES} bytes (64 MiB) a mesh file may have")]
    TooLarge {
        /// The path as written.
        file: String,
        /// Its size in bytes, as text.
        len: String,
    },
    /// Not glTF 2.0, or a buffer, accessor or index out of range.
    #[error("{file}: not a valid glTF 2.0 file: {message}")]
    Malformed {
        /// The path as written.
        file: String,
        /// The parser's or the check's reason.
        message: String,
    },
    /// More than 500 000 triangles.
    #[error("{file}: has {count} triangles, more than the {MAX_TRIANGLES} a mesh may have")]
    TooManyTriangles {
        /// The path as written.
        file: String,
        /// Triangles in the file.
        count: usize,
    },
    /// No triangle-list primitive.
    #[error("{file}: has no triangles to draw (only triangle-list primitives are read)")]
    Empty {
        /// The path as written.
        file: String,
    },
}

/// Reads a `.glb` / `.gltf` file into a mesh in the truck's axes (see the module docs).
pub fn load(path: &Path) -> Result<Mesh, GltfMeshError> {
    let file = path.display().to_string();
    let bytes = read_bounded(path, &file)?;
    from_bytes(&file, &bytes, path.parent())
}

fn read_bounded(path: &Path, file: &str) -> Result<Vec<u8>, GltfMeshError> {
    crate::input::read_capped(path, MAX_FILE_BYTES).map_err(|e| match e {
        crate::input::ReadError::Io { source, .. } => GltfMeshError::Io {
            file: file.to_string(),
            error: source,
        },
        crate::input::ReadError::NotAFile { what, .. } => GltfMeshError::NotAFile {
            file: file.to_string(),
            what: what.to_string(),
        },
        crate::input::ReadError::TooLarge { len, .. } => GltfMeshError::TooLarge {
            file: file.to_string(),
            len: if len > MAX_FILE_BYTES + 1 {
                len.to_string()
            } else {
                format!("over {MAX_FILE_BYTES}")
            },
        },
    })
}

/// Parses glTF bytes (binary or JSON); `file` names them in errors, `base_dir` is where
/// external buffers are looked for (`None`: external buffers are refused).
pub fn from_bytes(
    file: &str,
    bytes: &[u8],
    base_dir: Option<&Path>,
) -> Result<Mesh, GltfMeshError> {
    let malformed = |message: String| GltfMeshError::Malformed {
        file: file.to_string(),
        message,
    };
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(GltfMeshError::TooLarge {
            file: file.to_string(),
            len: bytes.len().to_string(),
        });
    }
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| malformed(e.to_string()))?;
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in gltf.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| malformed(format!("buffer {} has no BIN chunk", b.index())))?,
            gltf::buffer::Source::Uri(uri) => buffer_from_uri(file, uri, base_dir)?,
        };
        if data.len() < b.length() {
            return Err(malformed(format!(
                "buffer {} has {} bytes, fewer than its byteLength {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    let mut mesh = Mesh::new(Layer::Solid);
    // glTF (x, y, z) -> truck (z, x, y).
    let axes = Mat4::from_cols_array_2d(&[
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    let mut w = Walk {
        file,
        buffers: &buffers,
        mesh: &mut mesh,
        triangles: 0,
    };
    match scene {
        Some(s) => {
            for n in s.nodes() {
                w.node(&n, axes, 0)?;
            }
        }
        // No scene: every mesh once, untransformed.
        None => {
            for m in gltf.meshes() {
                w.mesh(&m, axes)?;
            }
        }
    }
    if mesh.indices.is_empty() {
        return Err(GltfMeshError::Empty {
            file: file.to_string(),
        });
    }
    Ok(mesh)
}

fn buffer_from_uri(
    file: &str,
    uri: &str,
    base_dir: Option<&Path>,
) -> Result<Vec<u8>, GltfMeshError> {
    let malformed = |message: String| GltfMeshError::Malformed {
        file: file.to_string(),
        message,
    };
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((_, data)) = rest.split_once(";base64,") else {
            return Err(malformed("a data: URI buffer must be base64".into()));
        };
        if data.len() as u64 > MAX_FILE_BYTES / 3 * 4 + 4 {
            return Err(GltfMeshError::TooLarge {
                file: file.to_string(),
                len: format!("over {MAX_FILE_BYTES} (an embedded buffer)"),
            });
        }
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| malformed(format!("bad base64 in a data: URI buffer ({e})")));
    }
    let Some(dir) = base_dir else {
        return Err(malformed(format!(
            "external buffer `{uri}` cannot be read here"
        )));
    };
    let rel = PathBuf::from(urlencoding_decode(uri));
    if rel.is_absolute()
        || rel
            .components()
            .any(|c| c == std::path::Component::ParentDir)
    {
        return Err(malformed(format!(
            "external buffer `{uri}` must be a file beside the glTF file"
        )));
    }
    let path = dir.join(rel);
    read_bounded(&path, &path.display().to_string())
}

/// `%20` and friends in a relative URI.
fn urlencoding_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let Ok(v) = u8::from_str_radix(&uri[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Whether the reader can read `a` without panicking: a plain (not sparse) accessor of at
/// least one element, of the type its use needs, inside its buffer view and buffer.
fn check_accessor(a: &gltf::Accessor<'_>, what: &str, buffers: &[Vec<u8>]) -> Result<(), String> {
    use gltf::accessor::{DataType, Dimensions};
    let name = format!("accessor {} ({what})", a.index());
    if a.sparse().is_some() {
        return Err(format!("{name} is sparse; sparse accessors are not read"));
    }
    let ok_type = match what {
        "indices" => {
            a.dimensions() == Dimensions::Scalar
                && matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
        }
        _ => a.dimensions() == Dimensions::Vec3 && a.data_type() == DataType::F32,
    };
    if !ok_type || a.normalized() {
        return Err(format!(
            "{name} has type {:?} {:?}{}; expected {}",
            a.dimensions(),
            a.data_type(),
            if a.normalized() { " normalized" } else { "" },
            if what == "indices" {
                "SCALAR of unsigned bytes, shorts or ints"
            } else {
                "VEC3 of floats"
            }
        ));
    }
    let count = a.count();
    // No upper bound here: the element count is bounded by the buffer (the end check below),
    // the triangles by MAX_TRIANGLES.
    if count == 0 {
        return Err(format!("{name} has no elements"));
    }
    let Some(view) = a.view() else {
        return Err(format!("{name} has no buffer view"));
    };
    let size = a.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "{name}: byteStride {stride} is less than its element size {size}"
        ));
    }
    let end = stride
        .checked_mul(count - 1)
        .and_then(|v| v.checked_add(size))
        .and_then(|v| v.checked_add(a.offset()));
    if end.is_none_or(|e| e > view.length()) {
        return Err(format!("{name} reaches past its buffer view"));
    }
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, Vec::len);
    if view
        .offset()
        .checked_add(view.length())
        .is_none_or(|e| e > buffer_len)
    {
        return Err(format!(
            "buffer view {} reaches past its buffer",
            view.index()
        ));
    }
    Ok(())
}

struct Walk<'a> {
    file: &'a str,
    buffers: &'a [Vec<u8>],
    mesh: &'a mut Mesh,
    triangles: usize,
}

impl Walk<'_> {
    fn malformed(&self, message: String) -> GltfMeshError {
        GltfMeshError::Malformed {
            file: self.file.to_string(),
            message,
        }
    }

    fn node(
        &mut self,
        n: &gltf::Node<'_>,
        parent: Mat4,
        depth: usize,
    ) -> Result<(), GltfMeshError> {
        if depth > MAX_NODE_DEPTH {
            return Err(self.malformed(format!(
                "node hierarchy deeper than {MAX_NODE_DEPTH} (a cycle?)"
            )));
        }
        let local = Mat4::from_cols_array_2d(&n.transform().matrix());
        let m = parent * local;
        if !m.is_finite() {
            return Err(self.malformed(format!("node {} has a non-finite transform", n.index())));
        }
        if let Some(mesh) = n.mesh() {
            self.mesh(&mesh, m)?;
        }
        for c in n.children() {
            self.node(&c, m, depth + 1)?;
        }
        Ok(())
    }

    fn mesh(&mut self, mesh: &gltf::Mesh<'_>, m: Mat4) -> Result<(), GltfMeshError> {
        let normal_m = m.inverse().transpose();
        let mirrored = m.determinant() < 0.0;
        for p in mesh.primitives() {
            if p.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            // The reader trusts accessor counts, strides and types (it panics or misreads
            // otherwise): each accessor read is checked first.
            for (what, a) in [
                ("POSITION", p.get(&gltf::Semantic::Positions)),
                ("NORMAL", p.get(&gltf::Semantic::Normals)),
                ("indices", p.indices()),
            ] {
                if let Some(a) = a {
                    check_accessor(&a, what, self.buffers)
                        .map_err(|m| self.malformed(format!("mesh {}: {m}", mesh.index())))?;
                }
            }
            let buffers = self.buffers;
            let reader = p.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let Some(positions) = reader.read_positions() else {
                return Err(self.malformed(format!(
                    "mesh {} has a triangle primitive without POSITION",
                    mesh.index()
                )));
            };
            let positions: Vec<Vec3> = positions.map(Vec3::from).collect();
            if positions.iter().any(|v| !v.is_finite()) {
                return Err(
                    self.malformed(format!("mesh {} has a non-finite position", mesh.index()))
                );
            }
            let mut indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            indices.truncate(indices.len() / 3 * 3);
            if let Some(bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(self.malformed(format!(
                    "mesh {} has index {bad} past its {} vertices",
                    mesh.index(),
                    positions.len()
                )));
            }
            self.triangles += indices.len() / 3;
            if self.triangles > MAX_TRIANGLES {
                return Err(GltfMeshError::TooManyTriangles {
                    file: self.file.to_string(),
                    count: self.triangles,
                });
            }
            let normals: Option<Vec<Vec3>> = reader
                .read_normals()
                .map(|n| n.map(Vec3::from).collect())
                .filter(|n: &Vec<Vec3>| {
                    n.len() == positions.len() && n.iter().all(|v| v.is_finite())
                });
            let f = p.material().pbr_metallic_roughness().base_color_factor();
            let rgb = if p.material().index().is_some() {
                [f[0], f[1], f[2]].map(|c| {
                    if c.is_finite() {
                        c.clamp(0.0, 1.0)
                    } else {
                        0.8
                    }
                })
            } else {
                DEFAULT_RGB
            };
            let world: Vec<Vec3> = positions.iter().map(|&v| m.transform_point3(v)).collect();
            match normals {
                Some(ns) => {
                    let base = self.mesh.vertices.len() as u32;
                    for (v, n) in world.iter().zip(&ns) {
                        let n = normal_m.transform_vector3(*n).normalize_or(Vec3::Z);
                        self.mesh.push_vertex(*v, n, rgb, Material::Lit);
                    }
                    for t in indices.chunks_exact(3) {
                        let t = if mirrored {
                            [t[0], t[2], t[1]]
                        } else {
                            [t[0], t[1], t[2]]
                        };
                        self.mesh.indices.extend(t.map(|i| base + i));
                    }
                }
                // Flat shading: each triangle its own three vertices and its face normal.
                None => {
                    for t in indices.chunks_exact(3) {
                        let mut c = [
                            world[t[0] as usize],
                            world[t[1] as usize],
                            world[t[2] as usize],
                        ];
                        if mirrored {
                            c.swap(1, 2);
                        }
                        let n = (c[1] - c[0]).cross(c[2] - c[0]).normalize_or(Vec3::Z);
                        for v in c {
                            let i = self.mesh.push_vertex(v, n, rgb, Material::Lit);
                            self.mesh.indices.push(i);
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// Appends `src` to `dst`, placed by `world_from_local` (normals turned with it; a mirroring
/// transform flips the winding so that faces stay outward).
pub(crate) fn append_placed(dst: &mut Mesh, src: &Mesh, world_from_local: glam::Affine3A) {
    let m = Mat4::from(world_from_local);
    let normal_m = m.inverse().transpose();
    let mirrored = m.determinant() < 0.0;
    let base = dst.vertices.len() as u32;
    dst.vertices.extend(src.vertices.iter().map(|v| {
        let mut v = *v;
        v.position = m.transform_point3(Vec3::from(v.position)).to_array();
        v.normal = normal_m
            .transform_vector3(Vec3::from(v.normal))
            .normalize_or(Vec3::Z)
            .to_array();
        v
    }));
    for t in src.indices.chunks_exact(3) {
        let t = if mirrored {
            [t[0], t[2], t[1]]
        } else {
            [t[0], t[1], t[2]]
        };
        dst.indices.extend(t.map(|i| base + i));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placed_meshes_move_and_keep_their_faces_outward() {
        let mut src = Mesh::new(Layer::Solid);
        for p in [Vec3::ZERO, Vec3::X, Vec3::Y] {
            src.push_vertex(p, Vec3::Z, [1.0; 3], Material::Lit);
        }
        src.indices.extend([0, 1, 2]);
        let mut dst = Mesh::new(Layer::Solid);
        append_placed(&mut dst, &src, glam::Affine3A::from_translation(Vec3::Z));
        append_placed(
            &mut dst,
            &src,
            glam::Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0)),
        );
        assert_eq!(dst.vertices[0].position, [0.0, 0.0, 1.0]);
        assert_eq!(&dst.indices[..3], &[0, 1, 2]);
        // Mirrored in z: the normal points down and the winding is flipped to match.
        assert_eq!(dst.vertices[3].normal, [0.0, 0.0, -1.0]);
        assert_eq!(&dst.indices[3..], &[3, 5, 4]);
    }

    #[test]
    fn percent_escapes_are_decoded() {
        assert_eq!(urlencoding_decode("a%20b.bin"), "a b.bin");
        assert_eq!(urlencoding_decode("plain.bin"), "plain.bin");
        assert_eq!(urlencoding_decode("bad%2"), "bad%2");
    }

    #[test]
    fn garbage_is_malformed_not_a_panic() {
        let e = from_bytes("x.glb", b"glTF\x02\0\0\0garbage", None).unwrap_err();
        assert!(matches!(e, GltfMeshError::Malformed { .. }), "{e}");
        assert!(e.to_string().starts_with("x.glb: "), "{e}");
    }
}
