//! `tuvcast info`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use tuvcast::gpu::scene::{TRIANGLE_BYTES, VERTEX_BYTES};
use tuvcast::{GltfProjection, Method};

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// The glTF file (.gltf or .glb) [default: the bundled assets/default.glb].
    pub scene: Option<PathBuf>,
    /// Which glTF scene to load [default: the file's default scene].
    #[arg(long = "scene", value_name = "N")]
    pub scene_index: Option<usize>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &InfoArgs) -> Result<()> {
    let (scene, name) = super::load_scene(a.scene.as_deref(), a.scene_index)?;
    let tris = scene.triangle_count() as u64;
    let verts = scene.vertex_count() as u64;
    let b = scene.bounds();
    let methods: Vec<serde_json::Value> = Method::ALL
        .iter()
        .map(|m| {
            let total = verts * VERTEX_BYTES
                + tris * (TRIANGLE_BYTES + m.extra_bytes_per_triangle() as u64);
            serde_json::json!({
                "method": m.name(),
                "gpu_bytes": total,
                "bytes_per_triangle": if tris > 0 { total as f64 / tris as f64 } else { 0.0 },
                "precomputes": m.precomputes(),
            })
        })
        .collect();
    let cameras: Vec<serde_json::Value> = scene
        .cameras
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let p = c.cam_to_world.w_axis.truncate();
            let proj = match c.projection {
                GltfProjection::Perspective { yfov, aspect_ratio } => {
                    format!("perspective, yfov {:.2}°, aspect {}", yfov.to_degrees(), aspect_ratio.map_or("-".into(), |a| format!("{a:.3}")))
                }
                GltfProjection::Orthographic { xmag, ymag } => format!("orthographic, xmag {xmag}, ymag {ymag}"),
            };
            serde_json::json!({ "index": i, "name": c.name, "node": c.node, "projection": proj, "position": p.to_array() })
        })
        .collect();
    if a.json {
        let v = serde_json::json!({
            "file": name.display().to_string(),
            "triangles": tris, "vertices": verts, "instances": scene.instances.len(), "meshes": scene.meshes.len(),
            "bounds_min": if b.is_empty() { None } else { Some(b.min.to_array()) },
            "bounds_max": if b.is_empty() { None } else { Some(b.max.to_array()) },
            "cameras": cameras, "gpu": methods,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("file:       {}", name.display());
    println!("triangles:  {tris}");
    println!("vertices:   {verts}");
    println!(
        "instances:  {} (of {} distinct primitives)",
        scene.instances.len(),
        scene.meshes.len()
    );
    if b.is_empty() {
        println!("bounds:     (empty)");
    } else {
        println!(
            "bounds:     min {:?}\n            max {:?}",
            b.min.to_array(),
            b.max.to_array()
        );
    }
    println!("cameras:    {}", scene.cameras.len());
    for c in &cameras {
        println!(
            "  [{}] {} at {}: {}",
            c["index"],
            c["name"].as_str().unwrap_or("(unnamed)"),
            c["position"],
            c["projection"].as_str().unwrap_or("")
        );
    }
    println!(
        "GPU bytes ({VERTEX_BYTES} B/vertex, {TRIANGLE_BYTES} B/triangle + the method's own):"
    );
    for m in &methods {
        println!(
            "  {:<12} {:>12} bytes  ({:.1} B/triangle; precomputes {})",
            m["method"].as_str().unwrap_or(""),
            m["gpu_bytes"],
            m["bytes_per_triangle"].as_f64().unwrap_or(0.0),
            m["precomputes"].as_str().unwrap_or("")
        );
    }
    Ok(())
}
