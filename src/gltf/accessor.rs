//! Accessors: one typed, bounds-checked element reader for every attribute and index list, and
//! one component decoder for every component type.
//!
//! Decoded here rather than with the `gltf` crate's reader, because that reader has no
//! normalised-integer positions (KHR_mesh_quantization). Every offset, stride and count is
//! checked in u64 before anything is read or allocated.

use ::gltf::json::{
    self,
    accessor::{ComponentType, Type},
    validation::Checked,
};

use super::Loader;
use crate::error::{Error, Result};

/// An accessor's data, resolved to a byte slice with a stride.
struct View<'b> {
    bytes: &'b [u8],
    offset: usize,
    stride: usize,
}

impl View<'_> {
    /// `count` elements of `elem` bytes, `step` bytes apart, each through `decode` (which gets
    /// exactly one element's bytes). [`Loader::view`] has checked that they are in bounds.
    fn elements<T>(
        &self,
        count: usize,
        elem: usize,
        step: usize,
        decode: impl Fn(&[u8]) -> T,
    ) -> Vec<T> {
        (0..count)
            .map(|e| {
                let at = self.offset + e * step;
                decode(&self.bytes[at..at + elem])
            })
            .collect()
    }
}

impl<'a> Loader<'a> {
    pub(super) fn accessor(&self, ai: usize) -> Result<&'a json::Accessor> {
        self.root
            .accessors
            .get(ai)
            .ok_or_else(|| self.bad(format!("accessor {ai} does not exist")))
    }

    /// Accessor `ai`, read as `role` (named in messages, as `accessor {ai} ({role})`), checked
    /// to have type `ty` (spelt `ty_name`) and a valid component type. Returns the accessor, its
    /// component type and the message prefix.
    pub(super) fn typed_accessor(
        &self,
        ai: usize,
        role: &str,
        ty: Type,
        ty_name: &str,
    ) -> Result<(&'a json::Accessor, ComponentType, String)> {
        let acc = self.accessor(ai)?;
        let here = format!("accessor {ai} ({role})");
        if acc.type_ != Checked::Valid(ty) {
            return Err(self.bad(format!("{here}: type must be {ty_name}")));
        }
        let ct = match acc.component_type {
            Checked::Valid(json::accessor::GenericComponentType(c)) => c,
            Checked::Invalid => return Err(self.bad(format!("{here}: bad componentType"))),
        };
        Ok((acc, ct, here))
    }

    /// Reads `count` elements of `elem` bytes each through `decode` (which gets exactly one
    /// element's bytes), applying sparse substitution; `zero` fills an accessor without a
    /// buffer view. The count is checked against `max_vertices`, and every offset in u64,
    /// before the output is allocated.
    pub(super) fn read_elements<T: Copy>(
        &mut self,
        ai: usize,
        elem: usize,
        decode: impl Fn(&[u8]) -> T,
        zero: T,
    ) -> Result<Vec<T>> {
        let acc = self.accessor(ai)?;
        let count = acc.count.0;
        self.within(
            &format!("accessor {ai} count"),
            count,
            self.limits.max_vertices,
        )?;
        let count = count as usize;
        let mut out: Vec<T> = match acc.buffer_view {
            Some(bv) => {
                let offset = acc.byte_offset.map_or(0, |o| o.0);
                let view = self.view(ai, bv.value(), offset, elem as u64, count as u64)?;
                view.elements(count, elem, view.stride, &decode)
            }
            None => vec![zero; count],
        };
        if let Some(sparse) = &acc.sparse {
            let n = sparse.count.0;
            if n > count as u64 {
                return Err(self.bad(format!(
                    "accessor {ai}: sparse count {n} exceeds the accessor count {count}"
                )));
            }
            let ict = match sparse.indices.component_type {
                Checked::Valid(json::accessor::IndexComponentType(c)) => c,
                Checked::Invalid => {
                    return Err(self.bad(format!("accessor {ai}: bad sparse index componentType")))
                }
            };
            let indices = self.packed(
                ai,
                sparse.indices.buffer_view.value(),
                sparse.indices.byte_offset.0,
                component_size(ict),
                n,
                |b| index(b, ict) as usize,
            )?;
            let values = self.packed(
                ai,
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                elem,
                n,
                &decode,
            )?;
            for (&i, v) in indices.iter().zip(values) {
                if i >= count {
                    return Err(self.bad(format!(
                        "accessor {ai}: sparse index {i} is out of range for {count} elements"
                    )));
                }
                out[i] = v;
            }
        }
        Ok(out)
    }

    /// `n` tightly packed elements of `elem` bytes at `offset` in buffer view `vi`, each
    /// through `decode`: the sparse indices and values of accessor `ai`, whose views have no
    /// byteStride in the spec (one given anyway is checked, then not followed).
    fn packed<T>(
        &mut self,
        ai: usize,
        vi: usize,
        offset: u64,
        elem: usize,
        n: u64,
        decode: impl Fn(&[u8]) -> T,
    ) -> Result<Vec<T>> {
        let view = self.view(ai, vi, offset, elem as u64, n)?;
        Ok(view.elements(n as usize, elem, elem, decode))
    }

    /// Resolves a buffer view for `count` elements of `elem` bytes, and checks that the last
    /// element ends inside both the view and the buffer.
    fn view(
        &mut self,
        ai: usize,
        vi: usize,
        offset: u64,
        elem: u64,
        count: u64,
    ) -> Result<View<'_>> {
        let v =
            self.root.buffer_views.get(vi).ok_or_else(|| {
                self.bad(format!("accessor {ai}: buffer view {vi} does not exist"))
            })?;
        let stride = match v.byte_stride {
            Some(s) if (s.0 as u64) < elem => {
                return Err(self.bad(format!(
                    "buffer view {vi}: byteStride {} is smaller than the element size {elem}",
                    s.0
                )))
            }
            Some(s) => s.0 as u64,
            None => elem,
        };
        let view_off = v.byte_offset.map_or(0, |o| o.0);
        let view_len = v.byte_length.0;
        let needed = if count == 0 {
            offset
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(elem))
                .unwrap_or(u64::MAX)
        };
        if needed > view_len {
            return Err(self.bad(format!(
                "accessor {ai} is out of bounds: it needs {needed} bytes of buffer view {vi}, which has {view_len}"
            )));
        }
        let bi = v.buffer.value();
        let name = self.name;
        let data = self.buffer(bi)?;
        let end = view_off.saturating_add(view_len);
        if end > data.len() as u64 {
            return Err(Error::bad(
                name,
                format!(
                    "buffer view {vi} is out of bounds: it ends at byte {end} of buffer {bi}, which has {}",
                    data.len()
                ),
            ));
        }
        Ok(View {
            bytes: data,
            offset: (view_off + offset) as usize,
            stride: stride as usize,
        })
    }
}

