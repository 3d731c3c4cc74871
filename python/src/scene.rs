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
use tuvcast::{
    GpuContext, GpuScene, Instance, LoadOptions, Mesh, RayCasterOptions, Renderer, Scene,
    UploadOptions,
};

use crate::arrays::with_f32_rows;
use crate::camera::Camera;
use crate::errors::{to_py, value_error};
use crate::geometry_ids::Geometries;
use crate::options::{parse_accel, parse_method, Choice};
use crate::queries;

/// A renderer and the scene uploaded with it, for one [`Choice`].
pub struct Uploaded {
    choice: Choice,
    pub renderer: Renderer,
    pub gpu: GpuScene,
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
