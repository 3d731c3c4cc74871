//! PNG images: the 16-bit previews streamed row by row with the png crate (no image-sized
//! buffer: each row is drawn, byte-swapped to PNG's big-endian order and compressed as it
//! comes), 8-bit images written and every PNG read with the image crate.

use std::io::Write;
use std::path::Path;

use super::read::read_file;
use crate::error::{Error, Result};

/// Encodes a 16-bit grey PNG (`data.len() == width * height`).
pub fn encode_png_luma16(width: u32, height: u32, data: &[u16]) -> Result<Vec<u8>> {
    encode_slice(width, height, 1, data)
}

/// Encodes a 16-bit RGB PNG from interleaved samples (`data.len() == 3 * width * height`).
pub fn encode_png_rgb16(width: u32, height: u32, data: &[u16]) -> Result<Vec<u8>> {
    encode_slice(width, height, 3, data)
}

/// [`write_png16`] of samples already in memory, into a new buffer.
fn encode_slice(width: u32, height: u32, channels: u8, data: &[u16]) -> Result<Vec<u8>> {
    let row_len = width as usize * usize::from(channels);
    let n = row_len * height as usize;
    if data.len() != n {
        return Err(Error::InvalidArgument(format!(
            "PNG {width}×{height}×{channels} needs {n} samples, got {}",
            data.len()
        )));
    }
    let mut buf = Vec::new();
    write_png16(&mut buf, width, height, channels, |y, row| {
        row.copy_from_slice(&data[y * row_len..][..row_len])
    })?;
    Ok(buf)
}

/// Writes a 16-bit PNG of `channels` samples per pixel (1 grey, 3 RGB) to `w`, one row at a
/// time: `row(y, samples)` fills row `y` (top-down) with its `width * channels` samples. Only
/// one row of samples and one of bytes are held, so a preview costs no image-sized buffer
/// (issue 13: the image crate copies the whole image to swap its bytes, then compresses it
/// into memory before writing). The settings are [`PREVIEW_COMPRESSION`] and
/// [`PREVIEW_FILTER`].
pub fn write_png16(
    w: &mut dyn Write,
    width: u32,
    height: u32,
    channels: u8,
    mut row: impl FnMut(usize, &mut [u16]),
) -> Result<()> {
    let colour = match channels {
        1 => ::png::ColorType::Grayscale,
        3 => ::png::ColorType::Rgb,
        _ => {
            return Err(Error::InvalidArgument(format!(
                "a 16-bit PNG preview has 1 or 3 channels, not {channels}"
            )))
        }
    };
    if width == 0 || height == 0 {
        return Err(Error::InvalidArgument(format!(
            "PNG {width}×{height} has no pixels"
        )));
    }
    let err = |e: ::png::EncodingError| Error::InvalidArgument(format!("cannot encode PNG: {e}"));
    let mut enc = ::png::Encoder::new(w, width, height);
    enc.set_color(colour);
    enc.set_depth(::png::BitDepth::Sixteen);
    enc.set_compression(PREVIEW_COMPRESSION);
    enc.set_filter(PREVIEW_FILTER);
    let mut writer = enc.write_header().map_err(err)?;
    let mut stream = writer.stream_writer_with_size(IDAT_BYTES).map_err(err)?;
    let row_len = width as usize * usize::from(channels);
    let mut samples = vec![0u16; row_len];
    let mut bytes = vec![0u8; 2 * row_len];
    for y in 0..height as usize {
        row(y, &mut samples);
        for (b, s) in bytes.chunks_exact_mut(2).zip(&samples) {
            b.copy_from_slice(&s.to_be_bytes());
        }
        stream
            .write_all(&bytes)
            .map_err(|e| Error::InvalidArgument(format!("cannot write PNG: {e}")))?;
    }
    stream.finish().map_err(err)?;
    // The image end (IEND), with its error: a dropped writer would write it and drop the error.
    writer.finish().map_err(err)
}

/// The previews' deflate: fdeflate, the fastest that still compresses. On the 2048×1536
/// `bary.png` of the 1M sphere (`tuvcast bench cli`'s scene, this machine, best of 3, the
/// samples already drawn): 15–24 ms for 11.1–11.6 MB by filter, where storing them
/// uncompressed takes 15–16 ms for 18.9 MB (the larger write costs more than it saves) and the
/// image crate's encoder of old 32 ms for 11.1 MB.
pub const PREVIEW_COMPRESSION: ::png::Compression = ::png::Compression::Fast;

