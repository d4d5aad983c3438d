//! The project's one PLY reader (Turk's polygon file format), shared by meshes
//! ([`super::mesh`]) and point clouds ([`super::spheres`]): the header as data ([`Header`]),
//! then every record of every element handed to a visitor ([`read_body`]) in the three
//! encodings, `ascii`, `binary_little_endian` and `binary_big_endian`.
//!
//! Scalars are the eight types under both spellings (`char`/`int8`, `uchar`/`uint8`, `short`/
//! `int16`, `ushort`/`uint16`, `int`/`int32`, `uint`/`uint32`, `float`/`float32`,
//! `double`/`float64`), decoded to `f64` (exact for all of them); lists have any count and
//! item types. `comment` and `obj_info` lines are skipped. Every element is decoded (so the
//! elements a caller ignores are stepped over correctly in every encoding); the caller picks
//! the records it wants in its visitor. ASCII records are one line each (blank lines are
//! skipped), as every writer makes them.
//!
//! Nothing a header claims is trusted: callers reserve by [`Element::capacity`], the count
//! capped by what the bytes that follow could hold, and a file too short for its counts fails
//! where it ends (the record, or the line); list lengths are checked against the bytes left
//! before they are read. Records are decoded into
//! buffers reused from one record to the next: no allocation per record.

use std::fmt;

#[cfg(test)]
mod tests;

/// The largest PLY header read, in bytes.
pub const MAX_HEADER_BYTES: usize = 1 << 20;

/// Why a PLY file could not be read. Lines are 1-based and count from the file's start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlyError {
    /// A header line (or the header as a whole, at its last line).
    #[error("line {line}: {message}")]
    Header { line: usize, message: String },
    /// An ASCII record.
    #[error("line {line}: {message}")]
    Line { line: usize, message: String },
    /// A binary record (0-based).
    #[error("{element} {record}: {message}")]
    Record {
        element: String,
        record: usize,
        message: String,
    },
    #[error("the file ends inside {element} {record} of {count}")]
    Truncated {
        element: String,
        record: usize,
        count: usize,
    },
}

/// How the body is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

/// A scalar type of the format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    /// The type named `name` in either spelling.
    pub fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Its size in bytes in the binary encodings.
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// Whether it is one of the integer types.
    pub fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The value of the first `size()` bytes of `b` (which holds at least that many).
    #[inline]
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:literal) => {{
                let a: [u8; $n] = b[..$n].try_into().expect("size checked");
                if big {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }

    /// The value of an ASCII token of this type: integers must be integers in the type's
    /// range; `float` is read as `f32` directly (no double rounding through `f64`).
    fn parse(self, token: &str) -> Option<f64> {
        Some(match self {
            Scalar::I8 => token.parse::<i8>().ok()? as f64,
            Scalar::U8 => token.parse::<u8>().ok()? as f64,
            Scalar::I16 => token.parse::<i16>().ok()? as f64,
            Scalar::U16 => token.parse::<u16>().ok()? as f64,
            Scalar::I32 => token.parse::<i32>().ok()? as f64,
            Scalar::U32 => token.parse::<u32>().ok()? as f64,
            Scalar::F32 => token.parse::<f32>().ok()? as f64,
            Scalar::F64 => token.parse::<f64>().ok()?,
        })
    }
}

/// A property's type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Scalar(Scalar),
    /// A count of type `count`, then that many items of type `item`.
    List {
        count: Scalar,
        item: Scalar,
    },
}

/// One property of an element.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    pub name: String,
    pub kind: Kind,
}

/// One element of the header: its name, record count and properties in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub name: String,
    /// The record count the header declares (not trusted: see [`Element::capacity`]).
    pub count: usize,
    pub properties: Vec<Property>,
    /// How many records the bytes after the header can hold, at most `count`.
    room: usize,
}

impl Element {
    /// The index of the scalar property named `name`.
    pub fn scalar(&self, name: &str) -> Option<usize> {
        self.properties
            .iter()
            .position(|p| p.name == name && matches!(p.kind, Kind::Scalar(_)))
    }

