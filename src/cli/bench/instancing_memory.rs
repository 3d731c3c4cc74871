//! Memory as a figure, for `tuvcast bench instancing`: a two-level scene's GPU bytes by part
//! ([`GpuScene::two_level_bytes`]) next to what its flattened form would take, and the peak
//! RSS of a `tuvcast render` of the same scene from a GLB file, in a process of its own.
//!
//! The flattened form is computed, not uploaded (it would not fit: that is the point): every
//! instance contributes its mesh's flat-BVH bytes as [`bvh_gpu_bytes`] counts them for the
//! mesh alone (inline vertices in leaf order, reordered triangles, nodes, escapes, id map), plus the
//! method's per-triangle data. A flat BVH over n copies has about n times one copy's nodes
//! (the mesh's own nodes per triangle, recorded) plus a top of about n nodes, which this
//! leaves out: the estimate is a lower bound.
//!
//! The peak RSS is the child's own `VmHWM` (Linux), which `tuvcast render` writes into
//! render.json as `timings_ms.peak_rss_bytes`; null elsewhere.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use serde_json::Value;
use tuvcast::gpu::scene::{bvh_gpu_bytes, TwoLevelBytes};
use tuvcast::lab::instanced::{write_glb, GlbForm, InstancedLayout};
use tuvcast::{GpuScene, Method};

/// What the flattened form would take on the GPU.
#[derive(serde::Serialize, Clone, Debug)]
pub struct FlatEstimate {
    pub drawn_triangles: u64,
    pub drawn_vertices: u64,
    /// Flat-BVH nodes per triangle of the scene's meshes as built (their BVHs' own ratio).
    pub nodes_per_triangle: f64,
    pub bytes: u64,
}

/// The child `tuvcast render` and what its render.json says.
#[derive(serde::Serialize, Clone, Debug)]
pub struct RenderRun {
    pub command: String,
    pub glb_bytes: u64,
    pub accel: Value,
    pub gpu_bytes: Value,
    pub peak_rss_bytes: Value,
    pub timings_ms: Value,
    pub hit_pixels: Value,
}

#[derive(serde::Serialize, Clone, Debug)]
pub struct Memory {
    pub scene: String,
    pub instances: usize,
    pub held_triangles: usize,
    pub two_level: TwoLevelBytes,
    pub two_level_total: u64,
    /// [`GpuScene::gpu_bytes`] (the same total, as `tuvcast info` and render.json count it).
    pub gpu_bytes: u64,
    /// The pass's per-view buffers at the render's size (`RayCaster::scratch_bytes`).
    pub pass_scratch_bytes: u64,
    pub flat: FlatEstimate,
    /// Flattened bytes over two-level bytes.
    pub flat_over_two_level: f64,
    pub render: RenderRun,
}

/// The flattened form's bytes of `scene` (two-level), see the module docs.
pub fn flat_estimate(scene: &GpuScene, method: Method) -> Result<FlatEstimate> {
    let two = scene.two_level().context("not a two-level scene")?;
    let per_mesh: Vec<u64> = (two.meshes().iter())
        .map(|m| bvh_gpu_bytes(&m.bvh))
        .collect();
    let (mut bytes, mut tris, mut verts) = (0u64, 0u64, 0u64);
    for i in two.instances() {
        let m = &two.meshes()[i.mesh];
        bytes += per_mesh[i.mesh];
        tris += m.bvh.triangle_count() as u64;
        verts += m.geometry.positions.len() as u64;
    }
    bytes += tris * method.extra_bytes_per_triangle() as u64;
    Ok(FlatEstimate {
        drawn_triangles: tris,
        drawn_vertices: verts,
        nodes_per_triangle: two.mesh_nodes() as f64 / two.held_triangles().max(1) as f64,
        bytes,
    })
}

/// Writes `layout` as a GLB (EXT_mesh_gpu_instancing, with its framing camera for `width ×
/// height`) into `work` and renders it with this executable, returning its render.json.
fn render_child(
    layout: &InstancedLayout,
    work: &Path,
    width: u32,
    height: u32,
) -> Result<RenderRun> {
    std::fs::create_dir_all(work).with_context(|| format!("creating {}", work.display()))?;
    let camera = layout.camera(width, height)?;
    let glb = write_glb(layout, GlbForm::Ext, Some(&camera));
    let path = work.join("instancing_10k.glb");
    std::fs::write(&path, &glb).with_context(|| path.display().to_string())?;
    let out: PathBuf = work.join("render");
    let exe = std::env::current_exe()?;
    let args: Vec<String> = vec![
        "render".into(),
        path.display().to_string(),
        "--width".into(),
        width.to_string(),
        "--height".into(),
        height.to_string(),
        "--out".into(),
        out.display().to_string(),
    ];
    let command = format!("tuvcast {}", args.join(" "));
    eprintln!("memory: {command}");
    let status = Command::new(exe).args(&args).status()?;
    if !status.success() {
        bail!("{command} failed: {status}");
    }
    let json = out.join("render.json");
    let v: Value = serde_json::from_str(
        &std::fs::read_to_string(&json).with_context(|| json.display().to_string())?,
    )?;
    Ok(RenderRun {
        command,
        glb_bytes: glb.len() as u64,
        accel: v["accel"].clone(),
        gpu_bytes: v["scene_stats"]["gpu_bytes"].clone(),
        peak_rss_bytes: v["timings_ms"]["peak_rss_bytes"].clone(),
        timings_ms: v["timings_ms"].clone(),
        hit_pixels: v["hit_pixels"].clone(),
    })
}

pub fn run(
    name: &str,
    layout: &InstancedLayout,
    scene: &GpuScene,
    pass_scratch_bytes: u64,
    work: &Path,
    width: u32,
    height: u32,
) -> Result<Memory> {
    let parts = scene.two_level_bytes().context("not a two-level scene")?;
    let flat = flat_estimate(scene, Method::default())?;
    let render = render_child(layout, work, width, height)?;
    Ok(Memory {
        scene: name.to_string(),
        instances: layout.instance_count(),
        held_triangles: layout.held_triangles(),
        two_level: parts,
        two_level_total: parts.total(),
        gpu_bytes: scene.gpu_bytes(),
        pass_scratch_bytes,
        flat_over_two_level: flat.bytes as f64 / parts.total().max(1) as f64,
        flat,
        render,
    })
}
