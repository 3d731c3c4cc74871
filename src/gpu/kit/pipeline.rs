//! Compute pipelines from composed WGSL, created trusted (the one place that says why that is
//! sound), and error scopes that turn wgpu's errors into [`Error::Gpu`].

use crate::error::{Error, Result};

/// A compute pipeline for `entry` of the WGSL `source`, with one bind group of `entries`.
pub fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    entry: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> wgpu::ComputePipeline {
    compute_pipeline_with(device, label, source, entry, entries, &[])
}

/// [`compute_pipeline`] with values for the module's `override` constants (by name).
///
/// The library's one unsafe block: every pass creates its pipelines here, so the reasons the
/// trusted (unchecked) shaders are sound are stated once.
#[allow(unsafe_code)]
pub fn compute_pipeline_with(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    entry: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    let desc = wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    };
    // SAFETY: naga's runtime checks are (1) clamped buffer indices and (2) a counter that
    // bounds every loop. (1) is unneeded because every index the shaders read is validated on
    // the host before upload (`GpuScene` refuses triangles whose indices are not below the
    // vertex count, and uploads a BVH only as a `CheckedBvh`: every vertex index, id, leaf
    // range and child checked against that geometry; pixel, ray and triangle ranges come from
    // the host's plan, and buffers are sized for them: a ray batch's `prepare` checks that its
    // buffers hold `count` elements), and because a pass encodes only with bind groups of the
    // scene's current buffers (`GpuScene::update` bumps a generation that `encode` checks).
    // (2) is unneeded because every brute-force loop runs over a count from the uniform
    // parameters, and a BVH traversal's loops are bounded by node data that `CheckedBvh`
    // proved: children point forward and no node is shared (each node entered at most once),
    // leaf ranges lie inside the triangle list, and the recomputed depth fits the stack. A
    // two-level scene is a `TwoLevel` that only its own build makes (private fields): each
    // mesh's BVH is checked as a `CheckedBvh` before upload, the top level has one instance
    // per leaf whose slot indexes the instance buffer the same upload sizes, each instance's
    // root is its mesh's first node, and both levels' depths fit the two-level stack (twice
    // the one-level one); `set_instance_transforms` rewrites only arrays of unchanged sizes.
    // The resolve's bisection reads only its own table, within arrayLength. The all-hits
    // queries read their rays, carry and offsets below the counts their `prepare` checked,
    // and the list fill writes a hit only inside its ray's segment and below arrayLength.
    // Together they cost about 2.5x in the brute-force loop on lavapipe.
    let module = unsafe {
        device.create_shader_module_trusted(desc, wgpu::ShaderRuntimeChecks::unchecked())
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries,
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pl),
        module: &module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            ..Default::default()
        },
        cache: None,
    })
}

/// Runs `f` inside an error scope of `filter`; an error the scope caught becomes
/// [`Error::Gpu`] with `what` in front. The scope is popped whether or not `f` succeeds; an
/// error `f` returns itself comes first.
pub fn scoped<T>(
    device: &wgpu::Device,
    filter: wgpu::ErrorFilter,
    what: impl FnOnce() -> String,
    f: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let scope = device.push_error_scope(filter);
    let out = f();
    let caught = pollster::block_on(scope.pop());
    match (out, caught) {
        (Ok(_), Some(e)) => Err(Error::Gpu(format!("{}: {e}", what()))),
        (out, _) => out,
    }
}

/// Waits until the device is idle.
pub fn wait(device: &wgpu::Device) -> Result<()> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))
}
