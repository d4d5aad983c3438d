//! The one glTF 2.0 reader (meshes for [`crate::geometry::mesh`], nodes and animations for
//! `crate::import::gltf`): the file opened within [`MAX_GLTF_BYTES`], the GLB container split
//! by hand, the JSON parsed and validated by the `gltf` crate (indices in range, known enums),
//! the node graph checked to be a forest, and every buffer (the GLB's BIN chunk, a base64 data
//! URI, or an external file beside the `.gltf`) read into memory once. Accessors are read by
//! [`accessor`], which checks every offset, stride and count against the bytes that are there,
//! so a declared size never allocates and a bad file is an error naming it, never a panic.
//!
//! Specification: Khronos, *glTF 2.0*, §3.6 (buffers, views, accessors) and §4.4 (GLB).

use std::path::{Path, PathBuf};

use base64::Engine as _;

pub mod accessor;

/// The most bytes a glTF import reads: the file plus every external buffer and decoded data
/// URI it names (1 GiB, as [`crate::geometry::mesh::MAX_OBJ_BYTES`]).
pub const MAX_GLTF_BYTES: u64 = 1 << 30;

/// Why a glTF file could not be read. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    #[error("cannot read glTF file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "glTF file {}: {size} bytes to read, more than the limit of {limit} (`MAX_GLTF_BYTES`)",
        path.display()
    )]
    TooLarge {
        path: PathBuf,
        size: u64,
        limit: u64,
    },
    #[error("glTF file {}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
}

/// A parsed and validated glTF document with its buffers in memory.
pub struct GltfFile {
    /// The file, as given.
    pub path: PathBuf,
    pub document: gltf::Document,
    /// Buffer `i`'s bytes (at least its declared `byteLength`).
    pub buffers: Vec<Vec<u8>>,
    /// Each node's parent (`None` for roots), checked to make a forest.
    pub parents: Vec<Option<usize>>,
}

impl GltfFile {
    /// An error about this file.
    pub fn invalid(&self, message: impl Into<String>) -> GltfError {
        GltfError::Invalid {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    /// Opens a `.gltf` (JSON, buffers in data URIs or files beside it) or `.glb` (binary
    /// container) file, by its content: a file that starts with `glTF` is a GLB.
    ///
    /// # Errors
    ///
    /// The file or a buffer cannot be read, the bytes to read pass [`MAX_GLTF_BYTES`], the
    /// container or the JSON is malformed, the document is invalid (an index out of range, an
    /// unknown enum), a buffer is shorter than its `byteLength`, or a node has two parents or
    /// is its own ancestor.
    pub fn open(path: &Path) -> Result<GltfFile, GltfError> {
        let mut budget = Budget {
            path,
            left: MAX_GLTF_BYTES,
        };
        let bytes = budget.read(path)?;
        let invalid = |message: String| GltfError::Invalid {
            path: path.to_owned(),
            message,
        };
        let (json, bin) = if bytes.starts_with(b"glTF") {
            let (json, bin) = split_glb(&bytes).map_err(invalid)?;
            (json.to_vec(), bin.map(<[u8]>::to_vec))
        } else {
            (bytes, None)
        };
        let root: gltf::json::Root = gltf::json::deserialize::from_slice(&json)
            .map_err(|e| invalid(format!("bad JSON: {e}")))?;
        drop(json);
        // The crate's validator indexes the accessors by each POSITION before checking the
        // index (gltf-json 1.4.1, `primitive_validate_hook`): check it first.
        for (m, mesh) in root.meshes.iter().enumerate() {
            for (p, prim) in mesh.primitives.iter().enumerate() {
                for (semantic, a) in &prim.attributes {
                    if a.value() >= root.accessors.len() {
                        return Err(invalid(format!(
                            "mesh {m} primitive {p}: attribute {semantic:?} names accessor {}, \
                             but there are {}",
                            a.value(),
                            root.accessors.len()
                        )));
                    }
                }
            }
        }
        let document = gltf::Document::from_json(root).map_err(|e| {
            invalid(match e {
                gltf::Error::Validation(errs) => {
                    let list: Vec<String> = errs
                        .iter()
                        .take(5)
                        .map(|(p, e)| format!("{}: {e}", p.as_str()))
                        .collect();
                    format!("invalid document: {}", list.join("; "))
                }
                other => other.to_string(),
            })
        })?;
        let mut bin = bin;
        let mut buffers = Vec::new();
        for buffer in document.buffers() {
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => bin.take().ok_or_else(|| {
                    invalid(format!(
                        "buffer {} refers to the GLB's binary chunk, which the file lacks",
                        buffer.index()
                    ))
                })?,
                gltf::buffer::Source::Uri(uri) => budget.uri(uri, buffer.index())?,
            };
            if (data.len() as u64) < buffer.length() as u64 {
                return Err(invalid(format!(
                    "buffer {} has {} bytes, fewer than its byteLength {}",
                    buffer.index(),
                    data.len(),
                    buffer.length()
                )));
            }
            buffers.push(data);
        }
        gaps(&document).map_err(invalid)?;
        let parents = forest(&document).map_err(invalid)?;
        Ok(GltfFile {
            path: path.to_owned(),
            document,
            buffers,
            parents,
        })
    }

    /// The nodes of the scene to show: the document's `scene`, else its first scene, else every
    /// root node; in the order the scene lists them.
    pub fn root_nodes(&self) -> Vec<usize> {
        let scene = self
            .document
            .default_scene()
            .or_else(|| self.document.scenes().next());
        match scene {
            Some(s) => s.nodes().map(|n| n.index()).collect(),
            None => (0..self.parents.len())
                .filter(|&n| self.parents[n].is_none())
                .collect(),
        }
    }
}

/// What is left of [`MAX_GLTF_BYTES`] while a file and its buffers are read.
struct Budget<'a> {
    path: &'a Path,
    left: u64,
}

