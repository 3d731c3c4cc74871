//! [`PointQuery::run`]: the one-call form of the point query (slices in, a `Vec` out), for the
//! CLI, the tests and the Python package: uploads the points, records and submits the query
//! (with further continuation rounds while a two-level scene's points are pending), reads the
//! results back. Splits batches that would exceed one storage binding.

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
        let max = (device.limits().max_storage_buffer_binding_size / POINT_OUT_BYTES).max(1);
        let mut out = Vec::with_capacity(points.len());
        for block in points.chunks(max as usize) {
            out.extend(self.run_block(device, queue, scene, points_scene, block)?);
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
