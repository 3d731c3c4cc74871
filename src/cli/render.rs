//! `tuvcast render`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use serde_json::json;
use tuvcast::io::Outputs;
use tuvcast::{
    Accel, Camera, FrameStack, Method, Projection, RayCasterOptions, RenderOptions, Renderer,
};

use super::camera_args::CameraArgs;
use super::cameras_file::read_cameras;
use super::limit_args::{parse_count, LimitArgs};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The glTF file (.gltf or .glb) [default: the bundled assets/default.glb].
    pub scene: Option<PathBuf>,
    /// Output folder (created if missing). Existing files are replaced atomically.
    #[arg(short, long, default_value = "out")]
    pub out: PathBuf,
    /// Which glTF scene to load [default: the file's default scene].
    #[arg(long = "scene", value_name = "N")]
    pub scene_index: Option<usize>,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Render many views in one call: a JSON list of cameras, each an object with the camera
    /// options' keys (width, height, eye, target, up, vfov, intrinsics, ortho, camera) or
    /// cam_to_world (4x4 row-major); what an entry leaves out comes from the options. Writes
    /// the arrays stacked (N x H x W) and the EXR and PNG files per view (view_000_depth.exr,
    /// ...). See docs/views.md.
    #[arg(long, value_name = "FILE")]
    pub cameras: Option<PathBuf>,
    /// Ray/triangle intersection method.
    #[arg(long, default_value = "mt", value_parser = parse_method)]
    pub method: Method,
    /// Acceleration: none (every ray tests every triangle), bvh or flat (one binned-SAH BVH
    /// over the flattened scene, built on the host), two-level (one BVH per mesh, held once,
    /// and one over the instances), or auto (two-level where instances repeat meshes, else
    /// the plain list below the measured crossover triangle count, else bvh).
    #[arg(long, default_value = "auto", value_parser = parse_accel)]
    pub accel: Accel,
    /// Hits need t > T_MIN.
    #[arg(long, default_value_t = 0.0)]
    pub t_min: f32,
    /// Hits need t < T_MAX.
    #[arg(long, default_value_t = f32::INFINITY)]
    pub t_max: f32,
    #[command(flatten)]
    pub limits: Box<LimitArgs>,
    /// Refuse images of more pixels (width x height) than this (K/M/G suffixes) [default: 64M = 67108864].
    #[arg(long, value_name = "N", value_parser = parse_count)]
    pub max_image_pixels: Option<u64>,
    /// Which files to write, comma-separated: t (t.npy), z (z.npy), uv (uv.npy), ids (ids.npy),
    /// mask (mask.npy), exr (depth.exr, bary.exr), png (depth.png, bary.png, ids.png,
    /// instance.png), sources (instance_ids.npy, mesh_ids.npy, primitive_ids.npy,
    /// primitive_triangle_ids.npy), json (render.json), or all. Only these files are written
    /// or replaced; what no chosen file needs is not computed (the source ids without sources
    /// or png).
    #[arg(long, value_name = "LIST", default_value = "all", value_parser = parse_outputs)]
    pub outputs: Outputs,
}

pub fn parse_outputs(s: &str) -> Result<Outputs, String> {
    Outputs::parse(s).map_err(|e| e.to_string())
}

pub fn parse_method(s: &str) -> Result<Method, String> {
    Method::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        format!("unknown method {s:?}; one of: {}", names.join(", "))
    })
}

pub fn parse_accel(s: &str) -> Result<Accel, String> {
    Accel::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Accel::ALL.iter().map(|m| m.name()).collect();
        format!("unknown accel {s:?}; one of: {}", names.join(", "))
    })
}

