//! [`GpuScene`]: a [`Geometry`] in storage buffers, with its acceleration (one enum,
//! `SceneAccel`): a plain triangle list, or a BVH ([`bvh`]). Validation and packing, shared by
//! both, are in [`mod@pack`]; what to upload with is [`UploadOptions`].

pub mod bvh;
mod generation;
pub mod pack;
pub mod two_level;

pub use bvh::{
    bvh_gpu_bytes, BvhInfo, LEAF_VERTEX_BYTES, NODE_BINDINGS, TRIANGLE_BINDINGS, VERTEX_BINDINGS,
    WIDE_BINDINGS,
};
pub(crate) use generation::Stamp;
pub use pack::{pack, Packed, TRIANGLE_BYTES, VERTEX_BYTES};
pub use two_level::TwoLevelBytes;

use generation::Generation;

use crate::accel::{Accel, BuildConfig, Bvh, CheckedBvh, TwoLevel};
use crate::error::{Error, Result};
use crate::gpu::kit::bind::{entry, POSITIONS, TRIANGLES, TRI_DATA};
use crate::gpu::kit::buffers::{binding_max, create, grown_size, upload_bytes};
use crate::gpu::kit::scoped;
use crate::methods::Method;
use crate::scene::Geometry;

/// How a scene is uploaded: its acceleration, and how a BVH is built. Apart from the pass's
/// [`RayCasterOptions`](crate::RayCasterOptions): a pass casts with whatever the scene holds.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct UploadOptions {
    /// The acceleration ([`Accel::Auto`]: by triangle count, and for a [`Scene`](crate::Scene)
    /// by how often its meshes repeat).
    pub accel: Accel,
    /// How a BVH is built (the flat one, and each mesh's in two levels).
    pub bvh_build: BuildConfig,
    /// The most triangles the flattened form of a [`Scene`](crate::Scene) may hold
    /// ([`GpuScene::upload_scene`]); [`Accel::Auto`] goes two-level past it. The default is
    /// the loader's `Limits::max_triangles`.
    pub max_flat_triangles: u64,
    /// The most vertices the flattened form may hold (the loader's `Limits::max_vertices`).
    pub max_flat_vertices: u64,
}

impl Default for UploadOptions {
    fn default() -> Self {
        let l = crate::Limits::default();
        UploadOptions {
            accel: Accel::default(),
            bvh_build: BuildConfig::default(),
            max_flat_triangles: l.max_triangles,
            max_flat_vertices: l.max_vertices,
        }
    }
}

crate::builder::with_fields!(UploadOptions {
    with_bvh_build: bvh_build: BuildConfig,
    with_max_flat_triangles: max_flat_triangles: u64,
    with_max_flat_vertices: max_flat_vertices: u64,
});

impl UploadOptions {
    /// The default build with acceleration `accel` (a constructor: `#[non_exhaustive]`, so
    /// outside the crate start here or from `default()`, and add `with_bvh_build`).
    pub fn with_accel(accel: Accel) -> UploadOptions {
        UploadOptions {
            accel,
            ..Default::default()
        }
    }
}

/// What a scene is searched with.
pub(crate) enum SceneAccel {
    /// Every triangle, in chunks.
    List,
    /// A BVH: `GpuScene::positions` / `triangles` are then the first bindings of the positions
    /// and of the reordered triangles, and the rest is here.
    Bvh(Box<bvh::BvhBuffers>),
}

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
    pub(crate) accel: SceneAccel,
    /// Bumped by every [`GpuScene::update`]; passes that cache bind groups keep a
    /// [`Stamp`] of it and refuse to encode with stale ones.
    generation: Generation,
    /// How the BVH was built, to rebuild it alike on [`GpuScene::update`] (the default for a
    /// BVH the caller built).
    bvh_build: BuildConfig,
    /// Two levels: the host's structure, kept to rebuild the top level in place
    /// ([`GpuScene::set_instance_transforms`]).
    two_level: Option<Box<TwoLevel>>,
    /// Per instance id, its first flattened triangle id, then the total (u32 each): what the
    /// resolve pass bisects for the instance target. One instance for a bare `Geometry`.
    pub(crate) instance_first: wgpu::Buffer,
}

