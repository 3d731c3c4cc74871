//! [`GpuScene`]: a [`Geometry`] in storage buffers.

use crate::error::{Error, Result};
use crate::scene::Geometry;
use crate::shaders::Method;

/// Bytes per vertex on the GPU: one `vec4<f32>` (xyz, w unused), because 16-byte loads are
/// markedly faster than three scalar loads on lavapipe (0.48 vs 0.36 G tests/s measured).
pub const VERTEX_BYTES: u64 = 16;
/// Bytes per triangle on the GPU: one `vec4<u32>` (a, b, c, flags: bit 0 = mirrored).
pub const TRIANGLE_BYTES: u64 = 16;

/// Storage buffers holding a scene's world-space vertices and triangles.
///
/// Usage flags: `STORAGE | COPY_DST`. Buffers are reused by [`GpuScene::update`] when the new
/// geometry fits, and grown (never shrunk) when it does not.
pub struct GpuScene {
    pub(crate) positions: wgpu::Buffer,
    pub(crate) triangles: wgpu::Buffer,
    /// The method's per-triangle data (`tri_data`, binding 4), or 16 dummy bytes.
    pub(crate) method_data: wgpu::Buffer,
    /// The method `method_data` was computed for.
    pub(crate) method: Method,
    pub(crate) vertex_count: u32,
    pub(crate) triangle_count: u32,
    /// Bumped on every re-allocation, so casters know to rebuild their bind groups.
    pub(crate) generation: u64,
    /// With a BVH ([`GpuScene::upload_accel`]): `positions` and `triangles` are then the first
    /// bindings of the positions and of the reordered triangles, and the rest is here.
    pub(crate) bvh: Option<crate::gpu::bvh_scene::BvhBuffers>,
}

