//! The Wavefront OBJ text parser: a file's bytes to its vertex arrays and triangulated faces,
//! in parallel over chunks of whole lines ([`parse`]), with the same result as one pass from
//! the first line to the last ([`parse_chunked`] with one chunk) whatever the chunking.
//!
//! The file is cut into chunks of about [`chunk_bytes`] that end at a line end; each chunk is
//! parsed on its own (rayon) into arrays of its own, and the arrays are joined in file order.
//! Face indices are positive (absolute, 1-based) or negative (relative to the vertices read so
//! far); a chunk cannot know how many vertices the chunks before it hold, so it records its
//! relative references and the join resolves them once the counts are known. A chunk stops at
//! its first syntax error; the error of the earliest chunk that has one wins, which is the
//! error a serial pass meets first. Errors carry the byte offset of their line's end, turned
//! into a line number only when one is reported ([`super::line_of`]). Nothing here allocates
//! per line: tokens are slices of the file, and a face's corners go through one buffer per
//! chunk.
//!
//! The grammar is tobj's (the reader this replaces) for what a mesh uses: `v x y z` with an
//! optional `w` (divides; zero is an error) or an ignored `r g b`; `vt u v` (more values
//! ignored); `vn x y z`; `f` corners `v`, `v/vt`, `v//vn` or `v/vt/vn`, triangulated as a fan
//! `(0, i, i + 1)`; faces of one or two corners (points and lines) dropped; every other
//! statement (`o`, `g`, `s`, `usemtl`, `mtllib`, `l`, `p`, ...) ignored. Differences, each
//! accepting a file tobj refused: `#` starts a comment anywhere in a line, and bytes that are not
//! UTF-8 are an error only inside a number. Whitespace is ASCII (space, tab, CR, VT, FF).

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use tobj::LoadError;

/// The index stored for a missing attribute (`v//vn` has no texcoord).
pub const NONE: u32 = u32::MAX;
/// The index stored for a reference that cannot be valid (`0`, or before the first vertex);
/// it fails the range check of any attribute the mesh uses.
pub const INVALID: u32 = u32::MAX - 1;

/// The corners of a triangle: position indices, and texcoord and normal indices.
pub type Corners = [u32; 3];

/// A parsed OBJ file: every `v`, `vt` and `vn` in file order, and the faces' triangles in file
/// order as 0-based indices into them ([`NONE`] where a corner has no such attribute, an
/// index at or beyond the array's length, or [`INVALID`], where the file refers to nothing).
#[derive(Debug, Default, PartialEq)]
pub struct ObjData {
    pub positions: Vec<Vec3>,
    pub texcoords: Vec<Vec2>,
    pub normals: Vec<Vec3>,
    /// Position indices of each triangle's corners.
    pub triangles: Vec<Corners>,
    /// Texcoord and normal indices of each triangle's corners: empty when no corner of the file
    /// names either (the common case: then nothing is stored for them), else one per triangle.
    pub attributes: Vec<[[u32; 2]; 3]>,
}

/// A syntax error, or an index out of range: the kind (tobj's names) and the byte offset just
/// past its line (the line's `\n`, or the end of the file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParseError {
    pub kind: LoadError,
    pub line_end: usize,
}

/// The chunk size [`parse`] uses for a file of `len` bytes: about eight chunks a thread, at
/// least 64 KiB (smaller chunks cost more to join than they gain).
pub fn chunk_bytes(len: usize) -> usize {
    (len / (8 * rayon::current_num_threads()).max(1)).max(64 << 10)
}

/// Parses an OBJ file's bytes in parallel (see the module).
///
/// # Errors
///
/// The first syntax error in the file; with none, the first triangle corner (in file order)
/// whose index is beyond its array (`FaceVertexOutOfBounds`, `FaceTexCoordOutOfBounds` or
/// `FaceNormalOutOfBounds`; texcoord and normal indices are checked only when the file has
/// texcoords or normals at all, as tobj does).
pub fn parse(bytes: &[u8]) -> Result<ObjData, ParseError> {
    parse_chunked(bytes, chunk_bytes(bytes.len()))
}

