//! Accessors read with every bound checked (glTF 2.0 §3.6.2): the element size from the
//! component type and the element type, the stride (tight, or the view's `byteStride`, at
//! least one element and at most 252 bytes), and the last element's end within the view,
//! whose end lies within its buffer, all in checked arithmetic. The values are converted to
//! `f32` (normalized integers as §3.11 defines) or `u32` indices. Sparse accessors and
//! accessors without a view (all zeros) are refused with a message.

use gltf::accessor::{DataType, Dimensions};

use super::{GltfError, GltfFile};

/// The bytes of an accessor's elements: element `i` starts at `bytes[i * stride..]`.
struct Elements<'a> {
    bytes: &'a [u8],
    stride: usize,
    count: usize,
    data_type: DataType,
    components: usize,
    normalized: bool,
}

fn components(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

fn type_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

impl GltfFile {
    fn elements(&self, index: usize, what: &str) -> Result<Elements<'_>, GltfError> {
        let accessor = self
            .document
            .accessors()
            .nth(index)
            .ok_or_else(|| self.invalid(format!("{what}: accessor {index} does not exist")))?;
        let bad = |m: String| self.invalid(format!("{what} (accessor {index}): {m}"));
        if accessor.sparse().is_some() {
            return Err(bad("sparse accessors are not supported".into()));
        }
        let view = accessor
            .view()
            .ok_or_else(|| bad("an accessor without a bufferView is not supported".into()))?;
        let data_type = accessor.data_type();
        let components = components(accessor.dimensions());
        if matches!(
            accessor.dimensions(),
            Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4
        ) && data_type != DataType::F32
        {
            return Err(bad("matrices must be float".into()));
        }
        let element = type_size(data_type) * components;
        let buffer = &self.buffers[view.buffer().index()];
        let view_end = view
            .offset()
            .checked_add(view.length())
            .filter(|&e| e <= buffer.len())
            .ok_or_else(|| {
                bad(format!(
                    "buffer view {} (bytes {} + {}) runs past the end of buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    buffer.len()
                ))
            })?;
        let view_bytes = &buffer[view.offset()..view_end];
        let stride = view.stride().unwrap_or(element);
        if stride < element || stride > 252 {
            return Err(bad(format!(
                "byteStride {stride} is not between the element size {element} and 252"
            )));
        }
        let count = accessor.count();
        let needed = if count == 0 {
            Some(0)
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|n| n.checked_add(element))
                .and_then(|n| n.checked_add(accessor.offset()))
        };
        match needed {
            Some(n) if n <= view_bytes.len() => {}
            _ => {
                return Err(bad(format!(
                    "{count} elements of {element} bytes every {stride} from byte {} do not \
                     fit in buffer view {} ({} bytes)",
                    accessor.offset(),
                    view.index(),
                    view_bytes.len()
                )));
            }
        }
        Ok(Elements {
            bytes: &view_bytes[accessor.offset()..],
            stride,
            count,
            data_type,
            components,
            normalized: accessor.normalized(),
        })
    }

    /// The element type's component count of accessor `index` (1 for scalars, 3 for VEC3).
    ///
    /// # Errors
    ///
    /// The accessor does not exist.
    pub fn components(&self, index: usize) -> Result<usize, GltfError> {
        let a = self
            .document
            .accessors()
            .nth(index)
            .ok_or_else(|| self.invalid(format!("accessor {index} does not exist")))?;
        Ok(components(a.dimensions()))
    }

    /// Accessor `index`'s values as `f32`, flat (`count × components`), which must be
    /// `components` per element. Floats are read as they are; normalized integers map to
    /// `[0, 1]` (unsigned) or `[-1, 1]` (signed) as §3.11 says; other integers convert exactly.
    /// `what` names the use in messages ("positions of mesh 0 primitive 1").
    ///
    /// # Errors
    ///
    /// The accessor is of another element type, sparse, without a view, or out of its
    /// buffer's bounds; a value is not finite.
    pub fn floats(
        &self,
        index: usize,
        components: usize,
        what: &str,
    ) -> Result<Vec<f32>, GltfError> {
        let e = self.elements(index, what)?;
        if e.components != components {
            return Err(self.invalid(format!(
                "{what} (accessor {index}): {} components per element, expected {components}",
                e.components
            )));
        }
        let size = type_size(e.data_type);
        let mut out = Vec::with_capacity(e.count * components);
        for i in 0..e.count {
            let el = &e.bytes[i * e.stride..];
            for c in 0..components {
                let b = &el[c * size..(c + 1) * size];
                let v = match (e.data_type, e.normalized) {
                    (DataType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                    (DataType::U8, true) => b[0] as f32 / 255.0,
                    (DataType::I8, true) => (b[0] as i8 as f32 / 127.0).max(-1.0),
                    (DataType::U16, true) => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
                    (DataType::I16, true) => {
                        (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0)
                    }
                    (DataType::U8, false) => b[0] as f32,
                    (DataType::I8, false) => b[0] as i8 as f32,
                    (DataType::U16, false) => u16::from_le_bytes([b[0], b[1]]) as f32,
                    (DataType::I16, false) => i16::from_le_bytes([b[0], b[1]]) as f32,
                    (DataType::U32, _) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
                };
                if !v.is_finite() {
                    return Err(self.invalid(format!(
                        "{what} (accessor {index}): element {i} is not finite ({v})"
                    )));
                }
                out.push(v);
            }
        }
        Ok(out)
    }

    /// Accessor `index`'s values as indices: scalar unsigned bytes, shorts or ints.
    ///
    /// # Errors
    ///
    /// As [`GltfFile::floats`]; the accessor is not of unsigned scalars.
    pub fn indices(&self, index: usize, what: &str) -> Result<Vec<u32>, GltfError> {
        let e = self.elements(index, what)?;
        if e.components != 1 || e.normalized {
            return Err(self.invalid(format!(
                "{what} (accessor {index}): indices must be unnormalized scalars"
            )));
        }
        let mut out = Vec::with_capacity(e.count);
        for i in 0..e.count {
            let b = &e.bytes[i * e.stride..];
            out.push(match e.data_type {
                DataType::U8 => b[0] as u32,
                DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                _ => {
                    return Err(self.invalid(format!(
                        "{what} (accessor {index}): indices must be unsigned bytes, shorts or ints"
                    )));
                }
            });
        }
        Ok(out)
    }
}
