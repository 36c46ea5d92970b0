//! glTF 2.0 files (`.glb`, or `.gltf` with its buffers embedded as `data:` URIs or in files
//! beside it) read into a [`TriangleMesh`], for a part or link that names one
//! (`mesh = "file.glb"`, `docs/scenario.md`). Only what the scene draws is read: triangle
//! positions, normals (computed per face when the file has none) and each primitive's base
//! colour factor (linear RGB, as glTF stores it). Textures, skins, animations, cameras and
//! lights are ignored.
//!
//! Axes: glTF is +Y up, +Z forward, +X to the asset's left; the truck frame is x forwards, y to
//! the left, z up. A glTF point `(x, y, z)` is therefore the truck-frame point `(z, x, y)` (a
//! rotation, not a mirror), before the scenario's `mesh_transform` is applied.
//!
//! Checked before the `gltf` crate sees the document (its validator and reader trust some of
//! what they read): every index a read object names (scene, node, mesh, accessor, buffer view,
//! buffer, material, texture, image, sampler, skin, camera, animation sampler) against the
//! length of the array it names, with the JSON path of the field, the index and the count; and
//! the node graph: a node is the child of one node at most, and a scene lists only root nodes,
//! so that the walk is a tree and visits each node once (a part mesh has no use for instanced
//! subtrees; a graph that shares them, 2^40 paths in 2 KB, is refused, naming the node).
//!
//! Bounded: files over `MAX_FILE_BYTES` (the file and each external buffer), buffers over
//! `MAX_BUFFERS_BYTES` together, meshes over [`MAX_TRIANGLES`] triangles, over 100 000
//! primitives or 2 million vertices read (a mesh instanced by many nodes is read once per
//! node, each counted) and node hierarchies deeper than 64 are refused, as are files
//! that do not parse, primitives whose indices point past their vertices, non-finite positions
//! (in the file or once moved by the node transforms), buffer URIs with a malformed `%` escape
//! and files with no triangles at all. Errors name the file; the scenario loader adds the field.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat4, Vec3};

use serde_json::Value;

use super::TriangleMesh;

