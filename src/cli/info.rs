//! `tuvcast info`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use tuvcast::gpu::scene::{LEAF_VERTEX_BYTES, TRIANGLE_BYTES, VERTEX_BYTES};
use tuvcast::{Accel, GltfProjection, Method};

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// The glTF file (.gltf or .glb) [default: the bundled assets/default.glb].
    pub scene: Option<PathBuf>,
    /// Which glTF scene to load [default: the file's default scene].
    #[arg(long = "scene", value_name = "N")]
    pub scene_index: Option<usize>,
    /// Which accelerations to size [default: none and bvh; auto also says which it picks].
    #[arg(long, value_delimiter = ',', value_parser = super::render::parse_accel)]
    pub accel: Vec<tuvcast::Accel>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Print the intersection methods' table (needs, GPU bytes per triangle, precomputation,
    /// promise; the one in docs/methods.md) and no scene.
    #[arg(long)]
    pub methods: bool,
    #[command(flatten)]
    pub limits: super::limit_args::LimitArgs,
}

pub fn run(a: &InfoArgs) -> Result<()> {
    if a.methods {
        print!("{}", super::bench::docs_reference::methods_markdown());
        return Ok(());
    }
    let (scene, name) =
        super::load_scene_with(a.scene.as_deref(), a.scene_index, a.limits.limits())?;
    let tris = scene.triangle_count() as u64;
    let held: usize = scene.meshes().iter().map(|m| m.triangles.len()).sum();
    let verts = scene.vertex_count() as u64;
    let b = scene.bounds();
    let mut accels: Vec<Accel> = if a.accel.is_empty() {
        vec![Accel::None, Accel::Bvh, Accel::TwoLevel]
    } else {
        a.accel.clone()
    };
    accels.dedup();
    let limits = a.limits.limits();
    let resolve = |x: Accel| x.resolve_scene(&scene, limits.max_triangles);
    let flat_fits = tris <= limits.max_triangles && verts <= limits.max_vertices;
    // Each structure is built only if asked about (its node count sets its size), the flat
    // one only where the flattened form fits the limits.
    let needs_bvh = flat_fits && accels.iter().any(|&x| resolve(x) == Accel::Bvh);
    let two = if accels.iter().any(|&x| resolve(x) == Accel::TwoLevel) {
        Some(tuvcast::accel::TwoLevel::build(
            &scene,
            &Default::default(),
        )?)
    } else {
        None
    };
    let bvh = if needs_bvh {
        Some(tuvcast::accel::Bvh::build(
            &scene.geometry(),
            &Default::default(),
        )?)
    } else {
        None
    };
    let mut methods: Vec<serde_json::Value> = Vec::new();
    for &acc in &accels {
        let used = resolve(acc);
        if used != Accel::TwoLevel && !flat_fits {
            methods.push(serde_json::json!({
                "accel": acc.name(), "accel_used": used.name(),
                "refused": format!(
                    "the flattened form holds {tris} triangles and {verts} vertices, above the limits of {} and {} (--max-triangles)",
                    limits.max_triangles, limits.max_vertices
                ),
            }));
            continue;
        }
        for m in Method::ALL {
            let extra = tris * m.extra_bytes_per_triangle() as u64;
            let (total, parts) = match (&bvh, &two, used) {
                (_, Some(two), Accel::TwoLevel) => {
                    let b = tuvcast::gpu::scene::TwoLevelBytes::of(two, *m);
                    // The flattened form: exact where its BVH was built, else estimated from
                    // the meshes' own nodes per triangle.
                    let per_tri = two.mesh_nodes() as f64 / two.held_triangles().max(1) as f64;
                    let flat_nodes = bvh
                        .as_ref()
                        .map_or((per_tri * tris as f64) as u64, |b| b.nodes().len() as u64);
                    let flat =
                        tris * (LEAF_VERTEX_BYTES + TRIANGLE_BYTES + 4) + extra + flat_nodes * 36;
                    (
                        b.total(),
                        serde_json::json!({
                            "triangles": b.triangles, "vertices": b.vertices, "nodes": b.nodes, "instances": b.instances,
                            "node_count": two.top().len() + two.mesh_nodes(), "meshes": two.meshes().len(),
                            "depth": two.top_depth(), "flattened_bytes": flat, "flattened_exact": bvh.is_some(),
                        }),
                    )
                }
                (Some(bvh), _, Accel::Bvh) => {
                    let nodes = 32 * bvh.nodes().len() as u64;
                    let total = tuvcast::gpu::scene::bvh_gpu_bytes(bvh) + extra;
                    (
                        total,
                        serde_json::json!({
                            "vertices": tris * LEAF_VERTEX_BYTES, "triangles": tris * TRIANGLE_BYTES,
                            "nodes": nodes, "node_count": bvh.nodes().len(), "id_map": 4 * tris, "method": extra,
                            "wide_nodes": tuvcast::gpu::scene::bvh::WIDE_NODE_BYTES * tuvcast::accel::wide::wide_node_count(bvh.nodes()) as u64,
                            "build_ms": bvh.stats().build_time.as_secs_f64() * 1e3, "depth": bvh.depth(),
                        }),
                    )
                }
                _ => {
                    let total = verts * VERTEX_BYTES + tris * TRIANGLE_BYTES + extra;
                    (
                        total,
                        serde_json::json!({
                            "vertices": verts * VERTEX_BYTES, "triangles": tris * TRIANGLE_BYTES, "method": extra,
                        }),
                    )
                }
            };
            methods.push(serde_json::json!({
                "method": m.name(),
                "accel": acc.name(),
                "accel_used": used.name(),
                "gpu_bytes": total,
                "bytes_per_triangle": if tris > 0 { total as f64 / tris as f64 } else { 0.0 },
                "parts": parts,
                "precomputes": m.precomputes(),
            }));
        }
    }
    let cameras: Vec<serde_json::Value> = scene
        .cameras()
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
            "triangles": tris, "vertices": verts, "instances": scene.instance_count(),
            "placed_primitives": scene.instances().len(), "meshes": scene.meshes().len(),
            "held_triangles": held,
            "bounds_min": if b.is_empty() { None } else { Some(b.min.to_array()) },
            "bounds_max": if b.is_empty() { None } else { Some(b.max.to_array()) },
            "cameras": cameras, "gpu": methods,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("file:       {}", name.display());
    println!("triangles:  {tris} drawn, {held} held (each mesh once)");
    println!("vertices:   {verts} drawn");
    println!(
        "instances:  {} ({} placed primitives of {} distinct)",
        scene.instance_count(),
        scene.instances().len(),
        scene.meshes().len()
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
    println!("cameras:    {}", scene.cameras().len());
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
        "GPU bytes, all in ({VERTEX_BYTES} B/vertex, {TRIANGLE_BYTES} B/triangle, the method's own; \
         with a BVH the vertices inline in leaf order, {LEAF_VERTEX_BYTES} B/triangle, and also \
         32 B/node and a 4 B/triangle id map):"
    );
    for m in &methods {
        if let Some(why) = m["refused"].as_str() {
            println!("  {:<12} refused: {why}", m["accel"].as_str().unwrap_or(""));
            continue;
        }
        let accel = if m["accel"] == m["accel_used"] {
            m["accel"].as_str().unwrap_or("").to_string()
        } else {
            format!(
                "{} ({})",
                m["accel"].as_str().unwrap_or(""),
                m["accel_used"].as_str().unwrap_or("")
            )
        };
        let p = &m["parts"];
        let nodes =
            match (p["node_count"].as_u64(), p["flattened_bytes"].as_u64()) {
                (Some(n), Some(flat)) => {
                    format!(
                ": {} triangles, {} vertices, {} nodes ({n}), {} instances; flattened {flat}{}",
                p["triangles"],
                p["vertices"],
                p["nodes"],
                p["instances"],
                if p["flattened_exact"] == true { "" } else { " (estimated)" }
            )
                }
                (Some(n), None) => format!(
                    ", {n} nodes, depth {}, built in {:.1} ms",
                    p["depth"],
                    p["build_ms"].as_f64().unwrap_or(0.0)
                ),
                _ => String::new(),
            };
        println!(
            "  {:<12} {:<12} {:>12} bytes  ({:.1} B/triangle{nodes}; precomputes {})",
            m["method"].as_str().unwrap_or(""),
            accel,
            m["gpu_bytes"],
            m["bytes_per_triangle"].as_f64().unwrap_or(0.0),
            m["precomputes"].as_str().unwrap_or("")
        );
    }
    Ok(())
}
