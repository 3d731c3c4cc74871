//! [`PointQuery::run`]: the one-call form of the point query (slices in, a `Vec` out), for the
//! CLI, the tests and the Python package: uploads the points, records and submits the query
//! (with further continuation rounds while a two-level scene's points are pending), reads the
//! results back. Splits batches that would exceed one storage binding.
//!
//! The points are cast in Morton order (of their box) and the answers put back in the caller's
//! order: neighbouring invocations then walk neighbouring parts of the tree, which a SIMD
//! group (lavapipe's 8 or 16 lanes, a GPU's warp) runs far faster than scattered points. Each
//! point's answer does not depend on the order (see [`super`]), so the bits are the same.

use super::{PointIn, PointOut, PointQuery, PointScene, POINT_OUT_BYTES};
use crate::error::Result;
use crate::gpu::kit::{create, read_pod, upload_bytes, wait};
use crate::gpu::scene::GpuScene;

impl PointQuery {
    /// The query for every point of `points` (world space), in order. Non-finite points get
    /// NaN distances and `u32::MAX` ids; over an empty scene every distance is +inf.
    pub fn run(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        points_scene: &PointScene,
        points: &[[f32; 3]],
    ) -> Result<Vec<PointOut>> {
        let order = morton_order(points);
        let sorted: Vec<[f32; 3]> = order.iter().map(|&i| points[i as usize]).collect();
        let max = (device.limits().max_storage_buffer_binding_size / POINT_OUT_BYTES).max(1);
        let mut res = Vec::with_capacity(points.len());
        for block in sorted.chunks(max as usize) {
            res.extend(self.run_block(device, queue, scene, points_scene, block)?);
        }
        let mut out = vec![PointOut::default(); points.len()];
        for (&i, r) in order.iter().zip(res) {
            out[i as usize] = r;
        }
        Ok(out)
    }

    fn run_block(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        points_scene: &PointScene,
        points: &[[f32; 3]],
    ) -> Result<Vec<PointOut>> {
        let n = points.len();
        let input: Vec<PointIn> = points.iter().map(|&p| PointIn::new(p)).collect();
        let inbuf = upload_bytes(
            device,
            queue,
            "tuvcast points",
            bytemuck::cast_slice(&input),
        );
        use wgpu::BufferUsages as U;
        let bytes = (n as u64 * POINT_OUT_BYTES).max(16);
        let outbuf = create(device, "tuvcast point out", bytes, U::STORAGE | U::COPY_SRC);
        let read = create(
            device,
            "tuvcast point readback",
            bytes,
            U::MAP_READ | U::COPY_DST,
        );
        self.prepare(
            device,
            queue,
            scene,
            points_scene,
            &inbuf,
            n as u32,
            &outbuf,
        )?;
        let mut enc = device.create_command_encoder(&Default::default());
        self.encode(&mut enc)?;
        if !self.is_complete() {
            self.copy_pending(&mut enc);
        }
        queue.submit([enc.finish()]);
        if !self.is_complete() {
            while self.read_pending(device)? {
                let mut enc = device.create_command_encoder(&Default::default());
                self.encode_continuation(&mut enc)?;
                self.copy_pending(&mut enc);
                queue.submit([enc.finish()]);
            }
        }
        let mut enc = device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(&outbuf, 0, &read, 0, bytes);
        queue.submit([enc.finish()]);
        wait(device)?;
        read_pod(device, &read, n)
    }
}

/// Spreads the low 10 bits of `x` to every third bit.
fn spread(x: u32) -> u32 {
    let mut x = x & 0x3ff;
    x = (x | (x << 16)) & 0x030000ff;
    x = (x | (x << 8)) & 0x0300f00f;
    x = (x | (x << 4)) & 0x030c30c3;
    (x | (x << 2)) & 0x09249249
}

/// The indices of `points` in the Morton order of a 1024³ grid over their finite box (stable,
/// so equal codes keep their order; non-finite points go last).
fn morton_order(points: &[[f32; 3]]) -> Vec<u32> {
    let finite = |p: &[f32; 3]| p.iter().all(|x| x.is_finite());
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in points.iter().filter(|p| finite(p)) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let code = |p: &[f32; 3]| -> u32 {
        if !finite(p) {
            return u32::MAX;
        }
        let c = |k: usize| {
            let ext = (hi[k] - lo[k]) as f64;
            let t = if ext > 0.0 {
                (p[k] - lo[k]) as f64 / ext
            } else {
                0.0
            };
            spread((t * 1023.0).clamp(0.0, 1023.0) as u32)
        };
        c(0) | (c(1) << 1) | (c(2) << 2)
    };
    let mut keyed: Vec<(u32, u32)> = (points.iter().enumerate())
        .map(|(i, p)| (code(p), i as u32))
        .collect();
    keyed.sort_by_key(|&(c, _)| c);
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_order_is_a_permutation_that_groups_neighbours() {
        let pts: Vec<[f32; 3]> = (0..1000)
            .map(|i| [(i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32])
            .chain([[f32::NAN, 0.0, 0.0]])
            .collect();
        let o = morton_order(&pts);
        let mut seen = o.clone();
        seen.sort();
        assert_eq!(seen, (0..pts.len() as u32).collect::<Vec<_>>());
        assert_eq!(*o.last().unwrap(), 1000, "the non-finite point last");
        // The first eight are one 2x2x2 cell.
        for &i in &o[..8] {
            assert!(
                pts[i as usize].iter().all(|&x| x < 2.0),
                "{:?}",
                pts[i as usize]
            );
        }
    }
}
