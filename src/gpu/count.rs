//! [`RayCounter`]: the all-hits count pass over explicit rays (`shaders/cast_count.wgsl`),
//! used by the accuracy and stability suites. Per ray it returns the method's nearest hit, how
//! many triangles it reports hit, and how many tests gave non-finite output.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::error::{Error, Result};
use crate::gpu::pass::{params_entry_sized, storage_entry};
use crate::gpu::scene::GpuScene;
use crate::shaders::{self, Method};

/// WGSL `CountParams`. KEEP IN SYNC with shaders/cast_count.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct CountParams {
    pub ray_count: u32,
    pub tri_first: u32,
    pub tri_count: u32,
    pub first_chunk: u32,
    pub t_min: f32,
    pub t_max: f32,
    pub _pad: [u32; 2],
}

/// WGSL `CountOut`: one ray's result. KEEP IN SYNC with shaders/cast_count.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct CountOut {
    /// Nearest hit (t_max on a miss).
    pub t: f32,
    pub u: f32,
    pub v: f32,
    /// Nearest triangle, `MISS_ID` on a miss.
    pub id: u32,
    /// Triangles reported hit with t_min < t < t_max.
    pub count: u32,
    /// Tests that reported a hit with a non-finite t, u or v.
    pub nonfinite: u32,
    pub _pad: [u32; 2],
}

/// A ray in f32, exactly as the shader receives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray32 {
    pub orig: Vec3,
    pub dir: Vec3,
}

const STRIDE: u64 = 256;
/// Triangles per dispatch (lavapipe's per-invocation loop limit is 65,535).
const CHUNK: u32 = 32_768;

/// The count pipeline for one method.
pub struct RayCounter {
    method: Method,
    pipeline: wgpu::ComputePipeline,
}

impl RayCounter {
    pub fn new(device: &wgpu::Device, method: Method) -> Result<RayCounter> {
        method.check(device)?;
        let src = shaders::compose(method, shaders::CAST_COUNT);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        // SAFETY: as in gpu::pass: every index is in range (ray and triangle ranges come from
        // the host, triangle indices are validated by GpuScene), and every loop is bounded.
        let module = unsafe {
            device.create_shader_module_trusted(
                wgpu::ShaderModuleDescriptor { label: Some("tuvcast count"), source: wgpu::ShaderSource::Wgsl(src.into()) },
                wgpu::ShaderRuntimeChecks::unchecked(),
            )
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tuvcast count"),
            entries: &[
                params_entry_sized(std::mem::size_of::<CountParams>() as u64),
                storage_entry(1, true),
                storage_entry(2, true),
                storage_entry(3, false),
                storage_entry(4, true),
                storage_entry(5, true),
            ],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tuvcast count"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("tuvcast count"),
            layout: Some(&pl),
            module: &module,
            entry_point: Some("cast_count"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!("creating the {} count pipeline: {e}", method.name())));
        }
        Ok(RayCounter { method, pipeline })
    }

    pub fn method(&self) -> Method {
        self.method
    }

    /// Casts `rays` against `scene` (uploaded for this method) and reads the results back.
    pub fn run(&self, device: &wgpu::Device, queue: &wgpu::Queue, scene: &GpuScene, rays: &[Ray32], t_min: f32, t_max: f32) -> Result<Vec<CountOut>> {
        if !scene.serves(self.method) {
            return Err(Error::InvalidArgument(format!(
                "the scene was uploaded for {}, not {}",
                scene.method().name(),
                self.method.name()
            )));
        }
        let n = rays.len().max(1) as u64;
        let storage = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        let ray_data: Vec<[f32; 4]> = rays
            .iter()
            .flat_map(|r| [[r.orig.x, r.orig.y, r.orig.z, 0.0], [r.dir.x, r.dir.y, r.dir.z, 0.0]])
            .collect();
        let ray_buf = storage("tuvcast count rays", n * 32, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST);
        if !ray_data.is_empty() {
            queue.write_buffer(&ray_buf, 0, bytemuck::cast_slice(&ray_data));
        }
        let out_size = n * std::mem::size_of::<CountOut>() as u64;
        let out = storage("tuvcast count out", out_size, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let readback = storage("tuvcast count readback", out_size, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        let tris = scene.triangle_count();
        let chunks: Vec<(u32, u32)> = if tris == 0 {
            vec![(0, 0)]
        } else {
            (0..tris.div_ceil(CHUNK)).map(|c| (c * CHUNK, CHUNK.min(tris - c * CHUNK))).collect()
        };
        let mut bytes = vec![0u8; chunks.len() * STRIDE as usize];
        for (i, &(first, count)) in chunks.iter().enumerate() {
            let p = CountParams { ray_count: rays.len() as u32, tri_first: first, tri_count: count, first_chunk: u32::from(i == 0), t_min, t_max, _pad: [0; 2] };
            bytes[i * STRIDE as usize..][..std::mem::size_of::<CountParams>()].copy_from_slice(bytemuck::bytes_of(&p));
        }
        let params = storage("tuvcast count params", bytes.len() as u64, wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST);
        queue.write_buffer(&params, 0, &bytes);
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast count"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &params,
                        offset: 0,
                        size: wgpu::BufferSize::new(std::mem::size_of::<CountParams>() as u64),
                    }),
                },
                wgpu::BindGroupEntry { binding: 1, resource: scene.positions.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: scene.triangles.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: out.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: scene.method_data.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 5, resource: ray_buf.as_entire_binding() },
            ],
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        for i in 0..chunks.len() {
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tuvcast count") });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tuvcast count"), timestamp_writes: None });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bg, &[(i as u64 * STRIDE) as u32]);
                pass.dispatch_workgroups((rays.len() as u32).div_ceil(64).max(1), 1, 1);
            }
            if i + 1 == chunks.len() {
                enc.copy_buffer_to_buffer(&out, 0, &readback, 0, out_size);
            }
            queue.submit([enc.finish()]);
            device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(e.to_string()));
        }
        let v = read_buffer(device, &readback)?;
        let mut all: Vec<CountOut> = bytemuck::pod_collect_to_vec(&v);
        all.truncate(rays.len());
        Ok(all)
    }
}

/// Maps a MAP_READ buffer and copies its content out.
pub(crate) fn read_buffer(device: &wgpu::Device, buf: &wgpu::Buffer) -> Result<Vec<u8>> {
    let slice = buf.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
    rx.recv()
        .map_err(|_| Error::Gpu("readback callback dropped".into()))?
        .map_err(|e| Error::Gpu(format!("mapping the readback buffer: {e}")))?;
    let out = slice.get_mapped_range().map_err(|e| Error::Gpu(format!("reading the readback buffer: {e:?}")))?.to_vec();
    buf.unmap();
    Ok(out)
}
