//! NumPy `.npy` arrays, written and read with npyz: the element types a render uses (`float32`,
//! `uint32`, `uint8`) in C order.

use std::io::Write;
use std::path::Path;

use super::read::read_file;
use crate::error::{Error, Result};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for u32 {}
    impl Sealed for u8 {}
}

/// Element types [`encode_npy`] writes: `f32` (`<f4`), `u32` (`<u4`), `u8` (`|u1`).
pub trait NpyElement: sealed::Sealed + npyz::AutoSerialize + bytemuck::Pod {
    /// The NumPy `descr` of the element, little-endian.
    const DESCR: &'static str;
}
impl NpyElement for f32 {
    const DESCR: &'static str = "'<f4'";
}
impl NpyElement for u32 {
    const DESCR: &'static str = "'<u4'";
}
impl NpyElement for u8 {
    const DESCR: &'static str = "'|u1'";
}

/// The NPY version-1 preamble of a C-order array of `shape`: magic, version, header length
/// and the header dict, padded with spaces and a newline so the data starts 64-byte aligned.
/// Byte for byte what npyz writes (tested), so files are the same as before this writer.
fn npy_preamble(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: String = shape.iter().map(|d| format!("{d}, ")).collect();
    let mut dict = format!("{{'descr': {descr}, 'fortran_order': False, 'shape': ({dims}), }}");
    // 10 bytes come before the dict: magic (6), version (2), header length (2).
    let pad = 64 - 1 - (dict.len() + 10) % 64;
    dict.extend(std::iter::repeat_n(' ', pad));
    dict.push('\n');
    let mut out = Vec::with_capacity(10 + dict.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes a C-order NPY (version 1) array of `shape` to `w`. `data.len()` must equal the product
/// of `shape`. The elements go out as they lie in memory (one `write_all` of the slice, no
/// per-element conversion or copy) on a little-endian host; a big-endian one swaps them
/// through npyz.
pub fn write_npy<T: NpyElement>(mut w: impl Write, shape: &[usize], data: &[T]) -> Result<()> {
    let n: usize = shape.iter().product();
    if n != data.len() {
        return Err(Error::InvalidArgument(format!(
            "NPY shape {shape:?} needs {n} elements, got {}",
            data.len()
        )));
    }
    let io = |e: std::io::Error| Error::InvalidArgument(format!("cannot encode NPY: {e}"));
    if cfg!(target_endian = "little") {
        w.write_all(&npy_preamble(T::DESCR, shape)).map_err(io)?;
        return w.write_all(bytemuck::cast_slice(data)).map_err(io);
    }
    use npyz::WriterBuilder;
    let shape: Vec<u64> = shape.iter().map(|&s| s as u64).collect();
    let mut writer = npyz::WriteOptions::<T>::new()
        .default_dtype()
        .shape(&shape)
        .writer(&mut w)
        .begin_nd()
        .map_err(io)?;
    writer.extend(data.iter().copied()).map_err(io)?;
    writer.finish().map_err(io)?;
    Ok(())
}

/// [`write_npy`] into a new buffer.
pub fn encode_npy<T: NpyElement>(shape: &[usize], data: &[T]) -> Result<Vec<u8>> {
    let mut buf = Vec::new();
    write_npy(&mut buf, shape, data)?;
    Ok(buf)
}

/// The elements of an NPY array read by [`read_npy`].
#[derive(Clone, Debug, PartialEq)]
pub enum NpyData {
    /// `<f4` / `>f4`.
    F32(Vec<f32>),
    /// `<u4` / `>u4`.
    U32(Vec<u32>),
    /// `|u1`, or `|b1` (bool, read as 0/1).
    U8(Vec<u8>),
}

impl NpyData {
    /// The NumPy name of the element type: `float32`, `uint32` or `uint8`.
    pub fn dtype_name(&self) -> &'static str {
        match self {
            NpyData::F32(_) => "float32",
            NpyData::U32(_) => "uint32",
            NpyData::U8(_) => "uint8",
        }
    }
    /// Number of elements.
    pub fn len(&self) -> usize {
        match self {
            NpyData::F32(v) => v.len(),
            NpyData::U32(v) => v.len(),
            NpyData::U8(v) => v.len(),
        }
    }
    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// An NPY array: C-order elements of `shape` (`(H, W)` or `(H, W, C)`).
#[derive(Clone, Debug, PartialEq)]
pub struct NpyArray {
    pub shape: Vec<usize>,
    pub data: NpyData,
}

impl NpyArray {
    /// The array as an NPY file ([`encode_npy`] of its shape and elements).
    pub fn encode(&self) -> Result<Vec<u8>> {
        match &self.data {
            NpyData::F32(v) => encode_npy(&self.shape, v),
            NpyData::U32(v) => encode_npy(&self.shape, v),
            NpyData::U8(v) => encode_npy(&self.shape, v),
        }
    }
}

/// Reads an NPY file of `float32`, `uint32` or `uint8` (or `bool`) elements, 2-D `(H, W)` or 3-D
/// `(H, W, C)`, C order.
pub fn read_npy(path: &Path) -> Result<NpyArray> {
    read_file(path, decode_npy)
}

/// [`read_npy`] from memory; the error is a bare reason.
pub fn decode_npy(bytes: &[u8]) -> std::result::Result<NpyArray, String> {
    use npyz::{DType, TypeChar};
    let npy = npyz::NpyFile::new(bytes).map_err(|e| format!("not a valid NPY file: {e}"))?;
    let shape: Vec<usize> = npy.shape().iter().map(|&s| s as usize).collect();
    if !(2..=3).contains(&shape.len()) {
        return Err(format!(
            "NPY array has shape {shape:?}; expected (H, W) or (H, W, C)"
        ));
    }
    // A Fortran-order array is the same bytes as C order only when it is one row or column.
    let fortran = npy.order() == npyz::Order::Fortran;
    if fortran && (shape.len() == 3 || (shape[0] > 1 && shape[1] > 1)) {
        return Err("NPY array is in Fortran order; save it in C order".into());
    }
    let dtype = npy.dtype();
    let plain = match &dtype {
        DType::Plain(ts) => Some((ts.type_char(), ts.size_field())),
        _ => None,
    };
    let read_err = |e: std::io::Error| format!("cannot read NPY data: {e}");
    let data = match plain {
        Some((TypeChar::Float, 4)) => NpyData::F32(npy.into_vec::<f32>().map_err(read_err)?),
        Some((TypeChar::Uint, 4)) => NpyData::U32(npy.into_vec::<u32>().map_err(read_err)?),
        Some((TypeChar::Uint, 1)) => NpyData::U8(npy.into_vec::<u8>().map_err(read_err)?),
        Some((TypeChar::Bool, 1)) => NpyData::U8(
            npy.into_vec::<bool>()
                .map_err(read_err)?
                .into_iter()
                .map(u8::from)
                .collect(),
        ),
        _ => {
            return Err(format!(
                "NPY dtype {} is not supported (expected float32, uint32, uint8 or bool)",
                dtype.descr()
            ))
        }
    };
    let n: usize = shape.iter().product();
    if data.len() != n {
        return Err(format!(
            "NPY array has {} elements, its shape {shape:?} needs {n}",
            data.len()
        ));
    }
    Ok(NpyArray { shape, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_what_numpy_expects() {
        let bytes = encode_npy(&[3, 4], &[0f32; 12]).unwrap();
        assert_eq!(&bytes[..6], b"\x93NUMPY");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.contains("'descr': '<f4'"), "{header}");
        assert!(header.contains("'fortran_order': False"), "{header}");
        assert!(header.contains("'shape': (3, 4"), "{header}");
        assert_eq!((10 + header_len) % 64, 0, "data must be 64-byte aligned");
        assert_eq!(bytes.len(), 10 + header_len + 12 * 4);

        let u8s = encode_npy(&[2, 2], &[1u8, 0, 1, 1]).unwrap();
        let hl = u16::from_le_bytes([u8s[8], u8s[9]]) as usize;
        assert!(std::str::from_utf8(&u8s[10..10 + hl])
            .unwrap()
            .contains("'|u1'"));
        let u32s = encode_npy(&[1, 2, 2], &[1u32, 2, 3, 4]).unwrap();
        let hl = u16::from_le_bytes([u32s[8], u32s[9]]) as usize;
        let h = std::str::from_utf8(&u32s[10..10 + hl]).unwrap();
        assert!(h.contains("'<u4'") && h.contains("(1, 2, 2"), "{h}");
    }

    /// The direct writer gives the bytes npyz gives, for each element type and rank.
    #[test]
    fn npy_bytes_are_npyz_bytes() {
        fn by_npyz<T: NpyElement>(shape: &[usize], data: &[T]) -> Vec<u8> {
            use npyz::WriterBuilder;
            let shape: Vec<u64> = shape.iter().map(|&s| s as u64).collect();
            let mut buf = Vec::new();
            let mut w = npyz::WriteOptions::<T>::new()
                .default_dtype()
                .shape(&shape)
                .writer(&mut buf)
                .begin_nd()
                .unwrap();
            w.extend(data.iter().copied()).unwrap();
            w.finish().unwrap();
            buf
        }
        let f: Vec<f32> = (0..24).map(|i| i as f32 * 0.5 - 3.0).collect();
        let u: Vec<u32> = (0..24).map(|i| i * 1_000_003).collect();
        let b: Vec<u8> = (0..24).map(|i| (i % 2) as u8).collect();
        for shape in [&[4usize, 6][..], &[2, 6, 2], &[1, 24], &[12345, 1000, 0]] {
            let n: usize = shape.iter().product();
            let (f, u, b) = (&f[..n], &u[..n], &b[..n]);
            assert_eq!(
                encode_npy(shape, f).unwrap(),
                by_npyz(shape, f),
                "{shape:?}"
            );
            assert_eq!(
                encode_npy(shape, u).unwrap(),
                by_npyz(shape, u),
                "{shape:?}"
            );
            assert_eq!(
                encode_npy(shape, b).unwrap(),
                by_npyz(shape, b),
                "{shape:?}"
            );
        }
        let big = vec![0u32; 2048 * 1536];
        assert_eq!(
            encode_npy(&[1536, 2048], &big).unwrap(),
            by_npyz(&[1536, 2048], &big)
        );
    }

    #[test]
    fn npy_shape_must_match() {
        assert!(matches!(
            encode_npy(&[2, 2], &[0f32; 3]),
            Err(Error::InvalidArgument(_))
        ));
    }

    #[test]
    fn npy_rejects_other_dtypes_and_ranks() {
        use npyz::WriterBuilder;
        let mut buf = Vec::new();
        let mut w = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(&[1, 2])
            .writer(&mut buf)
            .begin_nd()
            .unwrap();
        w.extend([1.0, 2.0]).unwrap();
        w.finish().unwrap();
        let e = decode_npy(&buf).unwrap_err();
        assert!(e.contains("<f8"), "{e}");
        let one_d = encode_npy(&[4], &[0f32; 4]).unwrap();
        assert!(decode_npy(&one_d).unwrap_err().contains("shape"));
        assert!(decode_npy(b"not an npy").is_err());
    }
}
