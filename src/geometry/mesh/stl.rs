//! STL files (binary and ASCII) to triangle soups: detection by the binary size rule, the
//! facets' vertices in file order, and errors with the triangle (binary) or the line (ASCII).
//!
//! A binary STL is an 80-byte header, a little-endian `u32` triangle count `n` and `n` records
//! of 50 bytes (normal, three vertices, a 2-byte attribute); ASCII is `solid` … `facet normal`
//! … `outer loop` … `vertex x y z` … `endloop` … `endfacet` … `endsolid`. A binary header may
//! itself begin with `solid`, so a file is binary exactly when its size is `84 + 50 n`; else it
//! is ASCII when it begins with `solid`; else it is a binary file of the wrong size (an error
//! saying both sizes). The facet normals are ignored: the winding (counter-clockwise seen from
//! outside, as the format requires) gives the face normal, as for every other mesh, and
//! exporters often write zero or stale normals. Vertices are not shared: triangle `i` is
//! vertices `3i`, `3i + 1`, `3i + 2` (see [`weld`] for smooth shading).

use std::collections::HashMap;

use glam::Vec3;

/// Why an STL file could not be parsed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StlError {
    #[error(
        "{size} bytes: a binary STL of {triangles} triangles (its header's count) has \
         {expected} bytes (84 + 50 per triangle), and the file does not begin with `solid`"
    )]
    Size {
        size: u64,
        triangles: u32,
        expected: u64,
    },
    #[error("{size} bytes: too short for a binary STL (84 bytes at least) and no `solid` line")]
    TooShort { size: u64 },
    #[error("binary STL triangle {triangle} has a non-finite vertex")]
    NonFinite { triangle: usize },
    #[error("line {line}: {message}")]
    Line { line: usize, message: String },
}

/// The triangles of an STL file: positions in file order, three per triangle, and the
/// trivial indices `[3i, 3i + 1, 3i + 2]`. Every coordinate is finite. ASCII loops of more
/// than three vertices are split into fans. The result may hold no triangles (`solid` …
/// `endsolid` with no facet, or a binary count of 0): the mesh refuses it later.
///
/// # Errors
///
/// [`StlError`]: the size rule above fails, a binary vertex is not finite, or an ASCII line is
/// not what the grammar expects there (with its 1-based number).
pub(super) fn parse(bytes: &[u8]) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), StlError> {
    let size = bytes.len() as u64;
    if size >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
        let expected = 84 + 50 * u64::from(n);
        if expected == size {
            return parse_binary(&bytes[84..], n as usize);
        }
        if !begins_with_solid(bytes) {
            return Err(StlError::Size {
                size,
                triangles: n,
                expected,
            });
        }
    } else if !begins_with_solid(bytes) {
        return Err(StlError::TooShort { size });
    }
    parse_ascii(bytes)
}

fn begins_with_solid(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace());
    start.is_some_and(|s| {
        bytes[s..]
            .get(..5)
            .is_some_and(|w| w.eq_ignore_ascii_case(b"solid"))
    })
}

fn parse_binary(body: &[u8], n: usize) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), StlError> {
    // `n` records are present (the size rule), so the reserves are bounded by the file.
    let mut positions = Vec::with_capacity(3 * n);
    let mut indices = Vec::with_capacity(n);
    let f = |b: &[u8], at: usize| f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    for (triangle, record) in body.chunks_exact(50).enumerate() {
        let base = positions.len() as u32;
        for v in 0..3 {
            let at = 12 + 12 * v;
            let p = Vec3::new(f(record, at), f(record, at + 4), f(record, at + 8));
            if !p.is_finite() {
                return Err(StlError::NonFinite { triangle });
            }
            positions.push(p);
        }
        indices.push([base, base + 1, base + 2]);
    }
    Ok((positions, indices))
}

/// Where the ASCII grammar is.
#[derive(Clone, Copy, PartialEq)]
enum State {
    /// Before `solid`, or after `endsolid`.
    Outside,
    /// Inside a solid: `facet` or `endsolid`.
    Solid,
    /// After `facet normal`: `outer loop`.
    Facet,
    /// Inside a loop: `vertex` or `endloop`.
    Loop,
    /// After `endloop`: `endfacet`.
    EndLoop,
}

