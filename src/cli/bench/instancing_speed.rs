//! The timing core of `tuvcast bench instancing`: one scene uploaded flat (`Accel::Bvh`) and
//! in two levels (`Accel::TwoLevel`), each cast by its own [`RayCaster`], timed round by round
//! with the order alternating every round (so neither order nor drift on the shared cores
//! favours one), kernel time from GPU timestamps of the whole cast ([`time_view`]: first
//! pass, continuation and resolves), and the paired ratio two-level / flat of each round with
//! its distribution-free 95 % interval ([`Spread`]). The flattened form may be refused (past
//! the triangle limit, or the device's bindings): the refusal's text is kept instead.
//!
//! Both cast with the default BVH kernel (the quad kernel: a 2×2 quad shares one walk, over one
//! level or two); where asked, flat is timed with the one-ray kernel too (`BvhKernel::Plain`),
//! for reference.

use std::time::Instant;

use anyhow::Result;
use tuvcast::gpu::pass::RayCaster;
use tuvcast::{
    Accel, BvhKernel, Camera, GpuContext, GpuScene, Method, RayCasterOptions, Scene, UploadOptions,
};

use super::candidates::Spread;
use super::methods::time_view;

/// One acceleration of one scene, timed.
#[derive(serde::Serialize, Clone, Debug)]
pub struct Timed {
    pub accel: &'static str,
    /// Kernel milliseconds per cast (GPU timestamps; wall time where the device has none).
    pub kernel_ms: Spread,
    /// Host build and upload ([`GpuScene::upload_scene`]), wall milliseconds.
    pub upload_ms: f64,
    /// GPU bytes of the scene ([`GpuScene::gpu_bytes`]).
    pub gpu_bytes: u64,
    /// Whether the timed dispatches finished every ray: false where a two-level walk needs
    /// more continuation rounds than one plan records (then the time leaves those out).
    pub complete: bool,
}

/// A scene timed flat and in two levels, side by side.
#[derive(serde::Serialize, Clone, Debug)]
pub struct Pair {
    pub scene: String,
    pub instances: usize,
    pub held_triangles: usize,
    pub drawn_triangles: usize,
    pub width: u32,
    pub height: u32,
    /// GPU timestamps (else the times are wall times).
    pub timestamps: bool,
    /// `None` where the flattened form was refused ([`Pair::flat_refused`] says why).
    pub flat: Option<Timed>,
    /// Flat cast with the one-ray kernel (`BvhKernel::Plain`), where asked for.
    pub flat_plain: Option<Timed>,
    pub flat_refused: Option<String>,
    pub two_level: Timed,
    /// Per round, two-level kernel time over flat's of the same round.
    pub ratio: Option<Spread>,
    /// Per round, two-level kernel time over flat's with the one-ray kernel.
    pub ratio_to_flat_plain: Option<Spread>,
}

/// Triangles a scene holds: each mesh once.
pub fn held_triangles(scene: &Scene) -> usize {
    scene.meshes().iter().map(|m| m.triangles.len()).sum()
}

/// Uploads `scene` for `accel` with the default method, timing the host build and upload.
fn upload(ctx: &GpuContext, scene: &Scene, accel: Accel) -> Result<(GpuScene, f64)> {
    let t = Instant::now();
    let opts = UploadOptions::with_accel(accel);
    let s = GpuScene::upload_scene(&ctx.device, &ctx.queue, scene, &opts, Method::default())?;
    Ok((s, t.elapsed().as_secs_f64() * 1e3))
}

/// Whether the last cast of `caster` left a ray unfinished past its plan's rounds (waits).
fn left_pending(ctx: &GpuContext, caster: &RayCaster) -> Result<bool> {
    if caster.is_complete() {
        return Ok(false);
    }
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    caster.copy_pending(&mut enc);
    ctx.queue.submit([enc.finish()]);
    Ok(caster.read_pending(&ctx.device)?)
}