/// Largest glTF file, and largest external buffer, read (bytes): 64 MiB.
pub(crate) const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Most bytes the buffers of one file may declare together (`byteLength`; a file may name one
/// external buffer of `MAX_FILE_BYTES` many times): 256 MiB.
pub(crate) const MAX_BUFFERS_BYTES: u64 = 4 * MAX_FILE_BYTES;

/// Most triangles one user mesh may have: a detailed truck model is some 10^5.
pub const MAX_TRIANGLES: usize = 500_000;

/// Most primitives read, each instance (a node naming the mesh) counted: a detailed model has
/// some thousands.
const MAX_PRIMITIVES: usize = 100_000;

/// Most vertices read, each instance counted: four per triangle allowed (a plain list of the
/// most triangles has three per triangle, and is refused for its triangles).
const MAX_VERTICES: usize = 4 * MAX_TRIANGLES;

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
    /// Buffers declaring more than 256 MiB together.
    #[error(
        "{file}: its buffers declare {total} bytes together (byteLength), more than the \
         {MAX_BUFFERS_BYTES} (256 MiB) a mesh may read"
    )]
    BuffersTooLarge {
        /// The path as written.
        file: String,
        /// The sum of the buffers' `byteLength`.
        total: u64,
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
pub fn load(path: &Path) -> Result<TriangleMesh, GltfMeshError> {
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
) -> Result<TriangleMesh, GltfMeshError> {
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
    // The JSON is checked first: the gltf crate's validator indexes some arrays unchecked
    // (a POSITION past the accessors panics in it), and its reader walks shared subtrees once
    // per path.
    let json: std::borrow::Cow<'_, [u8]> = if bytes.starts_with(b"glTF") {
        // The gltf crate subtracts the header's size from the length it states unchecked.
        let stated = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        if let Some(n) = stated.filter(|&n| n < 12) {
            return Err(malformed(format!(
                "the GLB header states a length of {n} bytes, less than the header's 12"
            )));
        }
        ::gltf::Glb::from_slice(bytes)
            .map_err(|e| malformed(e.to_string()))?
            .json
    } else {
        bytes.into()
    };
    let root: Value = serde_json::from_slice(&json).map_err(|e| malformed(format!("JSON: {e}")))?;
    check_document(&root).map_err(malformed)?;
    let mut gltf = ::gltf::Gltf::from_slice(bytes).map_err(|e| malformed(gltf_error(&e)))?;
    let mut blob = gltf.blob.take();
    let declared: u64 = gltf.buffers().map(|b| b.length() as u64).sum();
    if declared > MAX_BUFFERS_BYTES {
        return Err(GltfMeshError::BuffersTooLarge {
            file: file.to_string(),
            total: declared,
        });
    }
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in gltf.buffers() {
        let data = match b.source() {
            // The glTF spec: only the first buffer may be the GLB's BIN chunk (read once: a
            // hundred buffers without a URI would otherwise copy it a hundred times).
            ::gltf::buffer::Source::Bin if b.index() == 0 => blob.take().ok_or_else(|| {
                malformed("buffers[0] has no uri and the file no BIN chunk".into())
            })?,
            ::gltf::buffer::Source::Bin => {
                return Err(malformed(format!(
                    "buffers[{}] has no uri; only buffers[0] may be a GLB's BIN chunk",
                    b.index()
                )))
            }
            ::gltf::buffer::Source::Uri(uri) => buffer_from_uri(file, b.index(), uri, base_dir)?,
        };

        if data.len() < b.length() {
            return Err(malformed(format!(
                "buffer {} has {} bytes, fewer than its byteLength {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        // Only `byteLength` bytes are the buffer's: what is kept stays within the sum above.
        let mut data = data;
        data.truncate(b.length());
        data.shrink_to_fit();
        buffers.push(data);
    }
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    let mut mesh = TriangleMesh::default();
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
        primitives: 0,
        vertices: 0,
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

/// The arrays of a glTF document that objects name by index, with the word for one element.
const COLLECTIONS: [(&str, &str); 13] = [
    ("accessors", "accessor"),
    ("animations", "animation"),
    ("bufferViews", "buffer view"),
    ("buffers", "buffer"),
    ("cameras", "camera"),
    ("images", "image"),
    ("materials", "material"),
    ("meshes", "mesh"),
    ("nodes", "node"),
    ("samplers", "sampler"),
    ("scenes", "scene"),
    ("skins", "skin"),
    ("textures", "texture"),
];

/// The top-level JSON object, with what the index checks need of it.
struct Doc<'a> {
    root: &'a serde_json::Map<String, Value>,
}

impl<'a> Doc<'a> {
    /// The elements of a top-level array (none when it is absent).
    fn items(&self, key: &str) -> &'a [Value] {
        self.root
            .get(key)
            .and_then(Value::as_array)
            .map_or(&[], Vec::as_slice)
    }
}

/// `v` as an index into `target` (a key of [`COLLECTIONS`] or an inner array of `len`
/// elements), at the JSON path `field`.
fn index_into(v: &Value, field: &str, target: &str, len: usize) -> Result<usize, String> {
    let Some(i) = v.as_u64() else {
        let shown = v.to_string();
        let shown = if shown.chars().count() > 40 {
            format!("{}...", shown.chars().take(40).collect::<String>())
        } else {
            shown
        };
        return Err(format!(
            "`{field}` must be an index (a whole number from 0), got {shown}"
        ));
    };
    let word = COLLECTIONS
        .iter()
        .find(|(k, _)| *k == target)
        .map_or(target, |(_, w)| *w);
    if i >= len as u64 {
        let has = match len {
            0 => format!("the file has no {target}"),
            1 => format!("the file has 1 {word} (index 0)"),
            n => format!("the file has {n} {target} (0 to {})", n - 1),
        };
        return Err(format!("`{field}` names {word} {i}, but {has}"));
    }
    Ok(i as usize)
}

/// Checks the index at `obj[key]`, if there is one.
fn opt_index(
    doc: &Doc<'_>,
    obj: &Value,
    path: &str,
    key: &str,
    target: &str,
) -> Result<Option<usize>, String> {
    match obj.get(key) {
        None => Ok(None),
        Some(v) => {
            index_into(v, &format!("{path}.{key}"), target, doc.items(target).len()).map(Some)
        }
    }
}

/// The elements of the array at `obj[key]` (none when it is absent; refused when it is not an
/// array).
fn inner_array<'v>(obj: &'v Value, path: &str, key: &str) -> Result<&'v [Value], String> {
    match obj.get(key) {
        None => Ok(&[]),
        Some(Value::Array(a)) => Ok(a),
        Some(_) => Err(format!("`{path}.{key}` must be an array")),
    }
}

/// Every index the document's objects name, and the node graph (see the module docs).
fn check_document(root: &Value) -> Result<(), String> {
    let Some(obj) = root.as_object() else {
        return Err("the JSON is not an object".into());
    };
    for (key, _) in COLLECTIONS {
        if obj.get(key).is_some_and(|v| !v.is_array()) {
            return Err(format!("`{key}` must be an array"));
        }
    }
    let doc = Doc { root: obj };
    let len = |key: &str| doc.items(key).len();
    let each = |key: &'static str| {
        doc.items(key)
            .iter()
            .enumerate()
            .map(move |(i, v)| (format!("{key}[{i}]"), v))
    };
    if let Some(v) = obj.get("scene") {
        index_into(v, "scene", "scenes", len("scenes"))?;
    }
    // Nodes: their references, and one parent each.
    let mut parent: Vec<Option<usize>> = vec![None; len("nodes")];
    for (i, (path, n)) in each("nodes").enumerate() {
        opt_index(&doc, n, &path, "mesh", "meshes")?;
        opt_index(&doc, n, &path, "camera", "cameras")?;
        opt_index(&doc, n, &path, "skin", "skins")?;
        for (k, c) in inner_array(n, &path, "children")?.iter().enumerate() {
            let field = format!("{path}.children[{k}]");
            let c = index_into(c, &field, "nodes", len("nodes"))?;
            if c == i {
                return Err(format!("`{field}` names node {i} itself (a cycle)"));
            }
            if let Some(p) = parent[c] {
                return Err(format!(
                    "`{field}` names node {c}, which is already a child of node {p}; a node \
                     may have one parent only (shared subtrees are not read)"
                ));
            }
            parent[c] = Some(i);
        }
    }
    for (path, s) in each("scenes") {
        let mut listed = std::collections::HashSet::new();
        for (k, r) in inner_array(s, &path, "nodes")?.iter().enumerate() {
            let field = format!("{path}.nodes[{k}]");
            let r = index_into(r, &field, "nodes", len("nodes"))?;
            if let Some(p) = parent[r] {
                return Err(format!(
                    "`{field}` names node {r}, which is a child of node {p}; a scene lists \
                     root nodes only"
                ));
            }
            if !listed.insert(r) {
                return Err(format!("`{field}` names node {r} a second time"));
            }
        }
    }
    for (path, m) in each("meshes") {
        for (k, p) in inner_array(m, &path, "primitives")?.iter().enumerate() {
            let path = format!("{path}.primitives[{k}]");
            if let Some(attrs) = p.get("attributes") {
                let Some(attrs) = attrs.as_object() else {
                    return Err(format!("`{path}.attributes` must be an object"));
                };
                for (name, a) in attrs {
                    index_into(
                        a,
                        &format!("{path}.attributes.{name}"),
                        "accessors",
                        len("accessors"),
                    )?;
                }
            }
            opt_index(&doc, p, &path, "indices", "accessors")?;
            opt_index(&doc, p, &path, "material", "materials")?;
            for (t, target) in inner_array(p, &path, "targets")?.iter().enumerate() {
                let Some(target) = target.as_object() else {
                    return Err(format!("`{path}.targets[{t}]` must be an object"));
                };
                for (name, a) in target {
                    index_into(
                        a,
                        &format!("{path}.targets[{t}].{name}"),
                        "accessors",
                        len("accessors"),
                    )?;
                }
            }
        }
    }
    for (path, a) in each("accessors") {
        opt_index(&doc, a, &path, "bufferView", "bufferViews")?;
        if let Some(sparse) = a.get("sparse") {
            for part in ["indices", "values"] {
                if let Some(p) = sparse.get(part) {
                    opt_index(
                        &doc,
                        p,
                        &format!("{path}.sparse.{part}"),
                        "bufferView",
                        "bufferViews",
                    )?;
                }
            }
        }
    }
    for (path, v) in each("bufferViews") {
        opt_index(&doc, v, &path, "buffer", "buffers")?;
    }
    for (path, m) in each("materials") {
        if let Some(pbr) = m.get("pbrMetallicRoughness") {
            for key in ["baseColorTexture", "metallicRoughnessTexture"] {
                if let Some(t) = pbr.get(key) {
                    let at = format!("{path}.pbrMetallicRoughness.{key}");
                    opt_index(&doc, t, &at, "index", "textures")?;
                }
            }
        }
        for key in ["normalTexture", "occlusionTexture", "emissiveTexture"] {
            if let Some(t) = m.get(key) {
                opt_index(&doc, t, &format!("{path}.{key}"), "index", "textures")?;
            }
        }
    }
    for (path, t) in each("textures") {
        opt_index(&doc, t, &path, "source", "images")?;
        opt_index(&doc, t, &path, "sampler", "samplers")?;
    }
    for (path, i) in each("images") {
        opt_index(&doc, i, &path, "bufferView", "bufferViews")?;
    }
    for (path, s) in each("skins") {
        opt_index(&doc, s, &path, "inverseBindMatrices", "accessors")?;
        opt_index(&doc, s, &path, "skeleton", "nodes")?;
        for (k, j) in inner_array(s, &path, "joints")?.iter().enumerate() {
            index_into(j, &format!("{path}.joints[{k}]"), "nodes", len("nodes"))?;
        }
    }
    for (path, a) in each("animations") {
        let samplers = inner_array(a, &path, "samplers")?;
        for (k, s) in samplers.iter().enumerate() {
            let at = format!("{path}.samplers[{k}]");
            opt_index(&doc, s, &at, "input", "accessors")?;
            opt_index(&doc, s, &at, "output", "accessors")?;
        }
        for (k, c) in inner_array(a, &path, "channels")?.iter().enumerate() {
            let at = format!("{path}.channels[{k}]");
            if let Some(v) = c.get("sampler") {
                index_into(
                    v,
                    &format!("{at}.sampler"),
                    &format!("{path}.samplers"),
                    samplers.len(),
                )?;
            }
            if let Some(t) = c.get("target") {
                opt_index(&doc, t, &format!("{at}.target"), "node", "nodes")?;
            }
        }
    }
    Ok(())
}