fn parse_ascii(bytes: &[u8]) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), StlError> {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    let mut state = State::Outside;
    // The loop being read: its first vertex's index and its vertex count.
    let mut loop_start = 0u32;
    let mut loop_len = 0usize;
    let mut facet_line = 0usize;
    let mut line_no = 0usize;
    for raw in bytes.split(|&b| b == b'\n') {
        line_no += 1;
        let err = |message: String| StlError::Line {
            line: line_no,
            message,
        };
        let text = std::str::from_utf8(raw).map_err(|_| err("not UTF-8 text".into()))?;
        let mut words = text.split_ascii_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let is = |k: &str| keyword.eq_ignore_ascii_case(k);
        let unexpected = |wanted: &str| {
            let shown: String = text.trim().chars().take(60).collect();
            err(format!("expected {wanted}, found \"{shown}\""))
        };
        state = match state {
            State::Outside if is("solid") => State::Solid,
            State::Outside => return Err(unexpected("`solid`")),
            State::Solid if is("endsolid") => State::Outside,
            State::Solid if is("facet") => {
                facet_line = line_no;
                State::Facet
            }
            State::Solid => return Err(unexpected("`facet` or `endsolid`")),
            State::Facet if is("outer") => {
                loop_start = u32::try_from(positions.len())
                    .map_err(|_| err("too many vertices for 32-bit indices".into()))?;
                loop_len = 0;
                State::Loop
            }
            State::Facet => return Err(unexpected("`outer loop`")),
            State::Loop if is("vertex") => {
                let mut xyz = [0.0f32; 3];
                for (k, c) in xyz.iter_mut().enumerate() {
                    let w = words
                        .next()
                        .ok_or_else(|| err(format!("a vertex has 3 coordinates, found {k}")))?;
                    *c = w
                        .parse()
                        .map_err(|_| err(format!("\"{w}\" is not a number")))?;
                }
                if words.next().is_some() {
                    return Err(err("a vertex has 3 coordinates, found more".into()));
                }
                let p = Vec3::from_array(xyz);
                if !p.is_finite() {
                    return Err(err(format!("the vertex {p} is not finite")));
                }
                positions.push(p);
                loop_len += 1;
                if loop_len >= 3 {
                    let last = loop_start + loop_len as u32 - 1;
                    indices.push([loop_start, last - 1, last]);
                }
                State::Loop
            }
            State::Loop if is("endloop") => {
                if loop_len < 3 {
                    return Err(err(format!(
                        "a facet's loop has {loop_len} vertices, at least 3"
                    )));
                }
                State::EndLoop
            }
            State::Loop => return Err(unexpected("`vertex` or `endloop`")),
            State::EndLoop if is("endfacet") => State::Solid,
            State::EndLoop => return Err(unexpected("`endfacet`")),
        };
    }
    if matches!(state, State::Facet | State::Loop | State::EndLoop) {
        // The last line is the one before the final newline, if the file ends with one.
        let last = line_no - usize::from(bytes.ends_with(b"\n"));
        return Err(StlError::Line {
            line: last,
            message: format!("the file ends inside the facet begun on line {facet_line}"),
        });
    }
    Ok((positions, indices))
}

/// Merges vertices at bit-identical positions (`-0` counted as `+0`), so that smooth shading
/// averages the normals of the triangles meeting there; triangles keep their order and
/// winding. Flat meshes need no welding (every triangle's normal is its own), so the loader
/// welds only when asked for smooth normals.
pub(super) fn weld(positions: Vec<Vec3>, indices: &mut [[u32; 3]]) -> Vec<Vec3> {
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len() / 4);
    let mut kept: Vec<Vec3> = Vec::with_capacity(positions.len() / 4);
    let mut remap = Vec::with_capacity(positions.len());
    for p in &positions {
        let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
        let next = kept.len() as u32;
        let id = *first.entry(key).or_insert(next);
        if id == next {
            kept.push(*p);
        }
        remap.push(id);
    }
    for t in indices.iter_mut() {
        *t = t.map(|i| remap[i as usize]);
    }
    kept
}