/// [`parse`] with chunks of about `chunk` bytes (at least one line each); the result does not
/// depend on `chunk`.
pub fn parse_chunked(bytes: &[u8], chunk: usize) -> Result<ObjData, ParseError> {
    let ranges = chunk_ranges(bytes, chunk.max(1));
    let chunks: Vec<Chunk> = ranges
        .par_iter()
        .map(|&(start, end)| Chunk::parse(bytes, start, end, None))
        .collect();
    if let Some(error) = chunks.iter().find_map(|c| c.error) {
        return Err(error);
    }
    let data = join(chunks);
    check_ranges(&data).map_err(|(triangle, kind)| ParseError {
        kind,
        line_end: line_of_triangle(bytes, &ranges, triangle),
    })?;
    Ok(data)
}

/// `[start, end)` byte ranges of about `chunk` bytes, each ending just past a `\n` (the last at
/// the end of the file), covering the file in order.
fn chunk_ranges(bytes: &[u8], chunk: usize) -> Vec<(usize, usize)> {
    let mut ranges = Vec::with_capacity(bytes.len() / chunk + 1);
    let mut start = 0;
    while start < bytes.len() {
        let tentative = start.saturating_add(chunk).min(bytes.len());
        let end = match bytes[tentative..].iter().position(|&b| b == b'\n') {
            Some(k) => tentative + k + 1,
            None => bytes.len(),
        };
        // A chunk that began just past a `\n` keeps at least its first line.
        let end = if end <= start { bytes.len() } else { end };
        ranges.push((start, end));
        start = end;
    }
    ranges
}

/// A face index as written: absolute (0-based already) or relative to the count so far.
#[derive(Clone, Copy)]
enum Index {
    Absolute(u32),
    /// The chunk's own count of that attribute plus the (negative) index: may be below zero
    /// when it refers into an earlier chunk.
    Relative(i64),
}

/// A relative reference to resolve at the join: which triangle corner and attribute.
struct Relative {
    triangle: u32,
    corner: u8,
    /// 0 position, 1 texcoord, 2 normal.
    attribute: u8,
    value: i64,
}

/// One chunk's share of the file.
#[derive(Default)]
struct Chunk {
    positions: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    normals: Vec<Vec3>,
    triangles: Vec<Corners>,
    /// Empty until a corner names a texcoord or a normal; then one per triangle.
    attributes: Vec<[[u32; 2]; 3]>,
    relative: Vec<Relative>,
    error: Option<ParseError>,
}

impl Chunk {
    /// Parses the lines of `bytes[start..end]`, stopping at the first error. With `lines`, the
    /// byte offset past each triangle's line is pushed there (to name the line of a triangle).
    fn parse(bytes: &[u8], start: usize, end: usize, mut lines: Option<&mut Vec<usize>>) -> Chunk {
        let text = &bytes[start..end];
        // Reserved from the chunk's size: a vertex line takes at least ~20 bytes of a real file,
        // a triangle ~10; a Vec grows past a guess that is short.
        let mut chunk = Chunk {
            positions: Vec::with_capacity(text.len() / 28),
            triangles: Vec::with_capacity(text.len() / 14),
            ..Chunk::default()
        };
        let mut corners: Vec<[Index; 3]> = Vec::new();
        let mut at = 0;
        while at < text.len() {
            let line_end = match text[at..].iter().position(|&b| b == b'\n') {
                Some(k) => at + k + 1,
                None => text.len(),
            };
            let before = chunk.triangles.len();
            if let Err(kind) = chunk.line(&text[at..line_end], &mut corners) {
                chunk.error = Some(ParseError {
                    kind,
                    line_end: start + line_end,
                });
                break;
            }
            if let Some(lines) = lines.as_deref_mut() {
                lines.resize(chunk.triangles.len().max(before), start + line_end);
            }
            at = line_end;
        }
        chunk
    }

    /// One line (with its `\n`, if any).
    fn line(&mut self, line: &[u8], corners: &mut Vec<[Index; 3]>) -> Result<(), LoadError> {
        let line = match line.iter().position(|&b| b == b'#') {
            Some(k) => &line[..k],
            None => line,
        };
        let mut words = Words(line);
        match words.next() {
            Some(b"v") => self.vertex(words),
            Some(b"vt") => {
                let uv = floats::<2>(&mut words).ok_or(LoadError::TexcoordParseError)?;
                self.texcoords.push(Vec2::from_array(uv));
                Ok(())
            }
            Some(b"vn") => {
                let n = floats::<3>(&mut words).ok_or(LoadError::NormalParseError)?;
                self.normals.push(Vec3::from_array(n));
                Ok(())
            }
            Some(b"f") => self.face(words, corners),
            _ => Ok(()),
        }
    }

