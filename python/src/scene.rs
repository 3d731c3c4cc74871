//! `tuvcast._tuvcast.NativeScene`, the base of `tuvcast.RaycastingScene`: the geometry added
//! so far (one library [`Scene`]), its device, and the scene uploaded for the last (method,
//! accel) a query asked for.
//!
//! One device and queue per scene, made at construction by [`GpuContext::new`] (the library's
//! `initialize_adapter_from_env_or_default` path: `WGPU_ADAPTER_NAME`, `WGPU_BACKEND` work).
//! The upload is made on the first query after an `add_*` call, and kept until the next one
//! or until a query asks for another method or accel. The state sits behind a mutex, so a
//! query runs with the GIL released and calls from several Python threads take turns.

use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tuvcast::gpu::points::{PointQuery, PointScene};
use tuvcast::gpu::rays::hits::scene_is_closed;
use tuvcast::{
    GpuContext, GpuScene, HitCaster, Instance, LoadOptions, Mesh, RayCasterOptions, Renderer,
    Scene, UploadOptions,
};

use crate::arrays::{to_numpy, with_f32_rows};
use crate::camera::Camera;
use crate::errors::{to_py, value_error};
use crate::geometry_ids::Geometries;
use crate::options::{parse_accel, parse_method, Choice};
use crate::queries;
use tuvcast::gpu::points::SignMode;

/// A renderer and the scene uploaded with it, for one [`Choice`], and the queries beyond the
/// nearest hit made on their first use (their pipelines, buffers and, for points, the
/// scene's point side), kept with the upload they were made for.
pub struct Uploaded {
    choice: Choice,
    pub renderer: Renderer,
    pub gpu: GpuScene,
    hits: Option<HitCaster>,
    points: Option<(PointQuery, PointScene)>,
    /// Whether the scene is closed (occupancy's parity or vote), found on first use: a walk
    /// over every edge, too slow to repeat per query.
    closed: Option<bool>,
}

impl Uploaded {
    /// The hit caster (any, count, list, occupancy) for this upload's method, with what it
    /// runs on.
    pub fn hits(&mut self) -> PyResult<(&mut HitCaster, &Renderer, &GpuScene)> {
        if self.hits.is_none() {
            let opts = RayCasterOptions::default().with_method(self.choice.method);
            self.hits = Some(HitCaster::new(opts).map_err(to_py)?);
        }
        let hits = self.hits.as_mut().expect("made just above");
        Ok((hits, &self.renderer, &self.gpu))
    }

    /// Whether `scene` (the one uploaded) is closed ([`scene_is_closed`]), found once.
    pub fn closed(&mut self, scene: &Scene) -> bool {
        *self.closed.get_or_insert_with(|| scene_is_closed(scene))
    }

    /// The point query and `scene`'s point side (with the pseudo-normals where `signed`; an
    /// unsigned one is remade signed on the first signed query), with what they run on.
    pub fn points(
        &mut self,
        scene: &Scene,
        signed: bool,
    ) -> PyResult<(&mut PointQuery, &PointScene, &Renderer, &GpuScene)> {
        let (device, queue) = (self.renderer.device(), self.renderer.queue());
        match &mut self.points {
            Some((_, ps)) if signed && !ps.is_signed() => {
                *ps = PointScene::new(device, queue, scene, &self.gpu, true).map_err(to_py)?;
            }
            Some(_) => {}
            None => {
                let q = PointQuery::new(device, RayCasterOptions::default()).map_err(to_py)?;
                let ps = PointScene::new(device, queue, scene, &self.gpu, signed).map_err(to_py)?;
                self.points = Some((q, ps));
            }
        }
        let (q, ps) = self.points.as_mut().expect("made just above");
        Ok((q, &*ps, &self.renderer, &self.gpu))
    }
}

/// What a query sees: the uploaded scene, and the ids' mapping.
pub struct Ready<'a> {
    pub up: &'a mut Uploaded,
    pub scene: &'a Scene,
    pub geometries: &'a Geometries,
}