    /// The index of the list property named `name`.
    pub fn list(&self, name: &str) -> Option<usize> {
        self.properties
            .iter()
            .position(|p| p.name == name && matches!(p.kind, Kind::List { .. }))
    }

    /// How many records to reserve room for: the declared count, capped by what the bytes
    /// after the header could hold (a record takes at least its fixed bytes in binary, two
    /// characters a value in ASCII), so a lying header cannot cause a huge allocation. A file
    /// too short for its count fails in [`read_body`] where it ends.
    pub fn capacity(&self) -> usize {
        self.room
    }

    /// The fewest bytes one record takes in `encoding`.
    fn min_record_bytes(&self, encoding: Encoding) -> usize {
        match encoding {
            // A value and a separator (or the line's end) each.
            Encoding::Ascii => 2 * self.properties.len(),
            _ => self
                .properties
                .iter()
                .map(|p| match p.kind {
                    Kind::Scalar(s) => s.size(),
                    Kind::List { count, .. } => count.size(),
                })
                .sum(),
        }
    }
}

/// A PLY header: the encoding and the elements in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    pub encoding: Encoding,
    pub elements: Vec<Element>,
    /// The byte where the body starts.
    body: usize,
    /// The header's lines (the body's first line is `lines + 1`).
    lines: usize,
}

impl Header {
    /// The element named `name` and its index.
    pub fn element(&self, name: &str) -> Option<(usize, &Element)> {
        self.elements
            .iter()
            .enumerate()
            .find(|(_, e)| e.name == name)
    }
}

/// One record handed to the visitor: a value per scalar property, the items per list.
pub struct Record<'a> {
    /// Per property: the scalar's value, or a list's length.
    values: &'a [f64],
    /// Per property: the range of a list's items in `items`.
    ranges: &'a [(usize, usize)],
    items: &'a [f64],
}

impl Record<'_> {
    /// The value of scalar property `property` (an index from [`Element::scalar`]).
    #[inline]
    pub fn scalar(&self, property: usize) -> f64 {
        self.values[property]
    }

    /// The items of list property `property` (an index from [`Element::list`]).
    #[inline]
    pub fn list(&self, property: usize) -> &[f64] {
        let (a, b) = self.ranges[property];
        &self.items[a..b]
    }
}

