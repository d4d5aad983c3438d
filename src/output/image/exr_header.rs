//! The attributes of an EXR file's first header, read as raw records in file order.
//!
//! The exr crate keeps custom attributes in a `HashMap`, which loses their order when reading
//! and, with more than one, makes the order it writes them in (and so the file's bytes) vary
//! from run to run. This reader gives the records as the file holds them, with their place in
//! the file, so that the writer can put them in a fixed order and the metadata reader can give
//! them back in that order.
//!
//! Layout (OpenEXR file layout): the magic number `76 2f 31 01`, a 4-byte version field (2 in
//! the low byte, flags above), then attributes until an empty name: a NUL-terminated name, a
//! NUL-terminated type name, a little-endian `i32` size and that many bytes of value.

use std::borrow::Cow;
use std::io::{self, Read};
use std::ops::Range;

use exr::error::Error;

/// The longest attribute or type name, with the "long names" flag (31 without it; the reader
/// accepts either).
const MAX_NAME_BYTES: usize = 255;

/// One attribute record of a header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct RawAttribute {
    pub name: Vec<u8>,
    pub type_name: Vec<u8>,
    pub value: Vec<u8>,
    /// Where the whole record (name to end of value) is in the file.
    pub span: Range<usize>,
}

/// The first header of an EXR: its attributes in file order, and the offset of the NUL byte
/// that ends it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct RawHeader {
    pub attributes: Vec<RawAttribute>,
    pub end: usize,
}

/// A reader that counts what it has read.
struct Counting<R> {
    inner: R,
    position: usize,
}

impl<R: Read> Counting<R> {
    fn byte(&mut self) -> Result<u8, Error> {
        let mut b = [0u8];
        self.exact(&mut b)?;
        Ok(b[0])
    }

    fn exact(&mut self, buf: &mut [u8]) -> Result<(), Error> {
        self.inner.read_exact(buf).map_err(eof_is_invalid)?;
        self.position += buf.len();
        Ok(())
    }

    /// A NUL-terminated name (the NUL is read, not returned).
    fn name(&mut self, what: &'static str) -> Result<Vec<u8>, Error> {
        let mut name = Vec::new();
        loop {
            match self.byte()? {
                0 => return Ok(name),
                _ if name.len() == MAX_NAME_BYTES => {
                    return Err(invalid(format!(
                        "{what} longer than {MAX_NAME_BYTES} bytes"
                    )));
                }
                b => name.push(b),
            }
        }
    }
}

fn invalid(message: impl Into<Cow<'static, str>>) -> Error {
    Error::Invalid(message.into())
}

fn eof_is_invalid(error: io::Error) -> Error {
    if error.kind() == io::ErrorKind::UnexpectedEof {
        invalid("the file ends inside its header")
    } else {
        Error::Io(error)
    }
}

/// Reads the magic number, the version field and the first header from `read`, which must be
/// at the start of the file. Reads nothing past the header's end.
///
/// # Errors
///
/// [`Error::Invalid`] for a file that is not an EXR (magic number, version) or whose header is
/// malformed or truncated; [`Error::Io`] for a failed read.
pub(super) fn read_first_header(read: impl Read) -> Result<RawHeader, Error> {
    let mut r = Counting {
        inner: read,
        position: 0,
    };
    let mut magic = [0u8; 4];
    r.exact(&mut magic)
        .map_err(|_| invalid("not an EXR file (too short for the magic number)"))?;
    if magic != [0x76, 0x2f, 0x31, 0x01] {
        return Err(invalid("not an EXR file (wrong magic number)"));
    }
    let mut version = [0u8; 4];
    r.exact(&mut version)?;
    if version[0] != 2 {
        return Err(invalid(format!(
            "EXR version {}: only version 2 exists",
            version[0]
        )));
    }
    let mut attributes = Vec::new();
    loop {
        let start = r.position;
        let name = r.name("an attribute name")?;
        if name.is_empty() {
            return Ok(RawHeader {
                attributes,
                end: start,
            });
        }
        let type_name = r.name("an attribute type name")?;
        let mut size = [0u8; 4];
        r.exact(&mut size)?;
        let size = i32::from_le_bytes(size);
        let size = usize::try_from(size).map_err(|_| invalid("negative attribute size"))?;
        // Read through `take`, not into a buffer of the declared size: a hostile size must not
        // allocate more than the file holds.
        let mut value = Vec::new();
        (&mut r.inner)
            .take(size as u64)
            .read_to_end(&mut value)
            .map_err(Error::Io)?;
        if value.len() != size {
            return Err(invalid("the file ends inside its header"));
        }
        r.position += size;
        attributes.push(RawAttribute {
            name,
            type_name,
            value,
            span: start..r.position,
        });
    }
}

/// Rewrites the header of an encoded single-part EXR so that the attributes named in `order`
/// come in that order, in place of where they were (they must be the last ones of the header:
/// the exr crate writes its `other` attributes last). The header keeps its length, so the
/// offset table after it stays valid.
///
/// # Errors
///
/// [`Error::Invalid`] when `bytes` does not parse, a name of `order` is missing, or the named
/// attributes are not the header's last ones: a bug of the caller, never of the file's data.
pub(super) fn reorder_last_attributes(bytes: &[u8], order: &[&[u8]]) -> Result<Vec<u8>, Error> {
    let header = read_first_header(bytes)?;
    let tail = header.attributes.len().checked_sub(order.len());
    let Some(tail) = tail else {
        return Err(invalid("fewer attributes than names to order"));
    };
    let last = &header.attributes[tail..];
    let mut out = Vec::with_capacity(bytes.len());
    let first = last.first().map_or(header.end, |a| a.span.start);
    out.extend_from_slice(&bytes[..first]);
    for name in order {
        let record = last
            .iter()
            .find(|a| a.name == *name)
            .ok_or_else(|| invalid("an attribute to order is not among the last ones"))?;
        out.extend_from_slice(&bytes[record.span.clone()]);
    }
    out.extend_from_slice(&bytes[header.end..]);
    if out.len() != bytes.len() {
        return Err(invalid("reordering changed the header's length"));
    }
    Ok(out)
}