    /// `v x y z`, `v x y z w` (divided by `w`), or `v x y z r g b` (the colour ignored).
    fn vertex(&mut self, mut words: Words) -> Result<(), LoadError> {
        let mut p = floats::<3>(&mut words).ok_or(LoadError::PositionParseError)?;
        let rest = [words.next(), words.next(), words.next(), words.next()];
        match rest {
            [None, ..] => {}
            [Some(w), None, ..] => {
                let w = float(w).ok_or(LoadError::PositionParseError)?;
                if w == 0.0 {
                    return Err(LoadError::ScalingByZeroError);
                }
                for c in &mut p {
                    *c /= w;
                }
            }
            [Some(_), Some(_), Some(_), None] => {}
            _ => return Err(LoadError::ColorParseError),
        }
        self.positions.push(Vec3::from_array(p));
        Ok(())
    }

    /// `f` with its corners, triangulated as a fan; one or two corners are dropped.
    fn face(&mut self, words: Words, corners: &mut Vec<[Index; 3]>) -> Result<(), LoadError> {
        corners.clear();
        let counts = [
            self.positions.len(),
            self.texcoords.len(),
            self.normals.len(),
        ];
        let mut named = false;
        for word in words {
            let mut corner = [Index::Absolute(NONE); 3];
            let mut parts = word.split(|&b| b == b'/');
            for (attribute, slot) in corner.iter_mut().enumerate() {
                let Some(part) = parts.next() else { break };
                if part.is_empty() {
                    if attribute == 0 {
                        // tobj takes a missing position for an index beyond every array.
                        *slot = Index::Absolute(INVALID);
                    }
                    continue;
                }
                let x = integer(part).ok_or(LoadError::FaceParseError)?;
                named |= attribute > 0;
                *slot = if x > 0 {
                    Index::Absolute(u32::try_from(x - 1).map_or(INVALID, |i| i.min(INVALID)))
                } else if x == 0 {
                    Index::Absolute(INVALID)
                } else {
                    Index::Relative(counts[attribute] as i64 + x)
                };
            }
            // tobj ignores empty parts past the third (`1///`), not a number there.
            if parts.any(|p| !p.is_empty()) {
                return Err(LoadError::FaceParseError);
            }
            corners.push(corner);
        }
        match corners.len() {
            0 => return Err(LoadError::InvalidPolygon),
            1 | 2 => return Ok(()),
            _ => {}
        }
        if named && self.attributes.len() < self.triangles.len() {
            self.attributes.resize(self.triangles.len(), [[NONE; 2]; 3]);
        }
        for i in 1..corners.len() - 1 {
            let triangle = [corners[0], corners[i], corners[i + 1]];
            let id = self.triangles.len() as u32;
            let mut resolved = [[NONE; 3]; 3];
            for (k, corner) in triangle.iter().enumerate() {
                for (attribute, index) in corner.iter().enumerate() {
                    resolved[k][attribute] = match *index {
                        Index::Absolute(i) => i,
                        Index::Relative(value) => {
                            self.relative.push(Relative {
                                triangle: id,
                                corner: k as u8,
                                attribute: attribute as u8,
                                value,
                            });
                            INVALID
                        }
                    };
                }
            }
            self.triangles.push(resolved.map(|c| c[0]));
            if !self.attributes.is_empty() || named {
                self.attributes.push(resolved.map(|c| [c[1], c[2]]));
            }
        }
        Ok(())
    }
}

