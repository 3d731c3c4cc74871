//! The top-level update of `tuvcast bench instancing`: [`GpuScene::set_instance_transforms`]
//! on a two-level scene (the 10,000-instance one), every instance moved each round, timed on
//! the host (the top level rebuilt, its nodes, escapes and instances written), then the same
//! with the writes submitted and waited for, then the frame cast after it (kernel and wall
//! time of [`time_view`], whose first submit carries the writes).

use std::time::Instant;

use anyhow::Result;
use glam::{DMat4, DVec3};
use tuvcast::gpu::pass::RayCaster;
use tuvcast::{Camera, GpuContext, GpuScene, RayCasterOptions};

use super::candidates::Spread;
use super::methods::time_view;

#[derive(serde::Serialize, Clone, Debug)]
pub struct Update {
    pub instances: usize,
    pub rounds: usize,
    /// `set_instance_transforms` alone: host rebuild of the top level and the queued writes.
    pub set_ms: Spread,
    /// The same call, then an empty submit and a wait: the writes done on the device.
    pub set_and_flush_ms: Spread,
    /// The frame cast after an update (GPU timestamps; wall where the device has none).
    pub frame_kernel_ms: Spread,
    /// The same frame, wall time of its submits and waits.
    pub frame_wall_ms: Spread,
    /// The pass's own per-view buffers at this view (parameters, carried hits, continuation
    /// state: [`RayCaster::scratch_bytes`]), next to the scene's.
    pub pass_scratch_bytes: u64,
}

/// `worlds` each moved by a translation of its own, different every round: a deterministic
/// wobble of at most `step` per axis, so the instances' boxes move against each other and the
/// rebuilt top level really changes.
fn moved(worlds: &[DMat4], round: usize, step: f64) -> Vec<DMat4> {
    (worlds.iter().enumerate())
        .map(|(k, w)| {
            let a = (k as f64) * 0.618 + round as f64;
            let d = DVec3::new(a.sin(), (1.3 * a).cos(), (0.7 * a).sin()) * step;
            DMat4::from_translation(d) * *w
        })
        .collect()
}

pub fn run(
    ctx: &GpuContext,
    scene: &mut GpuScene,
    worlds: &[DMat4],
    step: f64,
    camera: &Camera,
    rounds: usize,
) -> Result<Update> {
    eprintln!(
        "update: {} instances, {rounds} rounds of set_instance_transforms",
        worlds.len()
    );
    let mut caster = RayCaster::new(&ctx.device, RayCasterOptions::default())?;
    time_view(ctx, &mut caster, scene, camera)?;
    let (mut set, mut flush, mut kernel, mut wall) = (vec![], vec![], vec![], vec![]);
    for r in 0..rounds.max(1) {
        // Each round: one update timed alone, another (other positions) timed with its flush,
        // then a frame.
        let w = moved(worlds, r, step);
        let t = Instant::now();
        scene.set_instance_transforms(&ctx.queue, &w)?;
        set.push(t.elapsed().as_secs_f64() * 1e3);
        let w = moved(worlds, r + rounds, step);
        let t = Instant::now();
        scene.set_instance_transforms(&ctx.queue, &w)?;
        ctx.queue.submit([]);
        ctx.device.poll(wgpu::PollType::wait_indefinitely())?;
        flush.push(t.elapsed().as_secs_f64() * 1e3);
        let (k, wl) = time_view(ctx, &mut caster, scene, camera)?;
        kernel.push(k.unwrap_or(wl));
        wall.push(wl);
    }
    // Put the scene back where it was, for whatever comes after.
    scene.set_instance_transforms(&ctx.queue, worlds)?;
    Ok(Update {
        instances: worlds.len(),
        rounds: rounds.max(1),
        set_ms: Spread::of(set),
        set_and_flush_ms: Spread::of(flush),
        frame_kernel_ms: Spread::of(kernel),
        frame_wall_ms: Spread::of(wall),
        pass_scratch_bytes: caster.scratch_bytes(),
    })
}