/// `entries`' casts of `camera` (each a scene and its caster's options) timed in `rounds`
/// interleaved rounds after one warm-up each, the order reversed every other round. Returns
/// each entry's kernel (else wall) times and whether its warm-up finished every ray.
pub fn interleaved(
    ctx: &GpuContext,
    entries: &[(&GpuScene, RayCasterOptions)],
    camera: &Camera,
    rounds: usize,
) -> Result<Vec<(Vec<f64>, bool)>> {
    let scenes: Vec<&GpuScene> = entries.iter().map(|e| e.0).collect();
    let mut casters: Vec<RayCaster> = entries
        .iter()
        .map(|e| RayCaster::new(&ctx.device, e.1))
        .collect::<tuvcast::Result<_>>()?;
    let mut complete = Vec::new();
    for (c, s) in casters.iter_mut().zip(&scenes) {
        time_view(ctx, c, s, camera)?;
        complete.push(!left_pending(ctx, c)?);
    }
    let mut ms = vec![Vec::new(); scenes.len()];
    for r in 0..rounds.max(1) {
        let order: Vec<usize> = if r % 2 == 0 {
            (0..scenes.len()).collect()
        } else {
            (0..scenes.len()).rev().collect()
        };
        for i in order {
            let (k, w) = time_view(ctx, &mut casters[i], scenes[i], camera)?;
            ms[i].push(k.unwrap_or(w));
        }
    }
    Ok(ms.into_iter().zip(complete).collect())
}

/// Per round, `a[i] / b[i]`.
pub fn paired_ratio(a: &[f64], b: &[f64]) -> Spread {
    Spread::of(a.iter().zip(b).map(|(x, y)| x / y).collect())
}

/// `scene` timed flat and in two levels at `camera` (flat only where `flat_fits`, else
/// refused without trying, for sweeps that keep their flat builds short; the refusal of a
/// tried flat upload is the upload's own error), and with `plain` flat with the one-ray
/// kernel too. Returns the two-level upload too, for the update and memory figures.
pub fn pair(
    ctx: &GpuContext,
    name: &str,
    scene: &Scene,
    camera: &Camera,
    rounds: usize,
    flat_fits: Result<(), String>,
    plain: bool,
) -> Result<(Pair, GpuScene)> {
    eprintln!(
        "{name}: {} instances, {} triangles drawn; {rounds} interleaved rounds",
        scene.instance_count(),
        scene.triangle_count()
    );
    let (two, two_up) = upload(ctx, scene, Accel::TwoLevel)?;
    let flat = match flat_fits {
        Ok(()) => upload(ctx, scene, Accel::Bvh).map_err(|e| format!("{e:#}")),
        Err(why) => Err(why),
    };
    let timestamps = ctx
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let timed = |accel: Accel, s: &GpuScene, up: f64, (ms, complete): (Vec<f64>, bool)| Timed {
        accel: accel.name(),
        kernel_ms: Spread::of(ms),
        upload_ms: up,
        gpu_bytes: s.gpu_bytes(),
        complete,
    };
    let default = RayCasterOptions::default();
    let one_ray = default.with_bvh_kernel(BvhKernel::Plain);
    // Two levels first, then flat with each kernel asked for (all on one camera).
    let mut entries = vec![(&two, default)];
    let flat = flat.inspect_err(|why| eprintln!("{name}: flat refused: {why}"));
    if let Ok((f, _)) = &flat {
        entries.push((f, default));
        if plain {
            entries.push((f, one_ray));
        }
    }
    let t = interleaved(ctx, &entries, camera, rounds)?;
    let ratio = |k: usize| t.get(k).map(|x| paired_ratio(&t[0].0, &x.0));
    let (ratio, ratio_to_flat_plain) = (ratio(1), ratio(2));
    let mut t = t.into_iter();
    let two_level = timed(Accel::TwoLevel, &two, two_up, t.next().expect("timed"));
    let (flat, flat_plain, flat_refused) = match &flat {
        Ok((f, up)) => (
            t.next().map(|x| timed(Accel::Bvh, f, *up, x)),
            t.next().map(|x| timed(Accel::Bvh, f, *up, x)),
            None,
        ),
        Err(why) => (None, None, Some(why.clone())),
    };
    let p = Pair {
        scene: name.to_string(),
        instances: scene.instance_count(),
        held_triangles: held_triangles(scene),
        drawn_triangles: scene.triangle_count(),
        width: camera.width(),
        height: camera.height(),
        timestamps,
        flat,
        flat_plain,
        flat_refused,
        two_level,
        ratio,
        ratio_to_flat_plain,
    };
    for (what, r) in [("flat", &p.ratio), ("flat plain", &p.ratio_to_flat_plain)] {
        if let Some(r) = r {
            eprintln!(
                "{name}: two-level / {what} {:.3} [{:.3}, {:.3}]",
                r.median, r.ci95_lo, r.ci95_hi
            );
        }
    }
    Ok((p, two))
}
