//! Wavefront OBJ files to meshes, through tobj ([`Mesh::from_obj`]): the size limit, the
//! merging of objects and their attributes, and parse errors with their line numbers.

use std::path::Path;

use glam::{Vec2, Vec3};

use super::file::read_limited;
use super::{Mesh, MeshError, vertex_normals};

impl Mesh {
    /// Loads a Wavefront OBJ file with tobj: polygons are triangulated (as fans), points and
    /// lines ignored, materials not read, and all objects and groups merged into one mesh.
    ///
    /// With `smooth`, the file's vertex normals are used where the file gives them for every
    /// vertex of an object, and computed as in [`Mesh::from_triangles`] elsewhere. Texcoords
    /// (`vt`) become [`SurfaceHit::uv`] when present; an object without them, in a file where
    /// others have them, gets `(0, 0)`.
    ///
    /// Errors, each naming the path: the file cannot be read or is larger than
    /// [`MAX_OBJ_BYTES`](super::MAX_OBJ_BYTES); a line does not parse (with its line number); a face refers to a
    /// missing vertex; the mesh is invalid as in [`Mesh::from_triangles`] (for instance it has no
    /// faces).
    ///
    /// [`SurfaceHit::uv`]: crate::geometry::intersect::SurfaceHit::uv
    pub fn from_obj(path: &Path, smooth: bool) -> Result<Mesh, MeshError> {
        let bytes = read_limited(path)?;
        // Triangulated, a single index per vertex, points and lines dropped.
        let options = tobj::GPU_LOAD_OPTIONS;
        let mut rest: &[u8] = &bytes;
        // The material loader declines: materials come from the scene file, not from `mtllib`.
        let loaded = tobj::load_obj_buf(&mut rest, &options, |_| {
            Err(tobj::LoadError::GenericFailure)
        });
        let models = match loaded {
            Ok((models, _materials)) => models,
            Err(source) => {
                let line = line_local(source).then(|| line_of(&bytes, bytes.len() - rest.len()));
                return Err(MeshError::Parse {
                    path: path.to_owned(),
                    line,
                    source,
                });
            }
        };
        drop(bytes);
        let in_file = |source| MeshError::InFile {
            path: path.to_owned(),
            source: Box::new(source),
        };

        let mut positions: Vec<Vec3> = Vec::new();
        let mut indices: Vec<[u32; 3]> = Vec::new();
        let mut file_normals: Vec<Option<Vec3>> = Vec::new();
        let mut file_uvs: Vec<Option<Vec2>> = Vec::new();
        for model in &models {
            let m = &model.mesh;
            let base =
                u32::try_from(positions.len()).map_err(|_| in_file(MeshError::TooManyVertices))?;
            let count = m.positions.len() / 3;
            if u32::try_from(positions.len() + count).is_err() {
                return Err(in_file(MeshError::TooManyVertices));
            }
            positions.extend(
                m.positions
                    .chunks_exact(3)
                    .map(|p| Vec3::new(p[0], p[1], p[2])),
            );
            indices.extend(
                m.indices
                    .chunks_exact(3)
                    .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
            );
            if m.normals.len() == 3 * count {
                file_normals.extend(
                    m.normals
                        .chunks_exact(3)
                        .map(|n| Some(Vec3::new(n[0], n[1], n[2]))),
                );
            } else {
                file_normals.resize(positions.len(), None);
            }
            if m.texcoords.len() == 2 * count {
                file_uvs.extend(
                    m.texcoords
                        .chunks_exact(2)
                        .map(|t| Some(Vec2::new(t[0], t[1]))),
                );
            } else {
                file_uvs.resize(positions.len(), None);
            }
        }

        let normals = if !smooth || file_normals.iter().all(Option::is_none) {
            None
        } else if file_normals.iter().all(Option::is_some) {
            Some(file_normals.into_iter().flatten().collect())
        } else {
            // Computed where the file has none; the degenerate triangles contribute nothing.
            let mut computed =
                vertex_normals(&positions, &indices_in_range(&indices, positions.len()));
            for (n, f) in computed.iter_mut().zip(file_normals) {
                if let Some(f) = f {
                    *n = f;
                }
            }
            Some(computed)
        };
        let uvs = if file_uvs.iter().all(Option::is_none) {
            None
        } else {
            Some(
                file_uvs
                    .into_iter()
                    .map(Option::unwrap_or_default)
                    .collect(),
            )
        };
        Mesh::from_triangles(positions, indices, normals, uvs, smooth).map_err(in_file)
    }
}

/// The triangles whose indices are all below `vertex_count` (the rest are reported later).
fn indices_in_range(indices: &[[u32; 3]], vertex_count: usize) -> Vec<[u32; 3]> {
    indices
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&i| (i as usize) < vertex_count))
        .collect()
}

/// Whether tobj reports this error on the line it stopped at (out-of-range face indices are
/// found later, when an object is finished).
fn line_local(e: tobj::LoadError) -> bool {
    use tobj::LoadError as E;
    matches!(
        e,
        E::ReadError
            | E::UnrecognizedCharacter
            | E::PositionParseError
            | E::ScalingByZeroError
            | E::ColorParseError
            | E::NormalParseError
            | E::TexcoordParseError
            | E::FaceParseError
            | E::MaterialParseError
            | E::InvalidObjectName
            | E::InvalidPolygon
    )
}

/// The 1-based number of the line that ends at byte `consumed` (the parser read it last).
pub(super) fn line_of(bytes: &[u8], consumed: usize) -> usize {
    let read = &bytes[..consumed.min(bytes.len())];
    let newlines = read.iter().filter(|&&b| b == b'\n').count();
    if read.last() == Some(&b'\n') {
        newlines.max(1)
    } else {
        newlines + 1
    }
}
