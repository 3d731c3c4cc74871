//! `tuvcast bench peer-scene`: writes one of the lab's instanced scenes
//! ([`tuvcast::lab::instanced`]) for the peer scripts (scripts/peers/): the GLB in both forms
//! (one node per placement, and EXT_mesh_gpu_instancing), each with its framing camera, and the
//! flattened world-space triangles as NPY, which a peer (Embree) casts against.
//!
//! The flattened triangles are those `tuvcast::load` reads from the written files, not the
//! in-memory layout's, so the peer checks what a user's render of the file sees; both forms
//! must flatten to the same triangles, or nothing is written.

use std::path::PathBuf;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use tuvcast::io::{self, AtomicSet};
use tuvcast::lab::instanced::{
    nested_field, sphere_field, write_glb, Arrangement, FieldSpec, GlbForm,
};
use tuvcast::{Limits, LoadOptions};

#[derive(Args, Debug)]
pub struct PeerSceneArgs {
    /// Placements of the sphere.
    #[arg(long, default_value_t = 64)]
    pub instances: usize,
    /// About this many triangles per sphere (20,000 gives a 20,480-triangle icosphere).
    #[arg(long, default_value_t = 20_000)]
    pub triangles: usize,
    /// Seed of the placements' jitter, rotations and scales.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Uniform scale of the whole scene.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Every Nth placement mirrors (negative determinant); 0: none.
    #[arg(long, default_value_t = 5)]
    pub mirror_every: usize,
    /// Seeded random (overlapping) positions instead of the grid.
    #[arg(long)]
    pub random: bool,
    /// Under a rotating, non-uniformly scaling parent transform.
    #[arg(long)]
    pub nested: bool,
    /// Image size the written camera is framed for (its aspect ratio).
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Output folder (created): scene_nodes.glb, scene_ext.glb, flat_positions.npy (f32, V×3),
    /// flat_triangles.npy (u32, T×3), flat_mirrored.npy (u8, T).
    #[arg(long, default_value = "out/peers")]
    pub out: PathBuf,
    /// Write only the two GLBs, not the flattened triangles (for scenes whose flattened form
    /// would not fit: 10,000 instances of an 82k-triangle sphere draw 819M triangles).
    #[arg(long)]
    pub no_flat: bool,
}

pub fn run(a: &PeerSceneArgs) -> Result<()> {
    let spec = FieldSpec::new(a.instances, a.triangles)
        .with_seed(a.seed)
        .with_scale(a.scale)
        .with_mirror_every(a.mirror_every)
        .with_arrangement(if a.random {
            Arrangement::Random
        } else {
            Arrangement::Grid
        });
    let layout = if a.nested {
        nested_field(&spec)
    } else {
        sphere_field(&spec)
    };
    let camera = layout.camera(a.width, a.height)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let limits = Limits::default();
    let mut set = AtomicSet::new();
    let mut flat = Vec::new();
    for form in [GlbForm::Nodes, GlbForm::Ext] {
        let glb = write_glb(&layout, form, Some(&camera));
        let path = a.out.join(format!("scene_{}.glb", form.name()));
        let scene = tuvcast::load_slice(&glb, None, &path, &LoadOptions::default())?;
        if !a.no_flat {
            flat.push(scene.geometry_within(limits.max_triangles, limits.max_vertices)?);
        }
        set.add_bytes(&path, &glb)?;
    }
    if a.no_flat {
        set.commit()?;
        return Ok(());
    }
    let g = &flat[0];
    if flat[1] != *g {
        bail!("the node and EXT_mesh_gpu_instancing forms flatten to different triangles");
    }
    let pos: Vec<f32> = g.positions.iter().flat_map(|p| p.to_array()).collect();
    let tris: Vec<u32> = g.triangles.iter().flatten().copied().collect();
    let mirrored: Vec<u8> = g.mirrored.iter().map(|&m| m as u8).collect();
    let (v, t) = (g.positions.len(), g.triangle_count());
    set.add_bytes(
        a.out.join("flat_positions.npy"),
        &io::encode_npy(&[v, 3], &pos)?,
    )?;
    set.add_bytes(
        a.out.join("flat_triangles.npy"),
        &io::encode_npy(&[t, 3], &tris)?,
    )?;
    set.add_bytes(
        a.out.join("flat_mirrored.npy"),
        &io::encode_npy(&[t], &mirrored)?,
    )?;
    set.commit()?;
    println!(
        "peer-scene: {} instances, {} triangles held, {} drawn ({} mirrored), {} vertices flattened",
        layout.instance_count(),
        layout.held_triangles(),
        t,
        mirrored.iter().filter(|&&m| m == 1).count(),
        v
    );
    println!("wrote {}", a.out.display());
    Ok(())
}