/// The previews' row filter: Up, the fastest of the measured ones with fdeflate (see
/// [`PREVIEW_COMPRESSION`]): 14.9 ms for 11.62 MB, against Adaptive's 24.3 ms for 11.07 MB
/// (Sub 16.6 ms, 11.48 MB; Paeth 24.2 ms, 11.06 MB; none 15.9 ms, 12.00 MB).
pub const PREVIEW_FILTER: ::png::Filter = ::png::Filter::Up;

/// Bytes per IDAT chunk: large enough that the chunk headers and CRCs cost nothing, small
/// enough that the chunk buffer is no image-sized allocation.
const IDAT_BYTES: usize = 1 << 20;

/// Encodes an 8-bit RGB PNG from interleaved samples (used for diff heat maps).
pub fn encode_png_rgb8(width: u32, height: u32, data: &[u8]) -> Result<Vec<u8>> {
    let n = width as usize * height as usize * 3;
    if width == 0 || height == 0 || data.len() != n {
        return Err(Error::InvalidArgument(format!(
            "PNG {width}×{height}×3 needs {n} samples, got {}",
            data.len()
        )));
    }
    let mut buf = Vec::new();
    image::ImageBuffer::<image::Rgb<u8>, &[u8]>::from_raw(width, height, data)
        .expect("length checked")
        .write_with_encoder(image::codecs::png::PngEncoder::new_with_quality(
            &mut buf,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Adaptive,
        ))
        .map_err(|e| Error::InvalidArgument(format!("cannot encode PNG: {e}")))?;
    Ok(buf)
}

/// A PNG image as 16-bit samples.
#[derive(Clone, Debug, PartialEq)]
pub struct PngImage {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA).
    pub channels: u8,
    /// 8 or 16: the file's sample depth. Samples keep their value (0..=255 for 8-bit files).
    pub bit_depth: u8,
    /// Interleaved samples, row-major, rows top-down.
    pub data: Vec<u16>,
}

impl PngImage {
    /// The largest sample value of this bit depth (255 or 65535).
    pub fn max_value(&self) -> u16 {
        if self.bit_depth == 8 {
            255
        } else {
            u16::MAX
        }
    }
    /// Names of the samples of a pixel: `Y`, `YA`, `RGB` or `RGBA`, one letter each.
    pub fn channel_names(&self) -> &'static [&'static str] {
        match self.channels {
            1 => &["Y"],
            2 => &["Y", "A"],
            3 => &["R", "G", "B"],
            _ => &["R", "G", "B", "A"],
        }
    }
}

/// Reads an 8- or 16-bit PNG (grey, grey+alpha, RGB or RGBA; palette images are expanded to RGB(A)
/// 8-bit).
pub fn read_png(path: &Path) -> Result<PngImage> {
    read_file(path, decode_png)
}

/// [`read_png`] from memory; the error is a bare reason.
pub fn decode_png(bytes: &[u8]) -> std::result::Result<PngImage, String> {
    use image::DynamicImage as D;
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| format!("not a readable PNG file: {e}"))?;
    let (width, height) = (img.width(), img.height());
    let widen = |v: &[u8]| v.iter().map(|&x| u16::from(x)).collect::<Vec<u16>>();
    let (channels, bit_depth, data) = match &img {
        D::ImageLuma8(b) => (1, 8, widen(b.as_raw())),
        D::ImageLumaA8(b) => (2, 8, widen(b.as_raw())),
        D::ImageRgb8(b) => (3, 8, widen(b.as_raw())),
        D::ImageRgba8(b) => (4, 8, widen(b.as_raw())),
        D::ImageLuma16(b) => (1, 16, b.as_raw().clone()),
        D::ImageLumaA16(b) => (2, 16, b.as_raw().clone()),
        D::ImageRgb16(b) => (3, 16, b.as_raw().clone()),
        D::ImageRgba16(b) => (4, 16, b.as_raw().clone()),
        other => return Err(format!("unsupported PNG colour type {:?}", other.color())),
    };
    Ok(PngImage {
        width,
        height,
        channels,
        bit_depth,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_reader_reads_8_bit() {
        let mut buf = Vec::new();
        image::ImageBuffer::<image::Rgb<u8>, Vec<u8>>::from_raw(2, 1, vec![1, 2, 3, 250, 251, 252])
            .unwrap()
            .write_with_encoder(image::codecs::png::PngEncoder::new(&mut buf))
            .unwrap();
        let p = decode_png(&buf).unwrap();
        assert_eq!((p.channels, p.bit_depth, p.max_value()), (3, 8, 255));
        assert_eq!(p.data, vec![1, 2, 3, 250, 251, 252]);
    }
}