/// The gltf crate's error in one line: of a validation's list of faults, the first three.
fn gltf_error(e: &::gltf::Error) -> String {
    match e {
        ::gltf::Error::Validation(faults) if faults.len() > 3 => {
            let first: Vec<String> = faults[..3]
                .iter()
                .map(|(path, fault)| format!("{path}: {fault}"))
                .collect();
            format!(
                "invalid glTF: {}; and {} more",
                first.join("; "),
                faults.len() - 3
            )
        }
        e => e.to_string().replace('\n', " "),
    }
}

fn buffer_from_uri(
    file: &str,
    index: usize,
    uri: &str,
    base_dir: Option<&Path>,
) -> Result<Vec<u8>, GltfMeshError> {
    let malformed = |message: String| GltfMeshError::Malformed {
        file: file.to_string(),
        message,
    };
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((_, data)) = rest.split_once(";base64,") else {
            return Err(malformed(format!(
                "buffers[{index}].uri: a data: URI buffer must be base64"
            )));
        };
        if data.len() as u64 > MAX_FILE_BYTES / 3 * 4 + 4 {
            return Err(GltfMeshError::TooLarge {
                file: file.to_string(),
                len: format!("over {MAX_FILE_BYTES} (an embedded buffer)"),
            });
        }
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| {
                malformed(format!(
                    "buffers[{index}].uri: bad base64 in a data: URI buffer ({e})"
                ))
            });
    }
    let Some(dir) = base_dir else {
        return Err(malformed(format!(
            "buffers[{index}].uri: external buffer {} cannot be read here",
            quoted(uri)
        )));
    };
    let rel = PathBuf::from(
        percent_decode(uri)
            .map_err(|m| malformed(format!("buffers[{index}].uri {}: {m}", quoted(uri))))?,
    );
    if rel.is_absolute()
        || rel
            .components()
            .any(|c| c == std::path::Component::ParentDir)
    {
        return Err(malformed(format!(
            "buffers[{index}].uri: external buffer {} must be a file beside the glTF file",
            quoted(uri)
        )));
    }
    let path = dir.join(rel);
    read_bounded(&path, &path.display().to_string())
}