pub fn run(a: &RenderArgs) -> Result<()> {
    let t0 = Instant::now();
    let limits = a.limits.limits();
    let (scene, name) = super::load_scene_with(a.scene.as_deref(), a.scene_index, limits)?;
    let cameras = match &a.cameras {
        Some(path) => read_cameras(path, &scene, &a.camera)?,
        None => vec![a.camera.resolve(&scene)?],
    };
    let camera = &cameras[0];
    let max_pixels = a
        .max_image_pixels
        .unwrap_or(tuvcast::DEFAULT_MAX_IMAGE_PIXELS);
    let pixels = camera.width() as u64 * camera.height() as u64;
    if pixels > max_pixels {
        anyhow::bail!(
            "image {}x{} has {pixels} pixels, above the limit of {max_pixels} (--max-image-pixels)",
            camera.width(),
            camera.height()
        );
    }
    let load_ms = ms(t0);

    let t1 = Instant::now();
    let mut renderer = Renderer::new(RayCasterOptions::default().with_method(a.method))?
        .with_upload_options(
            // The flattened form is held to the same limits as what the loader holds.
            tuvcast::UploadOptions::with_accel(a.accel)
                .with_max_flat_triangles(limits.max_triangles)
                .with_max_flat_vertices(limits.max_vertices),
        );
    renderer.set_max_image_pixels(max_pixels);
    let gpu = renderer.upload_scene(&scene)?;
    let upload_ms = ms(t1);

    let opts = RenderOptions::default()
        .with_t_min(a.t_min)
        .with_t_max(a.t_max);
    // One view is a stack of one, its frame moved in (no copy).
    let stack = match &a.cameras {
        Some(_) => renderer.render_many(&gpu, &cameras, &opts)?,
        None => {
            let all = renderer.render(&gpu, camera, &opts)?;
            FrameStack {
                views: 1,
                height: all.height,
                all,
            }
        }
    };
    let frame = &stack.all;
    let stats = renderer.last_stats().clone();

    // The source ids cost a pass over the scene's instances per pixel: only when a file
    // asked for is drawn from them.
    let t_ids = Instant::now();
    let source_ids = a
        .outputs
        .needs_source_ids()
        .then(|| tuvcast::ids::SourceIds::of(&scene, &frame.ids));
    let ids_ms = ms(t_ids);
    let t2 = Instant::now();
    let bounds = scene.bounds();
    let held_triangles: usize = scene.meshes().iter().map(|m| m.triangles.len()).sum();
    let held_vertices: usize = scene.meshes().iter().map(|m| m.positions.len()).sum();
    let mut meta = json!({
        "tuvcast_version": env!("CARGO_PKG_VERSION"),
        "scene": name.display().to_string(),
        "scene_index": a.scene_index,
        "image": { "width": frame.width, "height": stack.height },
        "conventions": conventions(),
        "method": a.method.name(),
        "accel": gpu.accel().name(),
        "accel_requested": a.accel.name(),
        "bvh": gpu.bvh_info(),
        "adapter": renderer.adapter_name(),
        "t_min": a.t_min,
        "t_max": if a.t_max.is_finite() { json!(a.t_max) } else { json!("inf") },
        "scene_stats": {
            // `triangles` and `vertices` (the keys of old) count every instance, as the
            // flattened triangle ids do; `drawn_triangles` says so by name, next to the held
            // counts (each mesh once, however often it is drawn).
            "triangles": scene.triangle_count(),
            "vertices": scene.vertex_count(),
            "drawn_triangles": scene.triangle_count(),
            "held_triangles": held_triangles,
            "held_vertices": held_vertices,
            "instances": scene.instance_count(),
            "placed_primitives": scene.instances().len(),
            "meshes": scene.meshes().len(),
            "cameras": scene.cameras().len(),
            "bounds_min": if bounds.is_empty() { json!(null) } else { json!(bounds.min.to_array()) },
            "bounds_max": if bounds.is_empty() { json!(null) } else { json!(bounds.max.to_array()) },
            "gpu_bytes": gpu.gpu_bytes(),
        },
        "hit_pixels": frame.hit_count(),
        "render_stats": stats,
        "instances": tuvcast::ids::instance_map(&scene),
        "outputs": a.outputs.group_names(),
        "files": files_written(a.outputs.files(), a.cameras.as_ref().map(|_| stack.views)),
    });
    match &a.cameras {
        Some(path) => {
            meta["views"] = json!(stack.views);
            meta["cameras_file"] = json!(path.display().to_string());
            meta["cameras"] = cameras.iter().map(camera_json).collect();
        }
        None => meta["camera"] = camera_json(camera),
    }
    let write_start = ms(t2);
    meta["timings_ms"] = json!({
        "load_and_camera": load_ms,
        "device_and_upload": upload_ms,
        "render_and_readback": stats.wall_ms,
        "gpu_wall": stats.gpu_wall_ms,
        "source_ids": ids_ms,
        "metadata": write_start,
        "peak_rss_bytes": peak_rss_bytes(),
    });
    // render.json cannot hold the time it takes to write itself: the whole write (every
    // file, render.json included) goes to stderr and, for `bench cli`, to TUVCAST_TIMINGS.
    let t3 = Instant::now();
    let (out, ids, names) = (&a.out, source_ids.as_ref(), a.outputs.files());
    let files = match &a.cameras {
        Some(_) => tuvcast::io::write_view_files(out, &stack, ids, names, &meta)?,
        None => tuvcast::io::write_render_files(out, frame, ids, names, &meta)?,
    };
    let write_ms = ms(t3);
    report_timings(&meta["timings_ms"], write_ms, ms(t0))?;
    eprintln!(
        "tuvcast: {} triangles, {} x {}x{} px, {} hit, {:.1} ms on {}; wrote {} files to {} in {write_ms:.1} ms",
        scene.triangle_count(),
        stack.views,
        frame.width,
        stack.height,
        frame.hit_count(),
        stats.wall_ms,
        renderer.adapter_name(),
        files.len(),
        a.out.display()
    );
    Ok(())
}