pub struct State {
    ctx: GpuContext,
    scene: Scene,
    geometries: Geometries,
    uploaded: Option<Uploaded>,
}

/// A second handle on the same device (wgpu's handles are reference-counted).
fn share(ctx: &GpuContext) -> GpuContext {
    GpuContext {
        adapter: ctx.adapter.clone(),
        device: ctx.device.clone(),
        queue: ctx.queue.clone(),
        faults: ctx.faults.clone(),
    }
}

impl State {
    /// Appends `meshes` and their `instances` (ids from 0, as in a loaded scene) as one
    /// geometry; returns its id.
    fn append(&mut self, meshes: Vec<Mesh>, instances: Vec<Instance>) -> tuvcast::Result<u32> {
        // From a copy, so that a refused geometry leaves the scene as it was.
        let (mut all_meshes, mut all_instances, cameras) = self.scene.clone().into_parts();
        let mesh_base = all_meshes.len();
        let id_base = all_instances.last().map_or(0, |i| i.id + 1);
        let triangles: u64 = instances
            .iter()
            .map(|i| meshes[i.mesh].triangles.len() as u64)
            .sum();
        all_meshes.extend(meshes);
        all_instances.extend(instances.into_iter().map(|i| Instance {
            id: i.id + id_base,
            mesh: i.mesh + mesh_base,
            ..i
        }));
        self.scene = Scene::new(all_meshes, all_instances, cameras)?;
        self.uploaded = None;
        Ok(self.geometries.push(triangles))
    }

    /// The scene uploaded for `choice`, uploading it where the last upload was for another.
    pub fn ready(&mut self, choice: Choice) -> tuvcast::Result<Ready<'_>> {
        if self.uploaded.as_ref().is_none_or(|u| u.choice != choice) {
            self.uploaded = None;
            let opts = RayCasterOptions::default().with_method(choice.method);
            let renderer = Renderer::with_context(share(&self.ctx), opts)?
                .with_upload_options(UploadOptions::with_accel(choice.accel));
            let gpu = renderer.upload_scene(&self.scene)?;
            self.uploaded = Some(Uploaded {
                choice,
                renderer,
                gpu,
                hits: None,
                points: None,
                closed: None,
            });
        }
        Ok(Ready {
            up: self.uploaded.as_mut().expect("uploaded just above"),
            scene: &self.scene,
            geometries: &self.geometries,
        })
    }
}

/// [`GpuContext::new`], with wgpu's panic where `WGPU_ADAPTER_NAME` matches no adapter
/// (`wgpu::util::initialize_adapter_from_env` expects a match) turned into the library's
/// [`tuvcast::Error::NoAdapter`], so that Python sees `tuvcast.GpuError`, not a panic.
fn new_context() -> PyResult<GpuContext> {
    match std::panic::catch_unwind(GpuContext::new) {
        Ok(made) => made.map_err(to_py),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "adapter selection panicked".into());
            let hint = match std::env::var("WGPU_ADAPTER_NAME") {
                Ok(n) => format!("{what}; WGPU_ADAPTER_NAME={n}"),
                Err(_) => what,
            };
            Err(to_py(tuvcast::Error::NoAdapter(hint)))
        }
    }
}

#[pyclass(module = "tuvcast._tuvcast", subclass)]
pub struct NativeScene {
    state: Mutex<State>,
    /// What a query runs with where its `method=` and `accel=` say nothing.
    defaults: Choice,
    /// The adapter's description, read once (so that reading it never waits for a query).
    adapter: String,
}

impl NativeScene {
    /// Runs `f` on the state with the GIL released (it waits for another thread's query).
    pub fn with_state<R: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut State) -> PyResult<R> + Send,
    ) -> PyResult<R> {
        py.detach(|| {
            let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
            f(&mut s)
        })
    }

    /// The choice for a query's `method=` and `accel=` arguments.
    pub fn choice(&self, method: Option<&str>, accel: Option<&str>) -> PyResult<Choice> {
        self.defaults.with_names(method, accel)
    }
}