pub(super) fn component_size(ct: ComponentType) -> usize {
    use ComponentType as C;
    match ct {
        C::I8 | C::U8 => 1,
        C::I16 | C::U16 => 2,
        C::U32 | C::F32 => 4,
    }
}

/// The first component in `b`, as stored (little-endian), widened to f64 without loss.
fn component(b: &[u8], ct: ComponentType) -> f64 {
    use ComponentType as C;
    match ct {
        C::I8 => b[0] as i8 as f64,
        C::U8 => b[0] as f64,
        C::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        C::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        C::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        C::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    }
}

/// The first component in `b` as an index. Only the unsigned types are indices (the schema's
/// index component types; the loader refuses others for index accessors), which are exact.
pub(super) fn index(b: &[u8], ct: ComponentType) -> u32 {
    component(b, ct) as u32
}

/// The first component in `b` as a coordinate: a float as it is, an integer normalised where
/// the accessor says so (glTF's normalised integers, KHR_mesh_quantization), else as-is. The
/// integer types that can be coordinates have at most 16 bits, so the f32 value is exact.
pub(super) fn coordinate(b: &[u8], ct: ComponentType, normalized: bool) -> f32 {
    use ComponentType as C;
    let c = component(b, ct) as f32;
    match ct {
        C::F32 => c,
        C::I8 => dequant(c, normalized, 127.0, true),
        C::U8 => dequant(c, normalized, 255.0, false),
        C::I16 => dequant(c, normalized, 32767.0, true),
        C::U16 => dequant(c, normalized, 65535.0, false),
        C::U32 => dequant(c, normalized, u32::MAX as f32, false),
    }
}

/// KHR_mesh_quantization / glTF normalised integers: `max(c / (2^(n−1) − 1), −1)` for signed,
/// `c / (2^n − 1)` for unsigned. Non-normalised integers are used as-is.
fn dequant(c: f32, normalized: bool, max: f32, signed: bool) -> f32 {
    if !normalized {
        c
    } else if signed {
        (c / max).max(-1.0)
    } else {
        c / max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalised_integers_dequantise_as_the_spec_says() {
        assert_eq!(dequant(-128.0, true, 127.0, true), -1.0);
        assert_eq!(dequant(127.0, true, 127.0, true), 1.0);
        assert_eq!(dequant(65535.0, true, 65535.0, false), 1.0);
        assert_eq!(dequant(7.0, false, 255.0, false), 7.0);
    }

    #[test]
    fn components_read_little_endian_for_every_type() {
        use ComponentType as C;
        assert_eq!(coordinate(&[0x80], C::I8, true), -1.0);
        assert_eq!(coordinate(&[0xff], C::U8, false), 255.0);
        assert_eq!(coordinate(&0x7fffi16.to_le_bytes(), C::I16, true), 1.0);
        assert_eq!(coordinate(&0xffffu16.to_le_bytes(), C::U16, true), 1.0);
        assert_eq!(coordinate(&1.5f32.to_le_bytes(), C::F32, true), 1.5);
        assert_eq!(index(&[7, 9], C::U8), 7);
        assert_eq!(index(&0xfffeu16.to_le_bytes(), C::U16), 0xfffe);
        assert_eq!(index(&u32::MAX.to_le_bytes(), C::U32), u32::MAX);
    }
}
