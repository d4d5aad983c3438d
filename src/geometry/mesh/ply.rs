//! PLY files to meshes ([`Mesh::from_ply`]) over the shared reader ([`crate::geometry::ply`]):
//! the `vertex` element's positions, normals and texture coordinates, the `face` element's
//! index lists as triangle fans, and a note for the vertex colours the renderer cannot use.

use std::path::Path;
use std::time::Instant;

use glam::{Vec2, Vec3};

use super::file::{LoadedMesh, read_limited};
use super::{Mesh, MeshError};
use crate::geometry::ply::{self, Element, Header, PlyError};

/// Where the vertex element's properties are.
struct VertexLayout {
    element: usize,
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    uv: Option<[usize; 2]>,
}

impl VertexLayout {
    fn of(header: &Header) -> Result<VertexLayout, String> {
        let (element, v) = header
            .element("vertex")
            .ok_or("the file has no `vertex` element")?;
        let find = |names: [&str; 3]| -> Option<[usize; 3]> {
            Some([
                v.scalar(names[0])?,
                v.scalar(names[1])?,
                v.scalar(names[2])?,
            ])
        };
        let xyz = find(["x", "y", "z"]).ok_or("the `vertex` element needs x, y and z")?;
        let uv = [["u", "v"], ["s", "t"], ["texture_u", "texture_v"]]
            .iter()
            .find_map(|[a, b]| Some([v.scalar(a)?, v.scalar(b)?]));
        Ok(VertexLayout {
            element,
            xyz,
            normal: find(["nx", "ny", "nz"]),
            uv,
        })
    }
}

/// The face element's index and its index list property.
fn face_list(header: &Header) -> Result<Option<(usize, usize)>, String> {
    let Some((element, f)) = header.element("face") else {
        return Ok(None);
    };
    let list = f
        .list("vertex_indices")
        .or_else(|| f.list("vertex_index"))
        .or_else(|| only_list(f))
        .ok_or("the `face` element has no `vertex_indices` list")?;
    Ok(Some((element, list)))
}

fn only_list(f: &Element) -> Option<usize> {
    let mut lists = f
        .properties
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, ply::Kind::List { .. }));
    match (lists.next(), lists.next()) {
        (Some((k, _)), None) => Some(k),
        _ => None,
    }
}

fn has_colours(header: &Header) -> bool {
    header.element("vertex").is_some_and(|(_, v)| {
        ["red", "green", "blue", "diffuse_red", "r"]
            .iter()
            .any(|n| v.scalar(n).is_some())
    })
}

/// A mesh's arrays as read from a PLY body.
pub(super) struct PlyMesh {
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
    /// Whether the vertices carry colours (which the renderer does not use).
    pub colours: bool,
}

