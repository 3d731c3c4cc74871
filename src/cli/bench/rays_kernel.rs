//! `tuvcast bench rays`' kernel part: the ray-batch kernel's own time (GPU timestamps over
//! the whole pass, `RayBatch::encode_timed`) on one batch in one buffer, in the caller's
//! order and sorted ([`tuvcast::gpu::rays::sort`]), for incoherent rays at several batch sizes
//! and for an image's primary rays (already coherent). This is what `RaySort::Auto`'s rule is
//! measured by: where sorting pays, and that it does not for primary rays.

use std::time::Instant;

use anyhow::{bail, Result};
use serde_json::{json, Value};
use tuvcast::gpu::context::GpuContext;
use tuvcast::gpu::rays::sort;
use tuvcast::gpu::rays::HIT_BYTES;
use tuvcast::{Camera, GpuScene, RayBatch, RayCasterOptions, RayDesc};
use wgpu::util::DeviceExt as _;

use super::median;

/// Every pixel's ray of `camera`, row by row (a render's order).
pub fn primary_rays(camera: &Camera) -> Vec<RayDesc> {
    let (w, h) = (camera.width(), camera.height());
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let r = camera.pixel_ray(x, y);
            RayDesc::new(r.origin.as_vec3().to_array(), r.dir.as_vec3().to_array())
        })
        .collect()
}

/// Kernel ms of one pass over `rays` (in this order), through a fresh batch binding.
fn kernel_ms(
    ctx: &GpuContext,
    batch: &mut RayBatch,
    scene: &GpuScene,
    rays: &[RayDesc],
) -> Result<f64> {
    let (device, queue) = (&ctx.device, &ctx.queue);
    let rb = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("bench rays"),
        contents: bytemuck::cast_slice(rays),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let hb = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("bench hits"),
        size: rays.len() as u64 * HIT_BYTES,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    batch.prepare(device, queue, scene, &rb, rays.len() as u32, &hb)?;
    if !batch.is_complete() {
        bail!("the kernel bench takes one-round batches (a flat BVH or the list)");
    }
    let qs = device.create_query_set(&wgpu::QuerySetDescriptor {
        label: Some("bench rays"),
        ty: wgpu::QueryType::Timestamp,
        count: 2,
    });
    let mut enc = device.create_command_encoder(&Default::default());
    batch.encode_timed(
        &mut enc,
        wgpu::ComputePassTimestampWrites {
            query_set: &qs,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        },
    )?;
    queue.submit([enc.finish()]);
    device.poll(wgpu::PollType::wait_indefinitely())?;
    super::methods::timestamp_ms(device, queue, &qs, 2)
}

/// One batch, unsorted and sorted, `repeat` times each, alternating which goes first.
fn case(
    ctx: &GpuContext,
    batch: &mut RayBatch,
    scene: &GpuScene,
    name: &str,
    rays: &[RayDesc],
    repeat: usize,
) -> Result<Value> {
    let t = Instant::now();
    let keys = sort::sort_keys(rays);
    let coherence = sort::coherence(&keys);
    let order = sort::cast_order(rays, tuvcast::RaySort::On).expect("On sorts");
    let sorted = sort::gather(rays, &order);
    let sort_ms = t.elapsed().as_secs_f64() * 1e3;
    let auto = sort::cast_order(rays, tuvcast::RaySort::Auto).is_some();
    let variants = [rays, sorted.as_slice()];
    kernel_ms(ctx, batch, scene, variants[0])?; // warm-up
    let mut ms = [Vec::new(), Vec::new()];
    for rep in 0..repeat.max(1) {
        let order = if rep % 2 == 0 { [0, 1] } else { [1, 0] };
        for k in order {
            ms[k].push(kernel_ms(ctx, batch, scene, variants[k])?);
        }
    }
    let [off, on] = ms.map(median);
    let mrays = |ms: f64| rays.len() as f64 / ms / 1e3;
    eprintln!(
        "bench rays: kernel {name} ({} rays): {:.2} Mrays/s in order, {:.2} sorted (coherence {coherence:.1} bits, log2 n {:.1}: auto {})",
        rays.len(),
        mrays(off),
        mrays(on),
        sort::sorted_coherence(rays.len()),
        if auto { "sorts" } else { "keeps the order" }
    );
    Ok(json!({
        "batch": name,
        "rays": rays.len(),
        "kernel_ms": { "in_order": off, "sorted": on },
        "mrays_per_s": { "in_order": mrays(off), "sorted": mrays(on) },
        "sorted_speedup": off / on,
        "sort_host_ms": sort_ms,
        "coherence_bits": coherence,
        "sorted_coherence_bits": sort::sorted_coherence(rays.len()),
        "auto_sorts": auto,
    }))
}

/// The kernel cases of one scene: incoherent batches of each of `counts` (the first `n` of
/// `incoherent`) and `camera`'s primary rays. `None` without `TIMESTAMP_QUERY`.
pub fn run(
    ctx: &GpuContext,
    scene: &GpuScene,
    incoherent: &[RayDesc],
    counts: &[usize],
    camera: &Camera,
    repeat: usize,
) -> Result<Option<Value>> {
    if !ctx
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY)
    {
        return Ok(None);
    }
    let mut batch = RayBatch::new(&ctx.device, RayCasterOptions::default())?;
    let mut cases = Vec::new();
    for &n in counts {
        let rays = &incoherent[..n.min(incoherent.len())];
        cases.push(case(ctx, &mut batch, scene, "incoherent", rays, repeat)?);
    }
    let primary = primary_rays(camera);
    let name = format!("primary {}x{}", camera.width(), camera.height());
    cases.push(case(ctx, &mut batch, scene, &name, &primary, repeat)?);
    Ok(Some(json!(cases)))
}
