//! Reading GPU buffers back: one map-and-read ([`read_buffer`]), with typed ([`read_pod`]) and
//! row-padded texture-copy ([`copy_rows`] records it, [`read_rows`] reads it) forms on top.

use crate::error::{Error, Result};

/// Maps the first `bytes` of a `MAP_READ` buffer, waits for the GPU, hands the mapped bytes
/// to `f`, and unmaps.
fn with_mapped<T>(
    device: &wgpu::Device,
    buf: &wgpu::Buffer,
    bytes: u64,
    f: impl FnOnce(&[u8]) -> T,
) -> Result<T> {
    let slice = buf.slice(..bytes);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    super::pipeline::wait(device)?;
    rx.recv()
        .map_err(|_| Error::Gpu("readback callback dropped".into()))?
        .map_err(|e| Error::Gpu(format!("mapping the readback buffer: {e}")))?;
    let out = {
        let data = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(format!("reading the readback buffer: {e:?}")))?;
        f(&data)
    };
    buf.unmap();
    Ok(out)
}

/// The whole content of a `MAP_READ` buffer.
pub fn read_buffer(device: &wgpu::Device, buf: &wgpu::Buffer) -> Result<Vec<u8>> {
    with_mapped(device, buf, buf.size(), <[u8]>::to_vec)
}

/// The first `n` `T`s of a `MAP_READ` buffer.
pub fn read_pod<T: bytemuck::Pod>(
    device: &wgpu::Device,
    buf: &wgpu::Buffer,
    n: usize,
) -> Result<Vec<T>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let bytes = (n * std::mem::size_of::<T>()) as u64;
    with_mapped(device, buf, bytes, bytemuck::pod_collect_to_vec)
}

/// Bytes per row of a texture copy: `width × bytes_per_pixel`, padded up to wgpu's required
/// 256-byte alignment (`COPY_BYTES_PER_ROW_ALIGNMENT`).
pub fn padded_row_bytes(width: u32, bytes_per_pixel: u32) -> u32 {
    let row = width * bytes_per_pixel;
    row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// A `MAP_READ | COPY_DST` buffer that holds a `width × height` texture copy of
/// `bytes_per_pixel` per texel, with its rows padded ([`padded_row_bytes`]), and the copy of
/// `tex` into it recorded in `enc`: what [`read_rows`] reads back once `enc` is submitted.
pub fn copy_rows(
    device: &wgpu::Device,
    enc: &mut wgpu::CommandEncoder,
    tex: &wgpu::Texture,
    bytes_per_pixel: u32,
) -> wgpu::Buffer {
    let (w, h) = (tex.width(), tex.height());
    let buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("tuvcast readback"),
        size: padded_row_bytes(w, bytes_per_pixel) as u64 * h as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    enc.copy_texture_to_buffer(
        tex.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row_bytes(w, bytes_per_pixel)),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    buf
}

/// A texture copy's rows read back with the row padding stripped: tightly packed rows,
/// top-down.
pub fn read_rows(
    device: &wgpu::Device,
    buf: &wgpu::Buffer,
    width: u32,
    height: u32,
    bpp: u32,
) -> Result<Vec<u8>> {
    let padded = padded_row_bytes(width, bpp) as usize;
    let row = (width * bpp) as usize;
    with_mapped(device, buf, buf.size(), |data| {
        let mut out = Vec::with_capacity(row * height as usize);
        for r in 0..height as usize {
            out.extend_from_slice(&data[r * padded..r * padded + row]);
        }
        out
    })
}