/// Reads the mesh arrays of the PLY file `bytes`: every vertex (finite positions; normals and
/// texture coordinates when the element has them all), every face as a fan
/// `[v0, v(i), v(i+1)]`. Other elements and properties are skipped.
///
/// # Errors
///
/// [`PlyError`]: the reader's own, no `vertex` element or no x, y, z; a face list without an
/// index list; a face of fewer than 3 vertices; an index that is not an integer or not below
/// the vertex count; a non-finite coordinate (with the line or the record).
pub(super) fn parse(bytes: &[u8]) -> Result<PlyMesh, PlyError> {
    let header = ply::read_header(bytes)?;
    let at_header = |message: String| PlyError::Header { line: 1, message };
    let layout = VertexLayout::of(&header).map_err(at_header)?;
    let faces = face_list(&header).map_err(at_header)?;
    let vertices = &header.elements[layout.element];
    let vertex_count = vertices.count;
    if u32::try_from(vertex_count).is_err() {
        return Err(at_header(format!(
            "{vertex_count} vertices, more than 32-bit indices reach"
        )));
    }
    // Reserves capped by the bytes in the file, whatever the header claims.
    let room = vertices.capacity();
    let face_room = faces.map_or(0, |(e, _)| header.elements[e].capacity());
    let mut positions = Vec::with_capacity(room);
    let mut normals = layout.normal.map(|_| Vec::with_capacity(room));
    let mut uvs = layout.uv.map(|_| Vec::with_capacity(room));
    let mut indices: Vec<[u32; 3]> = Vec::with_capacity(face_room);
    ply::read_body(bytes, &header, |element, _record, r| {
        if element == layout.element {
            let p = Vec3::from_array(layout.xyz.map(|k| r.scalar(k) as f32));
            if !p.is_finite() {
                return Err(format!("the vertex {p} is not finite"));
            }
            positions.push(p);
            if let (Some(n), Some(normals)) = (layout.normal, normals.as_mut()) {
                let v = Vec3::from_array(n.map(|k| r.scalar(k) as f32));
                if !v.is_finite() {
                    return Err(format!("the normal {v} is not finite"));
                }
                normals.push(v);
            }
            if let (Some(t), Some(uvs)) = (layout.uv, uvs.as_mut()) {
                let v = Vec2::from_array(t.map(|k| r.scalar(k) as f32));
                if !v.is_finite() {
                    return Err(format!("the texture coordinates {v} are not finite"));
                }
                uvs.push(v);
            }
        } else if let Some((face_element, list)) = faces
            && element == face_element
        {
            let ids = r.list(list);
            if ids.len() < 3 {
                return Err(format!("a face of {} vertices, at least 3", ids.len()));
            }
            let index = |v: f64| -> Result<u32, String> {
                if v >= 0.0 && v.fract() == 0.0 && v < vertex_count as f64 {
                    Ok(v as u32)
                } else {
                    Err(format!(
                        "vertex index {v} is not one of the {vertex_count} vertices"
                    ))
                }
            };
            let first = index(ids[0])?;
            let mut prev = index(ids[1])?;
            for &id in &ids[2..] {
                let next = index(id)?;
                indices.push([first, prev, next]);
                prev = next;
            }
        }
        Ok(())
    })?;
    Ok(PlyMesh {
        positions,
        indices,
        normals,
        uvs,
        colours: has_colours(&header),
    })
}

impl Mesh {
    /// Loads a PLY file (ASCII or binary of either byte order; see [`Mesh::from_file`]). With
    /// `smooth`, the file's vertex normals (`nx ny nz`) are the shading normals when it has
    /// them, else they are computed; texture coordinates (`u v`, `s t` or `texture_u
    /// texture_v`) become [`SurfaceHit::uv`]. Vertex colours are not used (the renderer has no
    /// per-vertex albedo): the result's notes say so.
    ///
    /// # Errors
    ///
    /// As [`Mesh::from_file`]; parse errors are [`MeshError::Ply`], with the line (ASCII) or
    /// the element and record (binary).
    ///
    /// [`SurfaceHit::uv`]: crate::geometry::intersect::SurfaceHit::uv
    pub fn from_ply(path: &Path, smooth: bool) -> Result<LoadedMesh, MeshError> {
        let start = Instant::now();
        let bytes = read_limited(path)?;
        let m = parse(&bytes).map_err(|source| MeshError::Ply {
            path: path.to_owned(),
            source,
        })?;
        drop(bytes);
        let mut notes = Vec::new();
        if m.colours {
            notes.push(format!(
                "mesh file {}: its vertex colours are ignored (the renderer has no per-vertex \
                 colour; give the object a material)",
                path.display()
            ));
        }
        let normals = m.normals.filter(|_| smooth);
        let read = start.elapsed();
        let mut mesh = Mesh::from_triangles(m.positions, m.indices, normals, m.uvs, smooth)
            .map_err(|source| MeshError::InFile {
                path: path.to_owned(),
                source: Box::new(source),
            })?;
        mesh.timings.read = read;
        Ok(LoadedMesh { mesh, notes })
    }
}