/// The instance table of [`GpuScene::instance_first`] for `scene`: each instance id's first
/// flattened triangle id, then the total.
fn instance_table(scene: &crate::Scene) -> Vec<u32> {
    let ranges = scene.instance_ranges();
    let mut v: Vec<u32> = (ranges.iter())
        .map(|r| scene.first_triangle(r.start) as u32)
        .collect();
    v.push(scene.first_triangle(scene.instances().len()) as u32);
    v
}

const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_DST);

/// The instance table of a bare geometry: one instance drawing every triangle.
fn one_instance(device: &wgpu::Device, queue: &wgpu::Queue, g: &Geometry) -> wgpu::Buffer {
    let table = [0u32, g.triangle_count() as u32];
    upload_bytes(
        device,
        queue,
        "tuvcast instance table",
        bytemuck::cast_slice(&table),
    )
}

impl GpuScene {
    /// Uploads `geometry` for the default method ([`Method::Mt`], which precomputes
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
        let what = || format!("out of memory allocating {vb} + {tb} bytes of scene buffers");
        let mut s = scoped(device, wgpu::ErrorFilter::OutOfMemory, what, || {
            Ok(GpuScene {
                positions: create(device, "tuvcast positions", vb, STORAGE),
                triangles: create(device, "tuvcast triangles", tb, STORAGE),
                method_data: create(
                    device,
                    "tuvcast method data",
                    (data.len() as u64 * 16).max(16),
                    STORAGE,
                ),
                method,
                vertex_count: 0,
                triangle_count: 0,
                accel: SceneAccel::List,
                generation: Generation::default(),
                bvh_build: BuildConfig::default(),
                two_level: None,
                instance_first: one_instance(device, queue, geometry),
            })
        })?;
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

    /// Uploads a loaded [`Scene`](crate::Scene) for `opts.accel`, resolved for the scene
    /// ([`Accel::resolve_scene`]): flattened ([`Scene::geometry_within`](crate::Scene::geometry_within)
    /// with `opts.max_flat_*`, then [`GpuScene::upload_accel`]) or in two levels, each mesh
    /// held once (src/accel/two_level).
    pub fn upload_scene(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &crate::Scene,
        opts: &UploadOptions,
        method: Method,
    ) -> Result<GpuScene> {
        match opts.accel.resolve_scene(scene, opts.max_flat_triangles) {
            Accel::TwoLevel => {
                let two = TwoLevel::build(scene, &opts.bvh_build)?;
                let mut s = Self::upload_two_level(device, queue, two, method)?;
                s.bvh_build = opts.bvh_build;
                Ok(s)
            }
            a => {
                let g = scene.geometry_within(opts.max_flat_triangles, opts.max_flat_vertices)?;
                let flat = UploadOptions { accel: a, ..*opts };
                let mut s = Self::upload_accel(device, queue, &g, &flat, method)?;
                let table = instance_table(scene);
                s.instance_first = upload_bytes(
                    device,
                    queue,
                    "tuvcast instance table",
                    bytemuck::cast_slice(&table),
                );
                Ok(s)
            }
        }
    }

    /// Uploads `geometry` for `opts.accel` (resolved by triangle count when [`Accel::Auto`]).
    /// With a BVH, builds it on the host (`opts.bvh_build`, rayon) and uploads positions,
    /// reordered triangles, nodes and the id map, split over bindings where one is too small;
    /// the plain triangle list is then not uploaded.
    pub fn upload_accel(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        opts: &UploadOptions,
        method: Method,
    ) -> Result<GpuScene> {
        match opts.accel.resolve(geometry.triangle_count()) {
            Accel::Bvh => {
                let bvh = Bvh::build(geometry, &opts.bvh_build)?;
                let mut s = Self::upload_bvh_for(device, queue, geometry, &bvh, method)?;
                s.bvh_build = opts.bvh_build;
                Ok(s)
            }
            _ => Self::upload_for(device, queue, geometry, method),
        }
    }

    /// [`GpuScene::upload_bvh_for`] for the default method ([`Method::Mt`]).
    pub fn upload_bvh(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        bvh: &Bvh,
    ) -> Result<GpuScene> {
        Self::upload_bvh_for(device, queue, geometry, bvh, Method::default())
    }

