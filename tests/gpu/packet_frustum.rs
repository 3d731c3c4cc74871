//! The packet kernel's frustum test (`frustum_misses` in shaders/cast_bvh_packet.wgsl) run on
//! the adapter against each ray's own widened slab test (`lane_entry`, the one the walk takes
//! a node by): over 4x4 blocks of pinhole rays (one origin) and orthographic ones (a slab of
//! origins), at scales 2^-40 … 2^40, with boxes whose face lies within a few widening margins
//! δ of a ray (so the exact box is missed and the widened one taken, or not), it must NEVER
//! say "every ray misses" where some ray's own test takes the box. GPU tests fail, not skip,
//! without an adapter.

use glam::DVec3;
use wgpu::util::DeviceExt;

use crate::common::gpu::renderer;

const PROBE: &str = r#"
struct Block {
    // w: the scene scale of `bvh_ray`.
    o0: vec4<f32>,
    odx: vec4<f32>,
    ody: vec4<f32>,
    d0: vec4<f32>,
    ddx: vec4<f32>,
    ddy: vec4<f32>,
    // w: t_min.
    box_min: vec4<f32>,
    // w: every ray's nearest hit so far (and so the block's `t_far`).
    box_max: vec4<f32>,
}
@group(0) @binding(20) var<storage, read> blocks: array<Block>;
@group(0) @binding(21) var<storage, read_write> verdicts: array<vec2<u32>>;

@compute @workgroup_size(64)
fn probe(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&blocks)) {
        return;
    }
    let b = blocks[i];
    let n = BvhNode(b.box_min.xyz, 0u, b.box_max.xyz, 0u);
    var p: Packet;
    p.count = PACKET_MAX;
    var any = false;
    for (var j = 0u; j < PACKET_MAX; j = j + 1u) {
        let fx = f32(j % 4u);
        let fy = f32(j / 4u);
        let o = b.o0.xyz + fx * b.odx.xyz + fy * b.ody.xyz;
        let d = normalize(b.d0.xyz + fx * b.ddx.xyz + fy * b.ddy.xyz);
        let start = Traced(Hit(b.box_max.w, 0.0, 0.0, MISS_ID), 0u, 0u);
        packet_lanes[j] = Lane(o, d, bvh_ray(o, d, b.o0.w), b.box_min.w, b.box_max.w, start, 0u, 0u, 1.0);
        any = any || lane_entry(packet_lanes[j], n, true).hit;
    }
    let miss = frustum_misses(packet_frustum(&p), n, b.box_min.w, b.box_max.w);
    verdicts[i] = vec2<u32>(u32(miss), u32(any));
}
"#;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Block {
    o0: [f32; 4],
    odx: [f32; 4],
    ody: [f32; 4],
    d0: [f32; 4],
    ddx: [f32; 4],
    ddy: [f32; 4],
    box_min: [f32; 4],
    box_max: [f32; 4],
}

/// Blocks and boxes, and for each whether the box lies exactly outside the ray it was placed
/// at (so only the widening can take it).
fn blocks(n: usize) -> Vec<(Block, bool)> {
    let mut rng = tuvcast::procedural::SplitMix64(0x5eed_f0c5);
    let mut f = move || rng.next_f32() as f64 * 2.0 - 1.0;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let s = 2f64.powi([-40, -20, 0, 20, 40][i % 5]);
        let v = |f: &mut dyn FnMut() -> f64| DVec3::new(f(), f(), f());
        let o0 = v(&mut f) * 3.0 * s;
        let ortho = i % 2 == 1;
        let (odx, ody) = if ortho {
            (v(&mut f) * 0.01 * s, v(&mut f) * 0.01 * s)
        } else {
            (DVec3::ZERO, DVec3::ZERO)
        };
        let mut d0 = v(&mut f);
        if i % 7 == 0 {
            d0.x = 0.0; // an axis-parallel block: a direction component crosses 0
        }
        let d0 = if d0.length() < 0.1 { DVec3::Z } else { d0 };
        let (ddx, ddy) = (v(&mut f) * 0.01, v(&mut f) * 0.01);
        // A box face within a few δ of ray j's point at t.
        let j = (f() * 8.0 + 8.0) as usize % 16;
        let (fx, fy) = ((j % 4) as f64, (j / 4) as f64);
        let o = o0 + fx * odx + fy * ody;
        let d = (d0 + fx * ddx + fy * ddy).normalize();
        let t = (f() + 2.0) * s;
        let at = o + d * t;
        let delta = 2f64.powi(-14) * (o.abs().max_element() + s);
        let u = f() * 3.0;
        let axis = i % 3;
        let half = (v(&mut f).abs() * 0.05 + DVec3::splat(0.001)) * s;
        let mut lo = at - half;
        let mut hi = at + half;
        lo[axis] = at[axis] + u * delta;
        hi[axis] = lo[axis] + 2.0 * half[axis];
        let t_min = if i % 11 == 0 { f64::NEG_INFINITY } else { 0.0 };
        let t_far = if i % 3 == 0 { 1e30 } else { t * (1.5 + f()) };
        let w = |x: DVec3, w: f64| [x.x as f32, x.y as f32, x.z as f32, w as f32];
        let b = Block {
            o0: w(o0, s),
            odx: w(odx, 0.0),
            ody: w(ody, 0.0),
            d0: w(d0, 0.0),
            ddx: w(ddx, 0.0),
            ddy: w(ddy, 0.0),
            box_min: w(lo, t_min),
            box_max: w(hi, t_far),
        };
        out.push((b, u > 0.0));
    }
    out
}

#[test]
fn packet_frustum_never_skips_a_box_a_ray_takes() {
    // The renderer's device: the probe composes the product's packet module.
    let r = renderer(tuvcast::Method::Mt, tuvcast::Accel::Bvh);
    let (device, queue) = (r.device(), r.queue());
    let cases = blocks(20_000);
    let src = format!(
        "{}\n{PROBE}",
        tuvcast::shaders::bvh_packet_module(tuvcast::Method::Mt)
    );
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("packet frustum probe"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: None,
        layout: None,
        module: &module,
        entry_point: Some("probe"),
        compilation_options: Default::default(),
        cache: None,
    });
    let data: Vec<Block> = cases.iter().map(|c| c.0).collect();
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&data),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (8 * data.len()) as u64;
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 20,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 21,
                resource: out.as_entire_binding(),
            },
        ],
    });
    let mut enc = device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((data.len() as u32).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&out, 0, &read, 0, size);
    queue.submit([enc.finish()]);
    let slice = read.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.unwrap());
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let got: Vec<[u32; 2]> = bytemuck::cast_slice(&slice.get_mapped_range().unwrap()).to_vec();
    let (mut culled, mut taken, mut widened) = (0, 0, 0);
    for (i, (v, (_, outside))) in got.iter().zip(&cases).enumerate() {
        let (miss, any) = (v[0] == 1, v[1] == 1);
        assert!(
            !(miss && any),
            "case {i}: the frustum skips a box a ray takes"
        );
        culled += miss as usize;
        taken += any as usize;
        widened += (any && *outside) as usize;
    }
    // Not vacuous: the frustum culls many boxes, rays take many, and many are taken only
    // through the widening (the face is exactly beyond the ray it was placed at).
    let n = cases.len();
    assert!(culled > n / 10, "{culled} of {n} culled");
    assert!(taken > n / 10, "{taken} of {n} taken");
    assert!(
        widened > n / 50,
        "{widened} of {n} taken through the widening"
    );
    eprintln!("{n} blocks: {culled} culled, {taken} taken, {widened} through the widening");
}