impl Budget<'_> {
    fn too_large(&self, size: u64) -> GltfError {
        GltfError::TooLarge {
            path: self.path.to_owned(),
            size: MAX_GLTF_BYTES - self.left + size,
            limit: MAX_GLTF_BYTES,
        }
    }

    /// A whole file, refused beyond the budget (checked before and while reading).
    fn read(&mut self, file: &Path) -> Result<Vec<u8>, GltfError> {
        use std::io::Read;
        let read_error = |source| GltfError::Read {
            path: file.to_owned(),
            source,
        };
        let f = std::fs::File::open(file).map_err(read_error)?;
        let size = f.metadata().map_err(read_error)?.len();
        if size > self.left {
            return Err(self.too_large(size));
        }
        let mut bytes = Vec::with_capacity(size as usize);
        f.take(self.left + 1)
            .read_to_end(&mut bytes)
            .map_err(read_error)?;
        if bytes.len() as u64 > self.left {
            return Err(self.too_large(bytes.len() as u64));
        }
        self.left -= bytes.len() as u64;
        Ok(bytes)
    }

    /// A buffer's bytes from its URI: a base64 data URI or a relative file path.
    fn uri(&mut self, uri: &str, index: usize) -> Result<Vec<u8>, GltfError> {
        let invalid = |message: String| GltfError::Invalid {
            path: self.path.to_owned(),
            message,
        };
        if let Some(rest) = uri.strip_prefix("data:") {
            let (_, data) = rest.split_once(";base64,").ok_or_else(|| {
                invalid(format!("buffer {index}: a data URI must be base64 encoded"))
            })?;
            let decoded_size = (data.len() as u64 / 4 + 1) * 3;
            if decoded_size > self.left {
                return Err(self.too_large(decoded_size));
            }
            let bytes = base64::engine::general_purpose::STANDARD
                .decode(data)
                .map_err(|e| invalid(format!("buffer {index}: bad base64 data URI: {e}")))?;
            self.left -= (bytes.len() as u64).min(self.left);
            return Ok(bytes);
        }
        let relative = percent_decode(uri).ok_or_else(|| {
            invalid(format!(
                "buffer {index}: bad percent-encoding in URI {uri:?}"
            ))
        })?;
        if relative.contains("://") || Path::new(&relative).is_absolute() {
            return Err(invalid(format!(
                "buffer {index}: URI {uri:?} is not a data URI or a relative path"
            )));
        }
        let folder = self.path.parent().unwrap_or(Path::new(""));
        self.read(&folder.join(relative))
    }
}

