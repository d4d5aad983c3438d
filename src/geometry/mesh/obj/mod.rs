//! Wavefront OBJ files to meshes ([`Mesh::from_obj`]): the file read whole, parsed in parallel
//! ([`parse`]), and its attributes turned into one vertex array: the file's positions as they
//! are when no face corner names a texcoord or a normal the mesh uses, else a vertex per
//! distinct (position, texcoord, normal) triple, in order of first use. Parse errors carry
//! their line numbers.

/// The parser itself (the tests compare its chunkings).
pub(in crate::geometry::mesh) mod parse;

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::path::Path;
use std::time::Instant;

use glam::{Vec2, Vec3};

use super::file::read_limited;
use super::{Mesh, MeshError, vertex_normals};
use parse::{Corners, NONE, ObjData};

impl Mesh {
    /// Loads a Wavefront OBJ file: polygons are triangulated (as fans), points and lines
    /// ignored, materials not read, and all objects and groups merged into one mesh.
    ///
    /// With `smooth`, the file's vertex normals are used where a face corner names one, and
    /// computed as in [`Mesh::from_triangles`] for the corners that name none. Texcoords (`vt`)
    /// become [`SurfaceHit::uv`] when present; a corner without one, in a file that has them,
    /// gets `(0, 0)`.
    ///
    /// Errors, each naming the path: the file cannot be read or is larger than
    /// [`MAX_OBJ_BYTES`](super::MAX_OBJ_BYTES); a line does not parse, or a face refers to a
    /// missing vertex (with the line number); the mesh is invalid as in
    /// [`Mesh::from_triangles`] (for instance it has no faces).
    ///
    /// [`SurfaceHit::uv`]: crate::geometry::intersect::SurfaceHit::uv
    pub fn from_obj(path: &Path, smooth: bool) -> Result<Mesh, MeshError> {
        let start = Instant::now();
        let bytes = read_limited(path)?;
        let data = parse::parse(&bytes).map_err(|e| MeshError::Parse {
            path: path.to_owned(),
            line: Some(line_of(&bytes, e.line_end)),
            source: e.kind,
        })?;
        drop(bytes);
        let in_file = |source| MeshError::InFile {
            path: path.to_owned(),
            source: Box::new(source),
        };
        let parts = vertices(data, smooth).map_err(in_file)?;
        let read = start.elapsed();
        let mut mesh = Mesh::from_triangles(
            parts.positions,
            parts.triangles,
            parts.normals,
            parts.uvs,
            smooth,
        )
        .map_err(in_file)?;
        mesh.timings.read = read;
        Ok(mesh)
    }
}

/// A mesh's arrays from an OBJ file.
struct Parts {
    positions: Vec<Vec3>,
    triangles: Vec<Corners>,
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<Vec2>>,
}

/// The vertices of a parsed file (see the module); every index is in range (the parser
/// checked).
fn vertices(data: ObjData, smooth: bool) -> Result<Parts, MeshError> {
    let use_uv = !data.texcoords.is_empty();
    let use_normals = smooth && !data.normals.is_empty();
    let named = |a: &[[u32; 2]; 3]| {
        a.iter()
            .any(|[vt, vn]| (use_uv && *vt != NONE) || (use_normals && *vn != NONE))
    };
    if u32::try_from(data.positions.len()).is_err() {
        return Err(MeshError::TooManyVertices);
    }
    if !data.attributes.iter().any(named) {
        return Ok(Parts {
            positions: data.positions,
            triangles: data.triangles,
            normals: None,
            uvs: None,
        });
    }

    // A vertex per distinct triple, in order of first use.
    let mut index: HashMap<(u32, u32, u32), u32, BuildHasherDefault<TripleHasher>> =
        HashMap::with_capacity_and_hasher(data.positions.len(), Default::default());
    let mut triples: Vec<[u32; 3]> = Vec::with_capacity(data.positions.len());
    let mut triangles = data.triangles;
    for (tri, attributes) in triangles.iter_mut().zip(&data.attributes) {
        for k in 0..3 {
            let [vt, vn] = attributes[k];
            let key = [
                tri[k],
                if use_uv { vt } else { NONE },
                if use_normals { vn } else { NONE },
            ];
            let next = triples.len();
            let id = *index.entry((key[0], key[1], key[2])).or_insert_with(|| {
                triples.push(key);
                next as u32
            });
            if id as usize == next && u32::try_from(triples.len()).is_err() {
                return Err(MeshError::TooManyVertices);
            }
            tri[k] = id;
        }
    }
    drop(index);
    let positions: Vec<Vec3> = triples
        .iter()
        .map(|t| data.positions[t[0] as usize])
        .collect();
    let uvs = use_uv.then(|| {
        triples
            .iter()
            .map(|t| {
                data.texcoords
                    .get(t[1] as usize)
                    .copied()
                    .unwrap_or_default()
            })
            .collect()
    });
    let normals = if !use_normals {
        None
    } else if triples.iter().all(|t| t[2] != NONE) {
        Some(
            triples
                .iter()
                .map(|t| data.normals[t[2] as usize])
                .collect(),
        )
    } else {
        // Computed where the file names none; the degenerate triangles contribute nothing.
        let mut computed = vertex_normals(&positions, &triangles);
        for (n, t) in computed.iter_mut().zip(&triples) {
            if let Some(&f) = data.normals.get(t[2] as usize) {
                *n = f;
            }
        }
        Some(computed)
    };
    Ok(Parts {
        positions,
        triangles,
        normals,
        uvs,
    })
}

/// A hasher for index triples (FxHash's multiply-rotate): the keys are the file's own small
/// integers, no adversary picks them to collide, and SipHash would cost more than the parse.
#[derive(Default)]
struct TripleHasher(u64);

impl Hasher for TripleHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u32(&mut self, i: u32) {
        self.write_u64(u64::from(i));
    }

    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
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
