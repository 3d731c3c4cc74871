//! The WGSL slab test run on a real adapter (lavapipe on CI), against the CPU one. Like every
//! GPU test here it fails, rather than skips, where no adapter exists.

use glam::Vec3;
use tuvcast::accel::{ray_box::overlaps, BvhNode, RayBox, BVH_WGSL};
use wgpu::util::DeviceExt;

const KERNEL: &str = r#"
struct Case {
    origin: vec3<f32>,
    t_min: f32,
    dir: vec3<f32>,
    t_max: f32,
}
@group(0) @binding(0) var<storage, read> cases: array<Case>;
@group(0) @binding(1) var<storage, read> boxes: array<BvhNode>;
@group(0) @binding(2) var<storage, read_write> out: array<vec4<f32>>;
@group(0) @binding(3) var<uniform> scene_scale: vec4<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&cases)) {
        return;
    }
    let c = cases[i];
    let r = bvh_ray(c.origin, c.dir, scene_scale.x);
    let iv = bvh_interval(r, boxes[i]);
    out[i] = vec4<f32>(iv, select(0.0, 1.0, bvh_overlaps(iv, c.t_min, c.t_max)), 0.0);
}
"#;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Case {
    origin: [f32; 3],
    t_min: f32,
    dir: [f32; 3],
    t_max: f32,
}

struct Rng(u64);
impl Rng {
    fn f32(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    }
    fn v(&mut self) -> Vec3 {
        Vec3::new(self.f32(), self.f32(), self.f32())
    }
    /// Mostly ordinary values, sometimes an exact 0 or a snap to a box plane.
    fn pick(&mut self, x: f32, snap: f32) -> f32 {
        match ((self.f32() + 1.0) * 4.0) as u32 {
            0 => 0.0,
            1 => snap,
            _ => x,
        }
    }
}

fn cases(n: usize) -> (Vec<Case>, Vec<BvhNode>) {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut cs = Vec::with_capacity(n);
    let mut bs = Vec::with_capacity(n);
    for _ in 0..n {
        let a = rng.v() * 3.0;
        let b = a + (rng.v() + Vec3::ONE) * 0.7;
        let mut o = rng.v() * 6.0;
        for k in 0..3 {
            let plane = if rng.f32() < 0.0 { a[k] } else { b[k] };
            o[k] = rng.pick(o[k], plane);
        }
        let mut d = rng.v();
        if rng.f32() < 0.0 {
            // Aim at a point of the box, so that about half the cases hit.
            let f = (rng.v() + Vec3::ONE) * 0.5;
            d = a + (b - a) * f - o;
        }
        for k in 0..3 {
            d[k] = rng.pick(d[k], 0.0);
        }
        let d = if d == Vec3::ZERO { Vec3::Z } else { d };
        cs.push(Case {
            origin: o.to_array(),
            t_min: 0.0,
            dir: d.to_array(),
            t_max: if rng.f32() < 0.0 { 1e30 } else { 4.0 },
        });
        bs.push(BvhNode::leaf(a.min(b), a.max(b), 0, 1));
    }
    (cs, bs)
}

fn adapter() -> (wgpu::Device, wgpu::Queue, String) {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
    let instance = wgpu::Instance::new(desc);
    let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
        &instance, None,
    ))
    .unwrap_or_else(|e| {
        panic!("no GPU adapter (GPU tests fail, not skip; set WGPU_ADAPTER_NAME=llvmpipe): {e}")
    });
    let name = adapter.get_info().name;
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
            .unwrap_or_else(|e| panic!("cannot create a device on {name}: {e}"));
    (device, queue, name)
}

#[test]
fn wgsl_slab_matches_cpu() {
    let (device, queue, name) = adapter();
    let scale = 4.5f32;
    let (cs, bs) = cases(4096);
    let src = format!("{BVH_WGSL}\n{KERNEL}");
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("bvh slab test"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: None,
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let storage = |data: &[u8]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: data,
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let cases_buf = storage(bytemuck::cast_slice(&cs));
    let boxes_buf = storage(bytemuck::cast_slice(&bs));
    let out_size = (16 * cs.len()) as u64;
    let out_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: out_size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: out_size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let scale_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&[scale, 0.0, 0.0, 0.0]),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: cases_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: boxes_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: out_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: scale_buf.as_entire_binding(),
            },
        ],
    });
    let mut enc = device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((cs.len() as u32).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&out_buf, 0, &read_buf, 0, out_size);
    queue.submit([enc.finish()]);
    let slice = read_buf.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.unwrap());
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let got: Vec<[f32; 4]> = bytemuck::cast_slice(&slice.get_mapped_range().unwrap()).to_vec();

    let (mut exact, mut hits) = (0, 0);
    for (i, (c, b)) in cs.iter().zip(&bs).enumerate() {
        let r = RayBox::new(Vec3::from(c.origin), Vec3::from(c.dir), scale);
        let (tn, tf) = r.node_interval(b);
        let hit = overlaps(tn, tf, c.t_min, c.t_max);
        let g = got[i];
        assert!(g[0].is_finite() && g[1].is_finite(), "case {i}: GPU {g:?}");
        // The decision must agree. The distances may differ by the GPU's division accuracy
        // (WGSL allows 2.5 ulp), far inside the widening.
        assert_eq!(g[2] == 1.0, hit, "case {i}: CPU ({tn}, {tf}) GPU {g:?}");
        hits += hit as usize;
        let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * a.abs().max(b.abs()).max(1.0);
        assert!(
            close(g[0], tn) && close(g[1], tf),
            "case {i}: CPU ({tn}, {tf}) GPU {g:?}"
        );
        exact += (g[0].to_bits() == tn.to_bits() && g[1].to_bits() == tf.to_bits()) as usize;
    }
    assert!(
        hits > 100 && hits < cs.len() - 100,
        "{hits} hits: cases too one-sided"
    );
    eprintln!(
        "{name}: {} slab decisions agree ({hits} hits), {exact} intervals bit-identical",
        cs.len()
    );
}