#[pymethods]
impl NativeScene {
    /// `nthreads` is Open3D's, accepted so that its calls run unchanged, and unused: the
    /// device schedules the work (lavapipe runs one thread per core).
    #[new]
    #[pyo3(signature = (nthreads=0, *, method="mt", accel="auto"))]
    fn new(py: Python<'_>, nthreads: i64, method: &str, accel: &str) -> PyResult<NativeScene> {
        let _ = nthreads;
        let defaults = Choice {
            method: parse_method(method)?,
            accel: parse_accel(accel)?,
        };
        let ctx = py.detach(new_context)?;
        let adapter = ctx.adapter_name();
        Ok(NativeScene {
            state: Mutex::new(State {
                ctx,
                scene: Scene::new(Vec::new(), Vec::new(), Vec::new()).map_err(to_py)?,
                geometries: Geometries::default(),
                uploaded: None,
            }),
            defaults,
            adapter,
        })
    }

    /// Adds a triangle mesh: `vertex_positions` (N, 3) float32, `triangle_indices` (M, 3)
    /// uint32, int32 or int64 indices into them. Returns its geometry id (0, 1, ... in the order of the `add_*`
    /// calls).
    fn add_triangles(
        &self,
        py: Python<'_>,
        vertex_positions: &Bound<'_, PyAny>,
        triangle_indices: &Bound<'_, PyAny>,
    ) -> PyResult<u32> {
        let positions = with_f32_rows(
            vertex_positions,
            "vertices",
            &[3],
            "(N, 3)",
            |lead, _, d| {
                if lead.len() != 1 {
                    return Err(value_error(format!(
                        "vertices must have shape (N, 3), got {:?}",
                        [lead, &[3]].concat()
                    )));
                }
                if let Some(i) = d.iter().position(|x| !x.is_finite()) {
                    return Err(value_error(format!(
                        "vertices: vertex {} is not finite: {:?}",
                        i / 3,
                        &d[i / 3 * 3..i / 3 * 3 + 3]
                    )));
                }
                Ok(d.chunks_exact(3)
                    .map(|c| glam::Vec3::new(c[0], c[1], c[2]))
                    .collect::<Vec<_>>())
            },
        )?;
        let tris = crate::arrays::triangles(triangle_indices, "triangles", positions.len())?;
        let mesh = Mesh {
            gltf_mesh: 0,
            primitive: 0,
            positions,
            triangles: tris,
        };
        let instance = Instance {
            id: 0,
            node: 0,
            instance: None,
            mesh: 0,
            world: glam::DMat4::IDENTITY,
        };
        self.with_state(py, |s| s.append(vec![mesh], vec![instance]).map_err(to_py))
    }

    /// Adds the triangles of a glTF file (.gltf or .glb) as one geometry: scene `scene` of the
    /// file (default: its default scene), every node's instances flattened into it in the
    /// library's order (its `primitive_ids` are `tuvcast rays`' triangle ids for that file).
    /// Returns its geometry id.
    #[pyo3(signature = (path, scene=None))]
    fn add_gltf(
        &self,
        py: Python<'_>,
        path: std::path::PathBuf,
        scene: Option<usize>,
    ) -> PyResult<u32> {
        self.with_state(py, |s| {
            let loaded =
                tuvcast::load(&path, &LoadOptions::default().with_scene(scene)).map_err(to_py)?;
            let (meshes, instances, _) = loaded.into_parts();
            s.append(meshes, instances).map_err(to_py)
        })
    }

