//! The one place mesh files are opened ([`Mesh::from_file`]): the format chosen by the file's
//! extension (`.obj`, `.stl`, `.ply`, `.gltf`, `.glb`, any case), the size limit, and what a loader has to say
//! about a file it read but could not use all of (PLY vertex colours), returned as notes.

use std::io::Read;
use std::path::Path;
use std::time::Instant;

use super::{GltfPart, Mesh, MeshError, stl};
use crate::geometry::gltf::GltfFile;

/// The largest mesh file [`Mesh::from_file`] reads, in bytes (1 GiB: tens of millions of
/// triangles), whatever its format.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// The mesh file formats, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (`.obj`), parsed in parallel.
    Obj,
    /// STL (`.stl`), binary or ASCII.
    Stl,
    /// PLY (`.ply`), ASCII or binary of either byte order.
    Ply,
    /// glTF 2.0 (`.gltf` or `.glb`): every mesh of its scene, flattened under the nodes'
    /// transforms ([`GltfPart::Scene`]).
    Gltf,
}

impl MeshFormat {
    /// The extensions read, as messages list them.
    pub const EXTENSIONS: &'static str = ".obj, .stl, .ply, .gltf or .glb";

    /// The format of `path` by its extension, compared without case; `None` for any other.
    pub fn of_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "obj" => MeshFormat::Obj,
            "stl" => MeshFormat::Stl,
            "ply" => MeshFormat::Ply,
            "gltf" | "glb" => MeshFormat::Gltf,
            _ => return None,
        })
    }
}

/// A mesh read from a file, with what the loader noted about the file (one line each, naming
/// it): attributes it holds that the renderer does not use, say. Callers show the notes to the
/// user (the scene's notes); the library never prints.
pub struct LoadedMesh {
    pub mesh: Mesh,
    pub notes: Vec<String>,
}

impl Mesh {
    /// Loads the mesh file at `path` in the format its extension names ([`MeshFormat`]).
    /// `smooth` asks for interpolated vertex normals: the file's where it has them (OBJ `vn`,
    /// PLY `nx ny nz`), else computed as in [`Mesh::from_triangles`]. STL facets are flat and
    /// their vertices separate; with `smooth`, bit-identical positions are merged first so the
    /// computed normals are shared.
    ///
    /// # Errors
    ///
    /// [`MeshError`], naming the path: an extension other than the five
    /// ([`MeshError::Extension`]); the file cannot be read or is larger than
    /// [`MAX_OBJ_BYTES`]; it does not parse (with the line, for text); the mesh is invalid as in
    /// [`Mesh::from_triangles`] (no faces, non-finite coordinates, indices out of range).
    pub fn from_file(path: &Path, smooth: bool) -> Result<LoadedMesh, MeshError> {
        let format = MeshFormat::of_path(path).ok_or_else(|| MeshError::Extension {
            path: path.to_owned(),
        })?;
        let mesh = match format {
            MeshFormat::Obj => Mesh::from_obj(path, smooth)?,
            MeshFormat::Stl => Mesh::from_stl(path, smooth)?,
            MeshFormat::Ply => return Mesh::from_ply(path, smooth),
            MeshFormat::Gltf => {
                let file = GltfFile::open(path)?;
                return Mesh::from_gltf_file(&file, smooth, GltfPart::Scene);
            }
        };
        Ok(LoadedMesh {
            mesh,
            notes: Vec::new(),
        })
    }

    /// Loads an STL file (binary or ASCII; see [`Mesh::from_file`]).
    ///
    /// # Errors
    ///
    /// As [`Mesh::from_file`]; parse errors are [`MeshError::Stl`].
    pub fn from_stl(path: &Path, smooth: bool) -> Result<Mesh, MeshError> {
        let start = Instant::now();
        let bytes = read_limited(path)?;
        let (positions, mut indices) = stl::parse(&bytes).map_err(|source| MeshError::Stl {
            path: path.to_owned(),
            source,
        })?;
        drop(bytes);
        let positions = if smooth {
            stl::weld(positions, &mut indices)
        } else {
            positions
        };
        let read = start.elapsed();
        let mut mesh =
            Mesh::from_triangles(positions, indices, None, None, smooth).map_err(|source| {
                MeshError::InFile {
                    path: path.to_owned(),
                    source: Box::new(source),
                }
            })?;
        mesh.timings.read = read;
        Ok(mesh)
    }
}

/// The whole file at `path`, refused beyond [`MAX_OBJ_BYTES`] (checked before and while
/// reading, so a growing file cannot exceed it).
pub(super) fn read_limited(path: &Path) -> Result<Vec<u8>, MeshError> {
    let read_error = |source| MeshError::Read {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(read_error)?;
    let size = file.metadata().map_err(read_error)?.len();
    if size > MAX_OBJ_BYTES {
        return Err(MeshError::TooLarge {
            path: path.to_owned(),
            size,
            limit: MAX_OBJ_BYTES,
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(MAX_OBJ_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_OBJ_BYTES {
        return Err(MeshError::TooLarge {
            path: path.to_owned(),
            size: bytes.len() as u64,
            limit: MAX_OBJ_BYTES,
        });
    }
    Ok(bytes)
}