/// Reads the header at the start of `bytes` and checks its counts against the body's size.
///
/// # Errors
///
/// [`PlyError::Header`] for a first line other than `ply`, a missing or unknown `format`, a
/// bad `element` or `property` line, a property before any element, an element with no
/// properties but records, an unknown line, no `end_header` within [`MAX_HEADER_BYTES`].
pub fn read_header(bytes: &[u8]) -> Result<Header, PlyError> {
    let mut at = 0usize;
    let mut line = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let header_error = |line: usize, message: String| PlyError::Header { line, message };
    loop {
        if line == 0 && bytes.is_empty() {
            return Err(header_error(1, "not a PLY file (it is empty)".into()));
        }
        if at >= bytes.len() || at > MAX_HEADER_BYTES {
            let why = if at > MAX_HEADER_BYTES {
                format!("no `end_header` in the first {MAX_HEADER_BYTES} bytes")
            } else {
                "the header has no `end_header`".to_owned()
            };
            return Err(header_error(line.max(1), why));
        }
        let end = bytes[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |n| at + n);
        let raw = &bytes[at..end];
        at = (end + 1).min(bytes.len());
        line += 1;
        let text = std::str::from_utf8(raw)
            .map_err(|_| header_error(line, "the header is not UTF-8 text".into()))?;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if line == 1 {
            if words != ["ply"] {
                return Err(header_error(1, "not a PLY file (no `ply` line)".into()));
            }
            continue;
        }
        match words.as_slice() {
            ["end_header"] => break,
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["format", f, _version] => {
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::BinaryLittleEndian,
                    "binary_big_endian" => Encoding::BinaryBigEndian,
                    other => {
                        return Err(header_error(
                            line,
                            format!(
                                "unknown PLY format \"{other}\" (ascii, binary_little_endian or \
                                 binary_big_endian)"
                            ),
                        ));
                    }
                });
            }
            ["element", name, count] => {
                let count: usize = count
                    .parse()
                    .map_err(|_| header_error(line, format!("bad element count \"{count}\"")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                    room: 0,
                });
            }
            ["property", rest @ ..] => {
                let ty = |name: &str| {
                    Scalar::from_name(name)
                        .ok_or_else(|| header_error(line, format!("unknown PLY type \"{name}\"")))
                };
                let (kind, name) = match rest {
                    ["list", count, item, name] => {
                        let count = ty(count)?;
                        if !count.is_integer() {
                            return Err(header_error(
                                line,
                                format!("a list's count must have an integer type, not {count:?}"),
                            ));
                        }
                        (
                            Kind::List {
                                count,
                                item: ty(item)?,
                            },
                            name,
                        )
                    }
                    [scalar, name] => (Kind::Scalar(ty(scalar)?), name),
                    _ => {
                        return Err(header_error(
                            line,
                            format!("bad property line \"{}\"", text.trim()),
                        ));
                    }
                };
                let element = elements.last_mut().ok_or_else(|| {
                    header_error(line, "a property before any element".to_owned())
                })?;
                element.properties.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            _ => {
                let shown: String = text.trim().chars().take(60).collect();
                return Err(header_error(
                    line,
                    format!("unexpected header line \"{shown}\""),
                ));
            }
        }
    }
    let encoding =
        encoding.ok_or_else(|| header_error(line, "the header has no `format` line".into()))?;
    // Counts against the bytes that follow, element by element: what may be reserved.
    let mut left = bytes.len() - at;
    if encoding == Encoding::Ascii {
        left += 1; // the last line may lack its newline
    }
    for e in &mut elements {
        let min = e.min_record_bytes(encoding);
        if min == 0 {
            if e.count > 0 {
                return Err(header_error(
                    line,
                    format!(
                        "element `{}` has {} records but no properties",
                        e.name, e.count
                    ),
                ));
            }
            continue;
        }
        e.room = e.count.min(left / min);
        left -= e.room * min;
    }
    Ok(Header {
        encoding,
        elements,
        body: at,
        lines: line,
    })
}

/// Decodes every record of every element of the body of `bytes` (the file `header` was read
/// from) in file order and hands each to `visit(element index, record index, record)`. The
/// visitor's error message is returned located: the line (ASCII) or the element and record
/// (binary). Bytes after the last record are ignored.
///
/// # Errors
///
/// [`PlyError::Truncated`] when a binary body ends early (or a list's length exceeds the bytes
/// left); [`PlyError::Line`] for an ASCII line with a bad number, too few or too many values,
/// or a missing line; a negative or non-integer list length; the visitor's own errors.
pub fn read_body<F>(bytes: &[u8], header: &Header, mut visit: F) -> Result<(), PlyError>
where
    F: FnMut(usize, usize, &Record) -> Result<(), String>,
{
    let most = header
        .elements
        .iter()
        .map(|e| e.properties.len())
        .max()
        .unwrap_or(0);
    let mut values = vec![0.0f64; most];
    let mut ranges = vec![(0usize, 0usize); most];
    let mut items: Vec<f64> = Vec::new();
    let body = bytes.get(header.body..).unwrap_or(&[]);
    match header.encoding {
        Encoding::Ascii => read_ascii(body, header, &mut values, &mut ranges, &mut items, visit),
        encoding => {
            let big = encoding == Encoding::BinaryBigEndian;
            let mut at = 0usize;
            for (ei, e) in header.elements.iter().enumerate() {
                let n = e.properties.len();
                for r in 0..e.count {
                    let truncated = || PlyError::Truncated {
                        element: e.name.clone(),
                        record: r,
                        count: e.count,
                    };
                    items.clear();
                    for (k, p) in e.properties.iter().enumerate() {
                        match p.kind {
                            Kind::Scalar(s) => {
                                let b = body.get(at..at + s.size()).ok_or_else(truncated)?;
                                values[k] = s.decode(b, big);
                                at += s.size();
                            }
                            Kind::List { count, item } => {
                                let b = body.get(at..at + count.size()).ok_or_else(truncated)?;
                                let len = count.decode(b, big);
                                at += count.size();
                                let len = list_length(len).ok_or_else(|| PlyError::Record {
                                    element: e.name.clone(),
                                    record: r,
                                    message: format!("a list of length {len}"),
                                })?;
                                let size = item.size();
                                let need = len.checked_mul(size).ok_or_else(truncated)?;
                                let b = body.get(at..at + need).ok_or_else(truncated)?;
                                let start = items.len();
                                items.extend(b.chunks_exact(size).map(|c| item.decode(c, big)));
                                at += need;
                                values[k] = len as f64;
                                ranges[k] = (start, items.len());
                            }
                        }
                    }
                    let record = Record {
                        values: &values[..n],
                        ranges: &ranges[..n],
                        items: &items,
                    };
                    visit(ei, r, &record).map_err(|message| PlyError::Record {
                        element: e.name.clone(),
                        record: r,
                        message,
                    })?;
                }
            }
            Ok(())
        }
    }
}