impl GpuScene {
    /// Uploads `geometry` for the default method ([`Method::Mt97`], which precomputes
    /// nothing). Fails with [`Error::DeviceLimit`], naming the sizes, where a buffer would
    /// exceed the device's `max_storage_buffer_binding_size` or `max_buffer_size`.
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
    ) -> Result<GpuScene> {
        Self::upload_for(device, queue, geometry, Method::default())
    }

    /// Uploads `geometry` with `method`'s per-triangle data ([`Method::precompute`]), for a
    /// [`crate::RayCaster`] of that method. Methods that precompute nothing share one layout,
    /// so such a scene serves any of them.
    pub fn upload_for(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        method: Method,
    ) -> Result<GpuScene> {
        let (vb, tb) = Self::sizes(device, geometry)?;
        let data = method.precompute(geometry);
        Self::check_size(device, "method data", data.len() as u64 * 16, geometry)?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let positions = storage_buffer(device, "tuvcast positions", vb);
        let triangles = storage_buffer(device, "tuvcast triangles", tb);
        let method_data = storage_buffer(
            device,
            "tuvcast method data",
            (data.len() as u64 * 16).max(16),
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "out of memory allocating {vb} + {tb} bytes of scene buffers: {e}"
            )));
        }
        let mut s = GpuScene {
            positions,
            triangles,
            method_data,
            method,
            vertex_count: 0,
            triangle_count: 0,
            generation: next_generation(),
            bvh: None,
        };
        s.write(queue, geometry);
        s.write_method_data(queue, &data);
        Ok(s)
    }

    /// Uploads a loaded [`Scene`](crate::Scene): [`GpuScene::upload`] of [`Scene::geometry`](crate::Scene::geometry).
    pub fn from_scene(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &crate::Scene,
    ) -> Result<GpuScene> {
        Self::upload(device, queue, &scene.geometry())
    }

    /// Bytes allocated for the scene's buffers (at least [`GpuScene::gpu_bytes`]; buffers
    /// grow on [`GpuScene::update`] and are never shrunk), for leak checks.
    pub fn capacity_bytes(&self) -> u64 {
        self.positions.size() + self.triangles.size()
    }

    /// Replaces the geometry (changed transforms or meshes), reusing the buffers where the new
    /// data fits, and recomputes the method data of the method this scene was uploaded for.
    /// A scene with a BVH is rebuilt and re-uploaded with the default [`BuildConfig`].
    ///
    /// [`BuildConfig`]: crate::accel::BuildConfig
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
    ) -> Result<()> {
        if self.bvh.is_some() {
            *self = GpuScene::upload_accel(
                device,
                queue,
                geometry,
                crate::gpu::bvh_scene::Accel::Bvh,
                &Default::default(),
                self.method,
            )?;
            return Ok(());
        }
        let (vb, tb) = Self::sizes(device, geometry)?;
        let data = self.method.precompute(geometry);
        let db = data.len() as u64 * 16;
        Self::check_size(device, "method data", db, geometry)?;
        if db > self.method_data.size() {
            let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
            self.method_data = storage_buffer(device, "tuvcast method data", db);
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(Error::Gpu(format!(
                    "out of memory growing the method data buffer: {e}"
                )));
            }
            self.generation = next_generation();
        }
        if vb > self.positions.size() || tb > self.triangles.size() {
            let grow = |need: u64, have: u64| need.max(have + have / 2);
            let max = device.limits().max_storage_buffer_binding_size;
            let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
            if vb > self.positions.size() {
                self.positions = storage_buffer(
                    device,
                    "tuvcast positions",
                    grow(vb, self.positions.size()).min(max),
                );
            }
            if tb > self.triangles.size() {
                self.triangles = storage_buffer(
                    device,
                    "tuvcast triangles",
                    grow(tb, self.triangles.size()).min(max),
                );
            }
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(Error::Gpu(format!(
                    "out of memory growing scene buffers: {e}"
                )));
            }
            self.generation = next_generation();
        }
        self.write(queue, geometry);
        self.write_method_data(queue, &data);
        Ok(())
    }

    fn check_size(device: &wgpu::Device, what: &str, n: u64, g: &Geometry) -> Result<()> {
        let l = device.limits();
        let max = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
        if n > max {
            return Err(Error::DeviceLimit(format!(
                "the {what} buffer needs {n} bytes, but the device allows {max} per storage binding ({} triangles)",
                g.triangles.len()
            )));
        }
        Ok(())
    }

    fn write_method_data(&self, queue: &wgpu::Queue, data: &[[f32; 4]]) {
        if !data.is_empty() {
            queue.write_buffer(&self.method_data, 0, bytemuck::cast_slice(data));
        }
    }

    /// The method whose per-triangle data this scene holds.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Whether a caster of `method` can use this scene: the same method, or two methods that
    /// both precompute nothing.
    pub fn serves(&self, method: Method) -> bool {
        self.method == method
            || (self.method.vec4s_per_triangle() == 0 && method.vec4s_per_triangle() == 0)
    }

    /// The shaders run without naga's bounds checks (see `gpu::pass`), so every index is
    /// checked here, and non-finite positions (which would give NaN hits) are refused.
    pub(crate) fn validate(g: &Geometry) -> Result<()> {
        let n = g.positions.len() as u64;
        if let Some((i, t)) = g
            .triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&k| k as u64 >= n))
        {
            return Err(Error::InvalidArgument(format!(
                "triangle {i} has indices {t:?}, but there are only {n} vertices"
            )));
        }
        if let Some((i, p)) = g.positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "vertex {i} is not finite: {p}"
            )));
        }
        Ok(())
    }

    fn sizes(device: &wgpu::Device, g: &Geometry) -> Result<(u64, u64)> {
        Self::validate(g)?;
        if g.positions.len() > u32::MAX as usize || g.triangles.len() >= u32::MAX as usize {
            return Err(Error::DeviceLimit(format!(
                "{} vertices / {} triangles: ids are 32-bit",
                g.positions.len(),
                g.triangles.len()
            )));
        }
        // A zero-sized buffer cannot be bound: keep one element.
        let vb = (g.positions.len().max(1) as u64) * VERTEX_BYTES;
        let tb = (g.triangles.len().max(1) as u64) * TRIANGLE_BYTES;
        let l = device.limits();
        let max = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
        for (what, n) in [("vertex", vb), ("triangle", tb)] {
            if n > max {
                return Err(Error::DeviceLimit(format!(
                    "the {what} buffer needs {n} bytes, but the device allows {max} per storage binding \
                     ({} vertices, {} triangles)",
                    g.positions.len(),
                    g.triangles.len()
                )));
            }
        }
        Ok((vb, tb))
    }

    fn write(&mut self, queue: &wgpu::Queue, g: &Geometry) {
        let pos: Vec<[f32; 4]> = g.positions.iter().map(|p| [p.x, p.y, p.z, 1.0]).collect();
        let tris: Vec<[u32; 4]> = g
            .triangles
            .iter()
            .zip(g.mirrored.iter().chain(std::iter::repeat(&false)))
            .map(|(t, &m)| [t[0], t[1], t[2], u32::from(m)])
            .collect();
        if !pos.is_empty() {
            queue.write_buffer(&self.positions, 0, bytemuck::cast_slice(&pos));
        }
        if !tris.is_empty() {
            queue.write_buffer(&self.triangles, 0, bytemuck::cast_slice(&tris));
        }
        self.vertex_count = g.positions.len() as u32;
        self.triangle_count = g.triangles.len() as u32;
    }

    pub fn triangle_count(&self) -> u32 {
        self.triangle_count
    }
    pub fn vertex_count(&self) -> u32 {
        self.vertex_count
    }
    /// Bytes the scene's data occupies on the GPU (not counting buffer slack), all in: the
    /// method's per-triangle data, and with a BVH its nodes and id map.
    pub fn gpu_bytes(&self) -> u64 {
        let bvh = self.bvh.as_ref().map_or(0, |b| {
            b.info.node_count as u64 * 32 + self.triangle_count as u64 * 4
        });
        self.vertex_count as u64 * VERTEX_BYTES
            + self.triangle_count as u64
                * (TRIANGLE_BYTES + self.method.extra_bytes_per_triangle() as u64)
            + bvh
    }
}

fn storage_buffer(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

pub(crate) fn next_generation() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}