    /// Uploads `geometry` with a BVH built over it (by [`Bvh::build`] on this geometry, or
    /// assembled with [`Bvh::from_parts`]), and `method`'s per-triangle data computed from the
    /// REORDERED triangles (the shader's `intersect` gets the reordered index as `tri`).
    ///
    /// The shaders run unchecked, so the BVH is checked against `geometry` first
    /// ([`CheckedBvh::new`]): a BVH of another geometry, or a malformed one, fails with
    /// [`Error::InvalidBvh`] naming the first fault.
    pub fn upload_bvh_for(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
        bvh: &Bvh,
        method: Method,
    ) -> Result<GpuScene> {
        Self::upload_checked_bvh(device, queue, &CheckedBvh::new(bvh, geometry)?, method)
    }

    /// [`GpuScene::upload_bvh_for`] with a BVH already checked against its geometry.
    pub fn upload_checked_bvh(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        checked: &CheckedBvh<'_>,
        method: Method,
    ) -> Result<GpuScene> {
        let geometry = checked.geometry();
        let up = bvh::upload(device, queue, checked, method)?;
        Ok(GpuScene {
            positions: up.positions,
            triangles: up.triangles,
            method_data: up.method_data,
            method,
            // The inline vertices: three per triangle (gpu/scene/bvh.rs).
            vertex_count: 3 * geometry.triangle_count() as u32,
            triangle_count: geometry.triangle_count() as u32,
            accel: SceneAccel::Bvh(Box::new(up.buffers)),
            generation: Generation::default(),
            bvh_build: BuildConfig::default(),
            two_level: None,
            instance_first: one_instance(device, queue, geometry),
        })
    }

    /// Bytes allocated for the scene's buffers (at least [`GpuScene::gpu_bytes`]; buffers
    /// grow on [`GpuScene::update`] and are never shrunk), for leak checks.
    pub fn capacity_bytes(&self) -> u64 {
        self.positions.size() + self.triangles.size() + self.method_data.size()
    }