/// `%XX` escapes decoded (glTF URIs are RFC 3986); `None` for a bad escape or invalid UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The JSON chunk and the optional BIN chunk of a GLB (glTF 2.0 §4.4): a 12-byte header
/// (`glTF`, version 2, total length), then chunks of `length`, `type`, data.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    let word = |at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?))
    };
    let version = word(4).ok_or("truncated GLB header")?;
    if version != 2 {
        return Err(format!("GLB version {version}, expected 2"));
    }
    let total = word(8).ok_or("truncated GLB header")? as usize;
    if total > bytes.len() {
        return Err(format!(
            "the GLB header declares {total} bytes, the file has {}",
            bytes.len()
        ));
    }
    let bytes = &bytes[..total.max(12).min(bytes.len())];
    let mut at = 12;
    let mut chunks: Vec<(u32, &[u8])> = Vec::new();
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(format!("truncated GLB chunk header at byte {at}"));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                format!("GLB chunk at byte {at} declares {len} bytes, past the end of the file")
            })?;
        chunks.push((kind, &bytes[start..end]));
        at = (end + 3) & !3;
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    let json = match chunks.first() {
        Some((JSON, data)) => *data,
        _ => return Err("a GLB's first chunk must be JSON".into()),
    };
    let bin = match chunks.get(1) {
        Some((BIN, data)) => Some(*data),
        _ => None,
    };
    Ok((json, bin))
}

/// What the `gltf` crate's validation (1.4) leaves unchecked and its accessors would unwrap:
/// animation channels' target nodes and paths, and nodes' punctual lights.
fn gaps(document: &gltf::Document) -> Result<(), String> {
    use gltf::json::validation::Checked;
    let root = document.as_json();
    for (a, anim) in root.animations.iter().enumerate() {
        for (c, ch) in anim.channels.iter().enumerate() {
            if ch.target.node.value() >= root.nodes.len() {
                return Err(format!(
                    "animation {a} channel {c} targets node {}, but there are {} nodes",
                    ch.target.node.value(),
                    root.nodes.len()
                ));
            }
            if !matches!(ch.target.path, Checked::Valid(_)) {
                return Err(format!("animation {a} channel {c}: unknown target path"));
            }
        }
    }
    let lights = root
        .extensions
        .as_ref()
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .map_or(0, |l| l.lights.len());
    for (n, node) in root.nodes.iter().enumerate() {
        if let Some(l) = node
            .extensions
            .as_ref()
            .and_then(|e| e.khr_lights_punctual.as_ref())
            && l.light.value() >= lights
        {
            return Err(format!(
                "node {n} uses punctual light {}, but there are {lights}",
                l.light.value()
            ));
        }
    }
    Ok(())
}

/// Each node's parent, checked: no node is the child of two nodes (or twice of one), and
/// none is its own ancestor (a cycle), so the nodes form a forest (glTF 2.0 §3.5.3).
fn forest(document: &gltf::Document) -> Result<Vec<Option<usize>>, String> {
    let n = document.nodes().len();
    let mut parents = vec![None; n];
    for node in document.nodes() {
        for child in node.children() {
            let c = child.index();
            if let Some(p) = parents[c] {
                return Err(format!(
                    "node {c} is a child of node {p} and of node {}",
                    node.index()
                ));
            }
            parents[c] = Some(node.index());
        }
    }
    // With one parent at most per node, a node that no walk down from a root reaches sits
    // on a cycle.
    let mut reached = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| parents[i].is_none()).collect();
    while let Some(i) = stack.pop() {
        reached[i] = true;
        if let Some(node) = document.nodes().nth(i) {
            stack.extend(node.children().map(|c| c.index()));
        }
    }
    if let Some(c) = reached.iter().position(|r| !r) {
        return Err(format!("node {c} is its own ancestor (a cycle)"));
    }
    Ok(parents)
}