/// A list length decoded from its count: a non-negative integer (counts have integer types,
/// so only negative signed counts fail).
fn list_length(v: f64) -> Option<usize> {
    (v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64).then_some(v as usize)
}

fn read_ascii<F>(
    body: &[u8],
    header: &Header,
    values: &mut [f64],
    ranges: &mut [(usize, usize)],
    items: &mut Vec<f64>,
    mut visit: F,
) -> Result<(), PlyError>
where
    F: FnMut(usize, usize, &Record) -> Result<(), String>,
{
    let mut lines = body.split(|&b| b == b'\n');
    let mut line = header.lines;
    for (ei, e) in header.elements.iter().enumerate() {
        let n = e.properties.len();
        for r in 0..e.count {
            // The record's line: the next that is not blank.
            let text = loop {
                line += 1;
                let Some(raw) = lines.next() else {
                    // The file's last line (a final newline ends it, it starts none).
                    let last = line - 1 - usize::from(body.ends_with(b"\n"));
                    return Err(PlyError::Line {
                        line: last.max(header.lines),
                        message: format!(
                            "the file ends before {} {r} of {} (its `{}` records)",
                            e.name, e.count, e.name
                        ),
                    });
                };
                let text = std::str::from_utf8(raw).map_err(|_| PlyError::Line {
                    line,
                    message: "not UTF-8 text".into(),
                })?;
                if !text.trim_ascii().is_empty() {
                    break text;
                }
            };
            let err = |message: String| PlyError::Line { line, message };
            let mut words = text.split_ascii_whitespace();
            let mut taken = 0usize;
            let mut next = |ty: Scalar| -> Result<f64, PlyError> {
                let w = words.next().ok_or_else(|| {
                    err(format!(
                        "{} {r} ends after {taken} values, before its properties do",
                        e.name
                    ))
                })?;
                taken += 1;
                ty.parse(w).ok_or_else(|| {
                    if ty.is_integer() && w.parse::<f64>().is_ok() {
                        err(format!("\"{w}\" is not a {ty:?} (an integer type)"))
                    } else {
                        err(format!("\"{w}\" is not a number"))
                    }
                })
            };
            items.clear();
            for (k, p) in e.properties.iter().enumerate() {
                match p.kind {
                    Kind::Scalar(s) => values[k] = next(s)?,
                    Kind::List { count, item } => {
                        let len = next(count)?;
                        let len = list_length(len)
                            .ok_or_else(|| err(format!("a list of length {len}")))?;
                        let start = items.len();
                        for _ in 0..len {
                            let v = next(item)?;
                            items.push(v);
                        }
                        values[k] = len as f64;
                        ranges[k] = (start, items.len());
                    }
                }
            }
            if words.next().is_some() {
                return Err(err(format!(
                    "more values than the properties of `{}` take",
                    e.name
                )));
            }
            let record = Record {
                values: &values[..n],
                ranges: &ranges[..n],
                items,
            };
            visit(ei, r, &record).map_err(err)?;
        }
    }
    Ok(())
}

impl fmt::Display for Scalar {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}
