//! [`GpuScene`]: a [`Geometry`] in storage buffers.

use crate::error::{Error, Result};
use crate::methods::Method;
use crate::scene::Geometry;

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
    /// The method's per-triangle data (`tri_data`), or 16 dummy bytes.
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

/// The CPU side of an upload: the validated contents of the two storage buffers, as
/// [`pack`] builds them. Pure host code, so it can be tested and fuzzed without a device.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Packed {
    /// One `vec4<f32>` per vertex (xyz, w = 1).
    pub positions: Vec<[f32; 4]>,
    /// One `vec4<u32>` per triangle (a, b, c, flags: bit 0 = mirrored).
    pub triangles: Vec<[u32; 4]>,
}

impl Packed {
    /// Size of the vertex buffer to allocate: a zero-sized buffer cannot be bound, so at least
    /// one element.
    pub fn vertex_buffer_bytes(&self) -> u64 {
        self.positions.len().max(1) as u64 * VERTEX_BYTES
    }
    /// Size of the triangle buffer to allocate (at least one element).
    pub fn triangle_buffer_bytes(&self) -> u64 {
        self.triangles.len().max(1) as u64 * TRIANGLE_BYTES
    }
}

/// Validates `g` and packs it into the layout the shaders read. Fails with
/// [`Error::InvalidArgument`] on an index that is not below the vertex count or a non-finite
/// position (the shaders run without bounds checks, see `gpu::pass`), and with
/// [`Error::DeviceLimit`], before allocating, where a buffer would exceed `limits`'
/// `max_storage_buffer_binding_size` or `max_buffer_size`, or where ids would not fit 32 bits.
pub fn pack(g: &Geometry, limits: &wgpu::Limits) -> Result<Packed> {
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
    if g.positions.len() as u64 > u32::MAX as u64 || g.triangles.len() as u64 >= u32::MAX as u64 {
        return Err(Error::DeviceLimit(format!(
            "{} vertices / {} triangles: ids are 32-bit",
            g.positions.len(),
            g.triangles.len()
        )));
    }
    let vb = (g.positions.len().max(1) as u64) * VERTEX_BYTES;
    let tb = (g.triangles.len().max(1) as u64) * TRIANGLE_BYTES;
    let max = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    for (what, bytes) in [("vertex", vb), ("triangle", tb)] {
        if bytes > max {
            return Err(Error::DeviceLimit(format!(
                "the {what} buffer needs {bytes} bytes, but the device allows {max} per storage binding \
                 ({} vertices, {} triangles)",
                g.positions.len(),
                g.triangles.len()
            )));
        }
    }
    let positions = g.positions.iter().map(|p| [p.x, p.y, p.z, 1.0]).collect();
    let triangles = g
        .triangles
        .iter()
        .zip(g.mirrored.iter().chain(std::iter::repeat(&false)))
        .map(|(t, &m)| [t[0], t[1], t[2], u32::from(m)])
        .collect();
    Ok(Packed {
        positions,
        triangles,
    })
}

impl GpuScene {
    /// Uploads `geometry` for the default method ([`Method::Mt97`], which precomputes
    /// nothing). Fails with [`Error::DeviceLimit`], naming the sizes, where a buffer would
    /// exceed the device's `max_storage_buffer_binding_size` or `max_buffer_size`, and with
    /// [`Error::Gpu`] where the device runs out of memory allocating them.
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
        let packed = pack(geometry, &device.limits())?;
        let (vb, tb) = (packed.vertex_buffer_bytes(), packed.triangle_buffer_bytes());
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
        s.write(queue, &packed);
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
        self.positions.size() + self.triangles.size() + self.method_data.size()
    }

    /// Replaces the geometry (changed transforms or meshes), reusing the buffers where the new
    /// data fits, and recomputes the method data of the method this scene was uploaded for.
    /// On an error the previous geometry stays in place.
    /// A scene with a BVH is rebuilt and re-uploaded with the default
    /// [`BuildConfig`](crate::accel::BuildConfig).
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
                crate::accel::Accel::Bvh,
                &Default::default(),
                self.method,
            )?;
            return Ok(());
        }
        let packed = pack(geometry, &device.limits())?;
        let (vb, tb) = (packed.vertex_buffer_bytes(), packed.triangle_buffer_bytes());
        let data = self.method.precompute(geometry);
        let db = data.len() as u64 * 16;
        Self::check_size(device, "method data", db, geometry)?;
        let l = device.limits();
        let max = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
        let grow = |need: u64, have: u64| need.max(have + have / 2).min(max);
        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let positions = (vb > self.positions.size())
            .then(|| storage_buffer(device, "tuvcast positions", grow(vb, self.positions.size())));
        let triangles = (tb > self.triangles.size())
            .then(|| storage_buffer(device, "tuvcast triangles", grow(tb, self.triangles.size())));
        let method_data = (db > self.method_data.size()).then(|| {
            storage_buffer(
                device,
                "tuvcast method data",
                grow(db, self.method_data.size()),
            )
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "out of memory growing scene buffers: {e}"
            )));
        }
        let grew = positions.is_some() || triangles.is_some() || method_data.is_some();
        if let Some(p) = positions {
            self.positions = p;
        }
        if let Some(t) = triangles {
            self.triangles = t;
        }
        if let Some(d) = method_data {
            self.method_data = d;
        }
        if grew {
            self.generation = next_generation();
        }
        self.write(queue, &packed);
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

    fn write(&mut self, queue: &wgpu::Queue, p: &Packed) {
        if !p.positions.is_empty() {
            queue.write_buffer(&self.positions, 0, bytemuck::cast_slice(&p.positions));
        }
        if !p.triangles.is_empty() {
            queue.write_buffer(&self.triangles, 0, bytemuck::cast_slice(&p.triangles));
        }
        self.vertex_count = p.positions.len() as u32;
        self.triangle_count = p.triangles.len() as u32;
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
