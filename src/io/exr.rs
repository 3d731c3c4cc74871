//! OpenEXR images of `float32` channels, written and read with the exr crate.

use std::io::Cursor;
use std::path::Path;

use super::read::read_file;
use crate::error::{Error, Result};

/// Encodes a one-layer OpenEXR image of `float32` channels (RLE scan lines, lossless). Each channel holds
/// `width * height` samples, rows top-down. Channels are stored sorted by name, as EXR requires.
pub fn encode_exr(width: u32, height: u32, channels: &[(&str, &[f32])]) -> Result<Vec<u8>> {
    use exr::prelude::{
        AnyChannel, AnyChannels, Blocks, Compression, Encoding, FlatSamples, Image, LineOrder,
        SmallVec, Text, WritableImage,
    };
    let n = width as usize * height as usize;
    if n == 0 {
        return Err(Error::InvalidArgument(
            "an EXR image needs at least one pixel".into(),
        ));
    }
    if channels.is_empty() {
        return Err(Error::InvalidArgument(
            "an EXR image needs at least one channel".into(),
        ));
    }
    let mut list = Vec::with_capacity(channels.len());
    for (name, data) in channels {
        if data.len() != n {
            return Err(Error::InvalidArgument(format!(
                "EXR channel {name}: {width}×{height} needs {n} samples, got {}",
                data.len()
            )));
        }
        let text = Text::new_or_none(*name).ok_or_else(|| {
            Error::InvalidArgument(format!("EXR channel name {name:?} is not valid"))
        })?;
        list.push(AnyChannel::new(text, FlatSamples::F32(data.to_vec())));
    }
    // RLE, chosen by measurement (issue 13: writing was longer than casting). On the 2048×1536
    // files of the 1M sphere (this machine, best of 3, the exr crate's parallel compression):
    // depth.exr none 24 ms / 25.2 MB, RLE 54 ms / 18.7 MB, ZIPS 243 ms / 11.5 MB, ZIP 330 ms /
    // 10.4 MB, PIZ 299 ms / 8.4 MB; bary.exr none 24 ms / 25.2 MB, RLE 46 ms / 12.0 MB, ZIPS
    // 201 ms / 11.8 MB, ZIP 225 ms / 11.7 MB. ZIP and PIZ cost 4–10× RLE's time for files 10–55 %
    // smaller; no compression saves RLE's 22–30 ms per file but writes 6.5 and 13.2 MB more,
    // which the page-cache copy (~0.5 GB/s here) spends again. All are lossless.
    let encoding = Encoding {
        compression: Compression::RLE,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let image = Image::from_encoded_channels(
        (width as usize, height as usize),
        encoding,
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    let mut cursor = Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut cursor)
        .map_err(|e| Error::InvalidArgument(format!("cannot encode EXR: {e}")))?;
    Ok(cursor.into_inner())
}

/// The `float32` channels of the first layer of an EXR file, by name.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrImage {
    pub width: usize,
    pub height: usize,
    /// `(name, samples)`, sorted by name; samples row-major, rows top-down.
    pub channels: Vec<(String, Vec<f32>)>,
}

impl ExrImage {
    /// The samples of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
    /// The channel names, sorted.
    pub fn channel_names(&self) -> Vec<&str> {
        self.channels.iter().map(|(n, _)| n.as_str()).collect()
    }
}

/// Reads the first layer of an EXR file (its full-resolution level): every `float32` channel,
/// and `float16` channels widened to `f32`; `uint32` channels are left out.
pub fn read_exr(path: &Path) -> Result<ExrImage> {
    read_file(path, decode_exr)
}

/// [`read_exr`] from memory; the error is a bare reason.
pub fn decode_exr(bytes: &[u8]) -> std::result::Result<ExrImage, String> {
    use exr::prelude::{read, FlatSamples, ReadChannels, ReadLayers};
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| format!("not a readable EXR file: {e}"))?;
    let layer = image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let n = width * height;
    let mut channels = Vec::new();
    for ch in &layer.channel_data.list {
        let name = ch.name.to_string();
        let samples: Vec<f32> = match &ch.sample_data {
            FlatSamples::F32(v) => v.clone(),
            FlatSamples::F16(v) => v.iter().map(|s| s.to_f32()).collect(),
            FlatSamples::U32(_) => continue,
        };
        if samples.len() != n {
            return Err(format!(
                "EXR channel {name} has {} samples for {width}×{height} pixels (subsampled channels are not supported)",
                samples.len()
            ));
        }
        channels.push((name, samples));
    }
    channels.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(ExrImage {
        width,
        height,
        channels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_reads_with_the_exr_crate_directly() {
        // Independent of decode_exr: the plain exr API sees the same channels and values.
        let data: Vec<f32> = (0..6).map(|i| i as f32 * 0.5).collect();
        let bytes = encode_exr(3, 2, &[("T", &data)]).unwrap();
        use exr::prelude::*;
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(&bytes))
            .unwrap();
        assert_eq!(image.layer_data.len(), 1);
        let layer = &image.layer_data[0];
        assert_eq!(layer.size, Vec2(3, 2));
        let ch = &layer.channel_data.list[0];
        assert_eq!(ch.name.to_string(), "T");
        match &ch.sample_data {
            FlatSamples::F32(v) => assert_eq!(v, &data),
            other => panic!("expected f32 samples, got {other:?}"),
        }
    }
}