/// The chunks' arrays joined in file order, relative references resolved.
fn join(chunks: Vec<Chunk>) -> ObjData {
    let total = |f: fn(&Chunk) -> usize| chunks.iter().map(f).sum::<usize>();
    let any_attributes = chunks.iter().any(|c| !c.attributes.is_empty());
    let mut data = ObjData {
        positions: Vec::with_capacity(total(|c| c.positions.len())),
        texcoords: Vec::with_capacity(total(|c| c.texcoords.len())),
        normals: Vec::with_capacity(total(|c| c.normals.len())),
        triangles: Vec::with_capacity(total(|c| c.triangles.len())),
        attributes: if any_attributes {
            Vec::with_capacity(total(|c| c.triangles.len()))
        } else {
            Vec::new()
        },
    };
    for mut chunk in chunks {
        let offsets = [
            data.positions.len() as i64,
            data.texcoords.len() as i64,
            data.normals.len() as i64,
        ];
        let first = data.triangles.len();
        data.positions.append(&mut chunk.positions);
        data.texcoords.append(&mut chunk.texcoords);
        data.normals.append(&mut chunk.normals);
        data.triangles.append(&mut chunk.triangles);
        if any_attributes {
            chunk
                .attributes
                .resize(data.triangles.len() - first, [[NONE; 2]; 3]);
            data.attributes.append(&mut chunk.attributes);
        }
        for r in chunk.relative {
            let global = offsets[r.attribute as usize] + r.value;
            let index = u32::try_from(global).map_or(INVALID, |i| i.min(INVALID));
            let t = first + r.triangle as usize;
            let corner = r.corner as usize;
            match r.attribute {
                0 => data.triangles[t][corner] = index,
                a => data.attributes[t][corner][a as usize - 1] = index,
            }
        }
    }
    data
}

/// The first triangle with an index beyond its array, in tobj's order of checks (corner by
/// corner: position, texcoord, normal; texcoords and normals only when the file has some).
fn check_ranges(data: &ObjData) -> Result<(), (usize, LoadError)> {
    let (nv, nt, nn) = (
        data.positions.len(),
        data.texcoords.len(),
        data.normals.len(),
    );
    let bad = |t: usize| -> Option<LoadError> {
        let attributes = data.attributes.get(t);
        for k in 0..3 {
            if data.triangles[t][k] as usize >= nv {
                return Some(LoadError::FaceVertexOutOfBounds);
            }
            if let Some(a) = attributes {
                let [vt, vn] = a[k];
                if nt > 0 && vt != NONE && vt as usize >= nt {
                    return Some(LoadError::FaceTexCoordOutOfBounds);
                }
                if nn > 0 && vn != NONE && vn as usize >= nn {
                    return Some(LoadError::FaceNormalOutOfBounds);
                }
            }
        }
        None
    };
    match (0..data.triangles.len())
        .into_par_iter()
        .position_first(|t| bad(t).is_some())
    {
        Some(t) => Err((t, bad(t).expect("the triangle just found"))),
        None => Ok(()),
    }
}

/// The byte offset past the line of the file's triangle `triangle`, found by parsing its chunk
/// again (errors only).
fn line_of_triangle(bytes: &[u8], ranges: &[(usize, usize)], triangle: usize) -> usize {
    let mut before = 0;
    for &(start, end) in ranges {
        let mut lines = Vec::new();
        let chunk = Chunk::parse(bytes, start, end, Some(&mut lines));
        if triangle < before + chunk.triangles.len() {
            return lines[triangle - before];
        }
        before += chunk.triangles.len();
    }
    bytes.len()
}

/// The whitespace-separated words of a line.
struct Words<'a>(&'a [u8]);

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

impl<'a> Iterator for Words<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        let start = self.0.iter().position(|&b| !is_space(b))?;
        let rest = &self.0[start..];
        let len = rest.iter().position(|&b| is_space(b)).unwrap_or(rest.len());
        self.0 = &rest[len..];
        Some(&rest[..len])
    }
}

/// A number as Rust (and tobj) reads an `f32`: correctly rounded; `inf` and `nan` accepted.
fn float(word: &[u8]) -> Option<f32> {
    std::str::from_utf8(word).ok()?.parse().ok()
}

/// The next `N` words as numbers.
fn floats<const N: usize>(words: &mut Words) -> Option<[f32; N]> {
    let mut out = [0.0; N];
    for c in &mut out {
        *c = float(words.next()?)?;
    }
    Some(out)
}

/// A decimal integer with an optional sign, as `isize::from_str` reads it (64-bit).
fn integer(word: &[u8]) -> Option<i64> {
    let (negative, digits) = match word.first()? {
        b'-' => (true, &word[1..]),
        b'+' => (false, &word[1..]),
        _ => (false, word),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        let d = i64::from(d - b'0');
        value = value.checked_mul(10)?;
        value = if negative {
            value.checked_sub(d)?
        } else {
            value.checked_add(d)?
        };
    }
    Some(value)
}
