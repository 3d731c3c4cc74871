//! PNG images, 8- or 16-bit, written and read with the image crate.

use std::path::Path;

use super::read::read_file;
use crate::error::{Error, Result};

/// Encodes a 16-bit grey PNG (`data.len() == width * height`).
pub fn encode_png_luma16(width: u32, height: u32, data: &[u16]) -> Result<Vec<u8>> {
    encode::<image::Luma<u16>>(width, height, data)
}

/// Encodes a 16-bit RGB PNG from interleaved samples (`data.len() == 3 * width * height`).
pub fn encode_png_rgb16(width: u32, height: u32, data: &[u16]) -> Result<Vec<u8>> {
    encode::<image::Rgb<u16>>(width, height, data)
}

/// Encodes an 8-bit RGB PNG from interleaved samples (used for diff heat maps).
pub fn encode_png_rgb8(width: u32, height: u32, data: &[u8]) -> Result<Vec<u8>> {
    encode::<image::Rgb<u8>>(width, height, data)
}

/// Encodes interleaved samples of pixel type `P` with the image crate's PNG encoder.
fn encode<P>(width: u32, height: u32, data: &[P::Subpixel]) -> Result<Vec<u8>>
where
    P: image::Pixel + image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
{
    let channels = usize::from(P::CHANNEL_COUNT);
    let n = width as usize * height as usize * channels;
    if width == 0 || height == 0 || data.len() != n {
        return Err(Error::InvalidArgument(format!(
            "PNG {width}×{height}×{channels} needs {n} samples, got {}",
            data.len()
        )));
    }
    let mut buf = Vec::new();
    image::ImageBuffer::<P, &[P::Subpixel]>::from_raw(width, height, data)
        .expect("length checked")
        .write_with_encoder(fast_encoder(&mut buf))
        .map_err(|e| Error::InvalidArgument(format!("cannot encode PNG: {e}")))?;
    Ok(buf)
}

/// The PNG encoder of the previews: fast deflate (fdeflate) with adaptive filters, named here
/// rather than left to the crate's default. On a 2048×1536 `bary.png` (this machine, one run)
/// it took 67 ms for 7.8 MB; the default level took 802 ms for 3.2 MB, level 1 149 ms, and
/// the fixed filters (Sub, Up, Paeth) were within 10 ms of adaptive. Previews are for people,
/// so speed wins over size.
fn fast_encoder<W: std::io::Write>(w: W) -> image::codecs::png::PngEncoder<W> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    PngEncoder::new_with_quality(w, CompressionType::Fast, FilterType::Adaptive)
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