    /// Replaces the geometry (changed transforms or meshes), reusing the buffers where the new
    /// data fits, and recomputes the method data of the method this scene was uploaded for.
    /// On an error the previous geometry stays in place.
    /// A scene with a BVH is rebuilt from `geometry` and re-uploaded, with the [`BuildConfig`]
    /// it was uploaded with ([`GpuScene::upload_accel`]; the default where the caller built
    /// the BVH), so the scene's BVH is always one built on its own geometry.
    ///
    /// Bumps [`GpuScene::generation`]: a [`crate::RayCaster`] or [`crate::RayBatch`] prepared
    /// before then refuses to encode ([`Error::InvalidArgument`]) until prepared again, as its
    /// bind groups hold the old buffers.
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &Geometry,
    ) -> Result<()> {
        if self.is_bvh() {
            let opts = UploadOptions::with_accel(Accel::Bvh).with_bvh_build(self.bvh_build);
            let mut fresh = GpuScene::upload_accel(device, queue, geometry, &opts, self.method)?;
            // The same scene to its passes: keep the counter their stamps share.
            std::mem::swap(&mut fresh.generation, &mut self.generation);
            *self = fresh;
            self.generation.bump();
            return Ok(());
        }
        let packed = pack(geometry, &device.limits())?;
        let (vb, tb) = (packed.vertex_buffer_bytes(), packed.triangle_buffer_bytes());
        let data = self.method.precompute(geometry);
        let db = data.len() as u64 * 16;
        Self::check_size(device, "method data", db, geometry)?;
        let max = binding_max(&device.limits());
        let grown = |need: u64, old: &wgpu::Buffer, label: &str| {
            (need > old.size())
                .then(|| create(device, label, grown_size(need, old.size(), max), STORAGE))
        };
        let what = || "out of memory growing scene buffers".to_string();
        let (positions, triangles, method_data) =
            scoped(device, wgpu::ErrorFilter::OutOfMemory, what, || {
                Ok((
                    grown(vb, &self.positions, "tuvcast positions"),
                    grown(tb, &self.triangles, "tuvcast triangles"),
                    grown(db, &self.method_data, "tuvcast method data"),
                ))
            })?;
        if let Some(p) = positions {
            self.positions = p;
        }
        if let Some(t) = triangles {
            self.triangles = t;
        }
        if let Some(d) = method_data {
            self.method_data = d;
        }
        self.write(queue, &packed);
        self.write_method_data(queue, &data);
        self.instance_first = one_instance(device, queue, geometry);
        self.generation.bump();
        Ok(())
    }

    /// How many times [`GpuScene::update`] has changed this scene (0 after upload).
    pub fn generation(&self) -> u64 {
        self.generation.get()
    }

    /// What a pass keeps with the bind groups it builds from this scene.
    pub(crate) fn stamp(&self) -> Stamp {
        self.generation.stamp()
    }

    fn check_size(device: &wgpu::Device, what: &str, n: u64, g: &Geometry) -> Result<()> {
        let max = binding_max(&device.limits());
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

    /// An [`Error::InvalidArgument`] unless the scene [serves](GpuScene::serves) `method`;
    /// `what` names the caller ("caster", "batch", ...).
    pub(crate) fn check_serves(&self, method: Method, what: &str) -> Result<()> {
        if self.serves(method) {
            return Ok(());
        }
        Err(Error::InvalidArgument(format!(
            "the scene was uploaded for the {} method, but this {what} runs {}, which needs its own \
             per-triangle data: upload with GpuScene::upload_for(.., Method::{:?})",
            self.method.name(),
            method.name(),
            method
        )))
    }

    pub fn triangle_count(&self) -> u32 {
        self.triangle_count
    }
    pub fn vertex_count(&self) -> u32 {
        self.vertex_count
    }
    /// Bytes the scene's data occupies on the GPU (not counting buffer slack), all in: the
    /// method's per-triangle data, with a BVH its nodes, their escape indices, wide nodes and id map, and in
    /// two levels the instances (held triangles and vertices: each mesh once).
    pub fn gpu_bytes(&self) -> u64 {
        let bvh = self.bvh_info().map_or(0, |b| {
            b.node_count as u64 * (32 + bvh::ESCAPE_BYTES)
                + self.triangle_count as u64 * 4
                + b.wide_nodes as u64 * bvh::WIDE_NODE_BYTES
        });
        let instances = self
            .two_level
            .as_ref()
            .map_or(0, |t| t.instances().len() as u64 * bvh::INSTANCE_BYTES);
        self.vertex_count as u64 * VERTEX_BYTES
            + self.triangle_count as u64
                * (TRIANGLE_BYTES + self.method.extra_bytes_per_triangle() as u64)
            + bvh
            + instances
    }

    /// The scene's acceleration: [`Accel::TwoLevel`], [`Accel::Bvh`] or [`Accel::None`].
    pub fn accel(&self) -> Accel {
        match self.accel {
            SceneAccel::Bvh(_) if self.two_level.is_some() => Accel::TwoLevel,
            SceneAccel::Bvh(_) => Accel::Bvh,
            SceneAccel::List => Accel::None,
        }
    }

    /// The host's two levels, where the scene has them (the point queries' instance
    /// transforms, src/gpu/points/).
    pub(crate) fn two_level_host(&self) -> Option<&TwoLevel> {
        self.two_level.as_deref()
    }

    /// Whether the scene is two-level (its passes run the two-level kernels).
    pub fn is_two_level(&self) -> bool {
        self.two_level.is_some()
    }

    /// The most steps one ray's stackless walk of this scene can take, which bounds the
    /// continuation's dispatches (src/gpu/budget.rs): nodes and triangles for one BVH,
    /// [`TwoLevel::walk_bound`] for two levels.
    pub(crate) fn walk_steps(&self) -> u64 {
        match (&self.two_level, self.bvh_info()) {
            (Some(two), _) => two.walk_bound(),
            (None, Some(b)) => b.node_count as u64 + self.triangle_count as u64,
            (None, None) => 0,
        }
    }

    pub(crate) fn is_bvh(&self) -> bool {
        matches!(self.accel, SceneAccel::Bvh(_))
    }

    /// The BVH's node count, depth and build time, where the scene has one.
    pub fn bvh_info(&self) -> Option<BvhInfo> {
        match &self.accel {
            SceneAccel::Bvh(b) => Some(b.info),
            SceneAccel::List => None,
        }
    }

    /// The scene's bind-group entries in the binding map ([`crate::gpu::kit::bind`]):
    /// positions (1), triangles (2), `tri_data` (4), and with a BVH 6..=12.
    pub(crate) fn bind_entries(&self) -> Vec<wgpu::BindGroupEntry<'_>> {
        let mut v = vec![
            entry(POSITIONS, self.positions.as_entire_binding()),
            entry(TRIANGLES, self.triangles.as_entire_binding()),
            entry(TRI_DATA, self.method_data.as_entire_binding()),
        ];
        if let SceneAccel::Bvh(b) = &self.accel {
            v.extend(b.bind_entries());
        }
        v
    }
}