/// A URI as a quoted string for a message, cut to 80 characters.
fn quoted(uri: &str) -> String {
    if uri.chars().count() > 80 {
        format!("{:?}...", uri.chars().take(80).collect::<String>())
    } else {
        format!("{uri:?}")
    }
}

/// `%20` and friends in a relative URI, decoded byte by byte (an escape is `%` and two hex
/// digits; the bytes decoded must be UTF-8). A `%` without two hex digits after it is refused,
/// naming its byte offset.
fn percent_decode(uri: &str) -> Result<String, String> {
    let b = uri.as_bytes();
    let hex = |i: usize| b.get(i).and_then(|&c| char::from(c).to_digit(16));
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let (Some(hi), Some(lo)) = (hex(i + 1), hex(i + 2)) else {
                return Err(format!(
                    "the `%` at byte {i} is not followed by two hex digits (write a `%` as %25)"
                ));
            };
            out.push((hi * 16 + lo) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "its % escapes decode to bytes that are not UTF-8".into())
}

/// Whether the reader can read `a` without panicking: a plain (not sparse) accessor of at
/// least one element, of the type its use needs, inside its buffer view and buffer.
fn check_accessor(a: &::gltf::Accessor<'_>, what: &str, buffers: &[Vec<u8>]) -> Result<(), String> {
    use ::gltf::accessor::{DataType, Dimensions};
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
    mesh: &'a mut TriangleMesh,
    triangles: usize,
    /// Primitives read so far, each instance counted.
    primitives: usize,
    /// Vertices (POSITION elements) read so far, each instance counted.
    vertices: usize,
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
        n: &::gltf::Node<'_>,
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

    fn mesh(&mut self, mesh: &::gltf::Mesh<'_>, m: Mat4) -> Result<(), GltfMeshError> {
        let normal_m = m.inverse().transpose();
        let mirrored = m.determinant() < 0.0;
        for p in mesh.primitives() {
            // Work bounds, counted before the read: a mesh instanced by many nodes is read once
            // per node.
            self.primitives += 1;
            if self.primitives > MAX_PRIMITIVES {
                return Err(self.malformed(format!(
                    "reads more than {MAX_PRIMITIVES} primitives (each node's instance counted)"
                )));
            }
            if p.mode() != ::gltf::mesh::Mode::Triangles {
                continue;
            }
            self.vertices += p.get(&::gltf::Semantic::Positions).map_or(0, |a| a.count());
            if self.vertices > MAX_VERTICES {
                return Err(self.malformed(format!(
                    "reads more than {MAX_VERTICES} vertices (each node's instance counted)"
                )));
            }
            // The reader trusts accessor counts, strides and types (it panics or misreads
            // otherwise): each accessor read is checked first.
            for (what, a) in [
                ("POSITION", p.get(&::gltf::Semantic::Positions)),
                ("NORMAL", p.get(&::gltf::Semantic::Normals)),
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
            if world.iter().any(|v| !v.is_finite()) {
                return Err(self.malformed(format!(
                    "mesh {}: its nodes' transforms move a position past the range of a \
                     32-bit float",
                    mesh.index()
                )));
            }
            match normals {
                Some(ns) => {
                    let base = self.mesh.vertices.len() as u32;
                    for (v, n) in world.iter().zip(&ns) {
                        let n = normal_m.transform_vector3(*n).normalize_or(Vec3::Z);
                        self.mesh.push_vertex(*v, n, rgb);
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
                            let i = self.mesh.push_vertex(v, n, rgb);
                            self.mesh.indices.push(i);
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_are_decoded() {
        assert_eq!(percent_decode("a%20b.bin").unwrap(), "a b.bin");
        assert_eq!(percent_decode("plain.bin").unwrap(), "plain.bin");
        assert_eq!(percent_decode("end%41").unwrap(), "endA");
        assert_eq!(percent_decode("%E2%98%83.bin").unwrap(), "\u{2603}.bin");
        assert_eq!(percent_decode("\u{2603}.bin").unwrap(), "\u{2603}.bin");
        for bad in ["bad%2", "%a\u{2603}.bin", "%\u{2603}", "%zz", "%"] {
            let e = percent_decode(bad).unwrap_err();
            assert!(e.contains("byte "), "{bad}: {e}");
        }
        assert!(percent_decode("%FF.bin").unwrap_err().contains("UTF-8"));
    }

    #[test]
    fn garbage_is_malformed_not_a_panic() {
        let e = from_bytes("x.glb", b"glTF\x02\0\0\0garbage", None).unwrap_err();
        assert!(matches!(e, GltfMeshError::Malformed { .. }), "{e}");
        assert!(e.to_string().starts_with("x.glb: "), "{e}");
    }
}
