//! The GPU FMA probe (`shaders/fma_probe.wgsl`): whether the device fuses `fma`, contracts a
//! plain `a * b - c`, and fuses `dot`. It tells which rounding of the CPU mirrors
//! ([`crate::lab::mirror::Plain`] or [`crate::lab::mirror::Fused`]) should match the device.

use crate::error::{Error, Result};

/// What the device does with multiply-adds, from `shaders/fma_probe.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct FmaReport {
    /// WGSL `fma(a, b, c)` rounds once (is a true fused multiply-add).
    pub fma_is_fused: bool,
    /// A plain `a * b - c` is contracted into a fused multiply-add by the compiler.
    pub plain_mul_sub_is_contracted: bool,
    /// `dot(a, b)` of vec3 rounds like a chain of fused multiply-adds.
    pub dot_is_fused: bool,
}

/// Runs `shaders/fma_probe.wgsl` on `device`.
pub fn probe_fma(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<FmaReport> {
    // a = 1 + 2^-12: a·a = 1 + 2^-11 + 2^-24 exactly, and rounds to 1 + 2^-11 in f32.
    let a = 1.0f32 + 2f32.powi(-12);
    let p = a * a;
    let input: [f32; 4] = [a, a, p, 0.0];
    let src = include_str!("../../../shaders/fma_probe.wgsl");
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("tuvcast fma probe"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("tuvcast fma probe"),
        layout: None,
        module: &module,
        entry_point: Some("fma_probe"),
        compilation_options: Default::default(),
        cache: None,
    });
    let buf = |usage, size| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tuvcast fma probe"),
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let inb = buf(
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        16,
    );
    queue.write_buffer(&inb, 0, bytemuck::cast_slice(&input));
    let outb = buf(
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        16,
    );
    let rb = buf(
        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        16,
    );
    let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: inb.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: outb.as_entire_binding(),
            },
        ],
    });
    let mut enc = device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }
    enc.copy_buffer_to_buffer(&outb, 0, &rb, 0, 16);
    queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(Error::Gpu(format!("fma probe: {e}")));
    }
    let out: Vec<f32> = bytemuck::pod_collect_to_vec(&crate::gpu::kit::read_buffer(device, &rb)?);
    Ok(FmaReport {
        fma_is_fused: out[0] != 0.0,
        plain_mul_sub_is_contracted: out[1] != 0.0,
        dot_is_fused: out[2] != 0.0,
    })
}