    /// The nearest hit of each ray. `rays`: float32 `(..., 6)` (`ox, oy, oz, dx, dy, dz`) or
    /// `(..., 8)` (`..., t_min, t_max`). Returns a dict of arrays of the leading shape:
    /// `t_hit` (float32, in units of each ray's direction, `inf` on a miss), `geometry_ids`,
    /// `primitive_ids`, `instance_ids` (uint32, `INVALID_ID` on a miss), `primitive_uvs`
    /// (`(..., 2)`) and `primitive_normals` (`(..., 3)`).
    /// `nthreads` is Open3D's, accepted and unused (see the constructor).
    #[pyo3(signature = (rays, nthreads=0, *, method=None, accel=None))]
    fn cast_rays<'py>(
        &self,
        py: Python<'py>,
        rays: &Bound<'py, PyAny>,
        nthreads: i64,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let _ = nthreads;
        let choice = self.choice(method, accel)?;
        let (lead, rays) = queries::cast::rays(rays)?;
        let cols = self.with_state(py, |s| {
            queries::cast::cast(s.ready(choice).map_err(to_py)?, lead, &rays)
        })?;
        cols.into_dict(py, Vec::new())
    }

    /// Renders `camera` at `width` x `height` through the image path. Returns a dict of
    /// `(height, width)` arrays (row 0 at the top): `t_hit` (distance along the unit-length
    /// ray), `z` (camera-space depth), `geometry_ids`, `primitive_ids`, `instance_ids` and
    /// `primitive_uvs` (`(height, width, 2)`).
    #[pyo3(signature = (camera, width, height, *, method=None, accel=None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        camera: PyRef<'py, Camera>,
        width: u32,
        height: u32,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let choice = self.choice(method, accel)?;
        let camera = camera.build(width, height)?;
        let (cols, z) = self.with_state(py, |s| {
            queries::render::render(s.ready(choice).map_err(to_py)?, &camera)
        })?;
        cols.into_dict(py, vec![("z", z)])
    }

    /// Per ray, whether anything lies in `(tnear, tfar)` (both exclusive; for `(..., 8)` rays,
    /// each ray's own range narrowed to them), with early exit. Returns a bool array of the
    /// rays' leading shape.
    #[pyo3(signature = (rays, tnear=0.0, tfar=f32::INFINITY, nthreads=0, *, method=None, accel=None))]
    #[allow(clippy::too_many_arguments)]
    fn test_occlusions<'py>(
        &self,
        py: Python<'py>,
        rays: &Bound<'py, PyAny>,
        tnear: f32,
        tfar: f32,
        nthreads: i64,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = nthreads;
        let choice = self.choice(method, accel)?;
        let (lead, rays) = queries::cast::rays(rays)?;
        let rays = queries::hits::with_range(rays, tnear, tfar)?;
        let any = self.with_state(py, |s| {
            queries::hits::any(s.ready(choice).map_err(to_py)?, &rays)
        })?;
        Ok(to_numpy(py, lead, any).into_any())
    }

    /// Per ray, the surface crossings in its range (each once across shared edges and vertices
    /// with a watertight method). Returns an int32 array of the rays' leading shape.
    #[pyo3(signature = (rays, nthreads=0, *, method=None, accel=None))]
    fn count_intersections<'py>(
        &self,
        py: Python<'py>,
        rays: &Bound<'py, PyAny>,
        nthreads: i64,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = nthreads;
        let choice = self.choice(method, accel)?;
        let (lead, rays) = queries::cast::rays(rays)?;
        let counts = self.with_state(py, |s| {
            queries::hits::count(s.ready(choice).map_err(to_py)?, &rays)
        })?;
        Ok(to_numpy(py, lead, counts).into_any())
    }

    /// Every crossing of every ray, sorted per ray by (t, id). Returns Open3D's dict of flat
    /// arrays: `ray_splits` (uint32, rays + 1: ray r's hits are `ray_splits[r] ..
    /// ray_splits[r + 1]`), `ray_ids` (uint32, into the flattened rays), `t_hit`,
    /// `geometry_ids`, `primitive_ids`, `primitive_uvs` (`(M, 2)`), and `instance_ids`.
    #[pyo3(signature = (rays, nthreads=0, *, method=None, accel=None))]
    fn list_intersections<'py>(
        &self,
        py: Python<'py>,
        rays: &Bound<'py, PyAny>,
        nthreads: i64,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let _ = nthreads;
        let choice = self.choice(method, accel)?;
        let (_, rays) = queries::cast::rays(rays)?;
        let cols = self.with_state(py, |s| {
            queries::hits::list(s.ready(choice).map_err(to_py)?, &rays)
        })?;
        cols.into_dict(py)
    }

    /// Inside (1.0) or outside (0.0) per point, float32 as Open3D's: crossing parity of one
    /// ray where the scene is closed, else a vote of `nsamples` rays (odd);
    /// `occupancy_method(nsamples)` says which.
    #[pyo3(signature = (query_points, nthreads=0, nsamples=1, *, method=None, accel=None))]
    fn compute_occupancy<'py>(
        &self,
        py: Python<'py>,
        query_points: &Bound<'py, PyAny>,
        nthreads: i64,
        nsamples: i64,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = nthreads;
        let choice = self.choice(method, accel)?;
        let nsamples = queries::occupancy::samples(nsamples)?;
        let (lead, points) = queries::points::points(query_points)?;
        let occ = self.with_state(py, |s| {
            queries::occupancy::inside(s.ready(choice).map_err(to_py)?, &points, nsamples)
        })?;
        let inside: Vec<f32> = occ.inside.iter().map(|&x| x as f32).collect();
        Ok(to_numpy(py, lead, inside).into_any())
    }

    /// How `compute_occupancy(..., nsamples)` decides on this scene: `"parity"` (the scene is
    /// closed: one ray's crossing parity) or `"vote"` (the majority of `nsamples` rays).
    #[pyo3(signature = (nsamples=1))]
    fn occupancy_method(&self, py: Python<'_>, nsamples: i64) -> PyResult<&'static str> {
        let nsamples = queries::occupancy::samples(nsamples)?;
        let choice = self.defaults;
        let m = self.with_state(py, |s| {
            queries::occupancy::would_use(s.ready(choice).map_err(to_py)?, nsamples)
        })?;
        Ok(queries::occupancy::method_name(m))
    }

    /// The unsigned distance from each point to the surface (float32, the points' leading
    /// shape; +inf for an empty scene).
    #[pyo3(signature = (query_points, nthreads=0, *, accel=None))]
    fn compute_distance<'py>(
        &self,
        py: Python<'py>,
        query_points: &Bound<'py, PyAny>,
        nthreads: i64,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = nthreads;
        let choice = self.choice(None, accel)?;
        let (lead, points) = queries::points::points(query_points)?;
        let out = self.with_state(py, |s| {
            queries::points::query(s.ready(choice).map_err(to_py)?, false, &points)
        })?;
        let dist: Vec<f32> = out.iter().map(|o| o.dist).collect();
        Ok(to_numpy(py, lead, dist).into_any())
    }

    /// The signed distance (negative inside) from each point to the surface. `sign`:
    /// `"pseudo-normal"` (the closest feature's angle-weighted pseudo-normal: exact for
    /// closed, consistently oriented manifold meshes, no extra rays) or `"occupancy"`
    /// (Open3D's: `compute_occupancy(nsamples)`; `method=` is its ray method). `nsamples`
    /// other than 1 needs `sign="occupancy"`.
    #[pyo3(signature = (query_points, nthreads=0, nsamples=1, *, sign="pseudo-normal", method=None, accel=None))]
    #[allow(clippy::too_many_arguments)]
    fn compute_signed_distance<'py>(
        &self,
        py: Python<'py>,
        query_points: &Bound<'py, PyAny>,
        nthreads: i64,
        nsamples: i64,
        sign: &str,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = nthreads;
        let choice = self.choice(method, accel)?;
        let nsamples = queries::occupancy::samples(nsamples)?;
        let sign = match SignMode::from_name(sign) {
            Some(SignMode::PseudoNormal) if nsamples != 1 => {
                return Err(value_error(format!(
                    "nsamples={nsamples} votes on the sign by occupancy: pass sign=\"occupancy\" \
                     (the default sign, \"pseudo-normal\", casts no rays)"
                )))
            }
            Some(m) => m,
            None => {
                return Err(value_error(format!(
                    "unknown sign {sign:?}: \"pseudo-normal\" or \"occupancy\""
                )))
            }
        };
        let (lead, points) = queries::points::points(query_points)?;
        let dist = self.with_state(py, |s| {
            let pseudo = sign == SignMode::PseudoNormal;
            let out = queries::points::query(s.ready(choice).map_err(to_py)?, pseudo, &points)?;
            if pseudo {
                return Ok(out.iter().map(|o| o.signed_dist).collect::<Vec<f32>>());
            }
            let occ =
                queries::occupancy::inside(s.ready(choice).map_err(to_py)?, &points, nsamples)?;
            Ok(out
                .iter()
                .zip(&occ.inside)
                .map(|(o, &inside)| if inside == 1 { -o.dist } else { o.dist })
                .collect())
        })?;
        Ok(to_numpy(py, lead, dist).into_any())
    }

    /// The closest point of the surface to each point. Returns Open3D's dict of the points'
    /// leading shape: `points` (`(..., 3)`), `geometry_ids`, `primitive_ids`, `primitive_uvs`
    /// (`(..., 2)`), `primitive_normals` (`(..., 3)`), and `instance_ids`.
    #[pyo3(signature = (query_points, nthreads=0, *, accel=None))]
    fn compute_closest_points<'py>(
        &self,
        py: Python<'py>,
        query_points: &Bound<'py, PyAny>,
        nthreads: i64,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let _ = nthreads;
        let choice = self.choice(None, accel)?;
        let (lead, points) = queries::points::points(query_points)?;
        let (out, ids) = self.with_state(py, |s| {
            let ready = s.ready(choice).map_err(to_py)?;
            let (scene, geometries) = (ready.scene, ready.geometries);
            let out = queries::points::query(ready, false, &points)?;
            let tri: Vec<u32> = out.iter().map(|o| o.id).collect();
            let ids = geometries.hit_ids(scene, &tri);
            Ok((out, ids))
        })?;
        queries::points::closest_dict(py, lead, &out, ids)
    }

    /// Renders every camera of `cameras` at `width` x `height` in one call (one scene
    /// binding, views in batches). Returns `render`'s dict with arrays of shape
    /// `(len(cameras), height, width)` (`primitive_uvs`: `(..., 2)`), view k being
    /// `render(cameras[k], width, height)`.
    #[pyo3(signature = (cameras, width, height, *, method=None, accel=None))]
    fn render_many<'py>(
        &self,
        py: Python<'py>,
        cameras: Vec<PyRef<'py, Camera>>,
        width: u32,
        height: u32,
        method: Option<&str>,
        accel: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let choice = self.choice(method, accel)?;
        let cameras: Vec<tuvcast::Camera> = (cameras.iter())
            .map(|c| c.build(width, height))
            .collect::<PyResult<_>>()?;
        let (cols, z) = self.with_state(py, |s| {
            queries::render::render_many(s.ready(choice).map_err(to_py)?, &cameras)
        })?;
        cols.into_dict(py, vec![("z", z)])
    }

    /// The GPU adapter this scene runs on: "name (backend, driver info)".
    fn adapter_name(&self) -> String {
        self.adapter.clone()
    }

    /// How many `add_*` calls the scene has had.
    #[getter]
    fn geometry_count(&self, py: Python<'_>) -> PyResult<usize> {
        self.with_state(py, |s| Ok(s.geometries.count()))
    }

    /// Triangles in the scene, each instance's counted.
    #[getter]
    fn triangle_count(&self, py: Python<'_>) -> PyResult<usize> {
        self.with_state(py, |s| Ok(s.scene.triangle_count()))
    }
}