/// This process's peak resident set (`VmHWM` of /proc/self/status, Linux); `None` elsewhere.
fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb = s.lines().find_map(|l| l.strip_prefix("VmHWM:"))?;
    Some(kb.trim().strip_suffix("kB")?.trim().parse::<u64>().ok()? * 1024)
}

/// Where `TUVCAST_TIMINGS` names a file, writes this render's timings to it as JSON: those of
/// render.json plus `write` (every output file) and `total` (the whole run), which render.json
/// cannot hold. What `tuvcast bench cli` reads.
fn report_timings(timings: &serde_json::Value, write_ms: f64, total_ms: f64) -> Result<()> {
    let Some(path) = std::env::var_os("TUVCAST_TIMINGS") else {
        return Ok(());
    };
    let mut t = timings.clone();
    t["write"] = json!(write_ms);
    t["total_in_process"] = json!(total_ms);
    std::fs::write(&path, serde_json::to_vec_pretty(&t)?)?;
    Ok(())
}

/// The names of the files written: `names`, and for many views each image once per view.
fn files_written(names: &[&str], views: Option<u32>) -> Vec<String> {
    let Some(n) = views else {
        return names.iter().map(|s| s.to_string()).collect();
    };
    let per = |name: &&str| -> Vec<String> {
        match tuvcast::io::is_per_view(name) {
            true => (0..n)
                .map(|k| tuvcast::io::view_file_name(k, name))
                .collect(),
            false => vec![name.to_string()],
        }
    };
    names.iter().flat_map(per).collect()
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The conventions every output follows, written into render.json.
pub fn conventions() -> serde_json::Value {
    json!({
        "rows": "top-down: row 0 is the top of the image; arrays are H x W (x 2 for uv), C order",
        "pixel_centre": "the ray of pixel (col, row) passes through (col + 0.5, row + 0.5), origin at the top-left corner",
        "t": "distance along the unit ray direction; +inf on a miss",
        "z": "camera-space depth along the optical axis, t * dot(dir, forward); +inf on a miss",
        "uv": "barycentrics with P = (1-u-v) A + u B + v C, (A, B, C) in the file's index order; (0, 0) on a miss",
        "ids": "triangle id into the flattened scene (instances in node depth-first order, then the primitive's triangles); 4294967295 on a miss",
        "mask": "1 where the pixel's ray hit a triangle, else 0 (u8)",
        "instance_ids": "instance id (the index into this file's instances: scene nodes depth-first, then each node's EXT_mesh_gpu_instancing instances in order); 4294967295 on a miss",
        "mesh_ids": "index of the glTF mesh the hit triangle belongs to; 4294967295 on a miss",
        "primitive_ids": "index of the primitive within that glTF mesh; 4294967295 on a miss",
        "primitive_triangle_ids": "index of the triangle within that primitive (strips and fans unrolled); 4294967295 on a miss",
        "K": "OpenCV intrinsics: pixel centres at integer coordinates, x right, y down",
        "cam_to_world": "4x4, row-major, glTF camera frame: +X right, +Y up, looking down -Z",
        "cam_to_world_opencv": "4x4, row-major, OpenCV camera frame: +X right, +Y down, +Z forward",
    })
}

fn rows(m: glam::DMat4) -> [[f64; 4]; 4] {
    let c = m.to_cols_array_2d();
    std::array::from_fn(|r| std::array::from_fn(|k| c[k][r]))
}

pub fn camera_json(c: &Camera) -> serde_json::Value {
    let (kind, extra) = match c.projection() {
        Projection::Perspective { fx, fy, cx, cy } => (
            "perspective",
            json!({ "fx": fx, "fy": fy, "cx": cx, "cy": cy }),
        ),
        Projection::Orthographic { width, height } => (
            "orthographic",
            json!({ "view_width": width, "view_height": height }),
        ),
    };
    json!({
        "projection": kind,
        "params": extra,
        "K": c.k_matrix(),
        "cam_to_world": rows(c.cam_to_world()),
        "cam_to_world_opencv": rows(c.cam_to_world_opencv()),
    })
}
