//! The core of the embed example (`examples/embed/main.rs`), in a file of its own so that
//! `tests/embed.rs` can pull it in with `#[path]`, run it and check its pixels. It uses only
//! tuvcast's public API, as an application would; it is not part of the library.
//!
//! [`run_embed`] does what an application embedding tuvcast does, on the caller's device:
//!
//! 1. rasterises its own content (two overlapping vertex-coloured triangles, with its own
//!    `depth32float` depth buffer) into its own colour texture;
//! 2. records tuvcast's [`RayCaster`] pass into the **same** command encoder, writing
//!    tuvcast's depth / barycentric / id textures;
//! 3. composites with a render pass that reads tuvcast's `r32float` depth with `textureLoad`
//!    (it is not filterable): where tuvcast hit, a grey depth shade (near = bright); elsewhere
//!    the raster colour;
//! 4. submits once and reads the textures back.

// The example's binary and the test each use part of this file.
#![allow(dead_code)]

use tuvcast::gpu::kit::{copy_rows, read_rows};
use tuvcast::gpu::pass::create_targets;
use tuvcast::{
    Camera, Error, GpuScene, RayCaster, RayCasterOptions, RenderOptions, Result, Scene, Targets,
};

/// Colour format of the example's own textures.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The example's raster: two vertex-coloured triangles in clip space. The near one
/// (z = 0.25) is drawn before the far one (z = 0.5), so the depth buffer decides what shows.
const RASTER_WGSL: &str = r#"
struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) colour: vec3<f32>,
}

@vertex
fn vs(@builtin(vertex_index) i: u32) -> VsOut {
    // Triangle 0 (near, z = 0.25) is drawn first; triangle 1 (far, z = 0.5) second.
    var p = array<vec3<f32>, 6>(
        vec3<f32>(-0.9, -0.9, 0.25), vec3<f32>(0.2, -0.9, 0.25), vec3<f32>(-0.9, 0.6, 0.25),
        vec3<f32>(-1.0, -1.0, 0.5), vec3<f32>(3.0, -1.0, 0.5), vec3<f32>(-1.0, 3.0, 0.5),
    );
    var c = array<vec3<f32>, 6>(
        vec3<f32>(1.0, 0.2, 0.1), vec3<f32>(1.0, 0.6, 0.1), vec3<f32>(0.9, 0.1, 0.5),
        vec3<f32>(0.1, 0.2, 0.8), vec3<f32>(0.1, 0.8, 0.4), vec3<f32>(0.3, 0.1, 0.9),
    );
    var o: VsOut;
    o.pos = vec4<f32>(p[i], 1.0);
    o.colour = c[i];
    return o;
}

@fragment
fn fs(v: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(v.colour, 1.0);
}
"#;

/// The composite: a full-screen triangle reading the raster colour and tuvcast's depth.
const COMPOSITE_WGSL: &str = r#"
struct Shade {
    near: f32,
    far: f32,
    _pad0: f32,
    _pad1: f32,
}

@group(0) @binding(0) var raster: texture_2d<f32>;
// tuvcast's r32float depth target: unfilterable, so textureLoad (no sampler).
@group(0) @binding(1) var tuv_depth: texture_2d<f32>;
@group(0) @binding(2) var<uniform> shade: Shade;

@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(xy * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(floor(pos.xy));
    let t = textureLoad(tuv_depth, p, 0).r;
    // +inf on a miss: compare the bits, not the value (no isinf in WGSL).
    if ((bitcast<u32>(t) & 0x7f800000u) != 0x7f800000u) {
        let s = clamp(1.0 - (t - shade.near) / (shade.far - shade.near), 0.0, 1.0);
        let g = 0.15 + 0.85 * s;
        return vec4<f32>(g, g, g, 1.0);
    }
    return textureLoad(raster, p, 0);
}
"#;

/// What [`run_embed`] produced, read back (rows top-down, tightly packed).
pub struct EmbedOutput {
    pub width: u32,
    pub height: u32,
    /// The composite, RGBA8.
    pub composite: Vec<u8>,
    /// The example's own raster, RGBA8.
    pub raster: Vec<u8>,
    /// tuvcast's depth target (ray distance t; `+inf` on a miss).
    pub depth: Vec<f32>,
    /// The shading range used: `near` is brightest.
    pub near: f32,
    pub far: f32,
}

impl EmbedOutput {
    /// The composite's grey level at a hit of depth `t`, as the composite shader computes it,
    /// in 0..=1.
    pub fn shade(&self, t: f32) -> f32 {
        let s = (1.0 - (t - self.near) / (self.far - self.near)).clamp(0.0, 1.0);
        0.15 + 0.85 * s
    }

    /// RGB of the composite, for a PNG.
    pub fn composite_rgb(&self) -> Vec<u8> {
        self.composite
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect()
    }
}

/// The camera for `scene`: its first glTF camera fitted to `width`×`height`, else a framing
/// camera.
pub fn scene_camera(scene: &Scene, width: u32, height: u32) -> Result<Camera> {
    match scene.cameras().first() {
        Some(c) => Camera::new(
            width,
            height,
            c.projection.fit(width, height),
            c.cam_to_world,
        ),
        None => Camera::framing(&scene.bounds(), width, height),
    }
}

/// A 2D texture of one mip and one sample (the example's targets; the embed tests' too).
pub fn texture(
    device: &wgpu::Device,
    label: &str,
    w: u32,
    h: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

fn pipeline(
    device: &wgpu::Device,
    label: &str,
    src: &str,
    layout: Option<&wgpu::PipelineLayout>,
    depth: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: depth,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(COLOR_FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Rasterise, cast with tuvcast and composite in one encoder on the caller's device (see the
/// [module docs](self)).
pub fn run_embed(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    camera: &Camera,
) -> Result<EmbedOutput> {
    let (w, h) = (camera.width(), camera.height());
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    use wgpu::TextureUsages as U;

    // --- The application's own resources and pipelines.
    let raster_tex = texture(
        device,
        "app raster",
        w,
        h,
        COLOR_FORMAT,
        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
    );
    let depth_buf = texture(
        device,
        "app depth",
        w,
        h,
        wgpu::TextureFormat::Depth32Float,
        U::RENDER_ATTACHMENT,
    );
    let out_tex = texture(
        device,
        "app composite",
        w,
        h,
        COLOR_FORMAT,
        U::RENDER_ATTACHMENT | U::COPY_SRC,
    );
    let raster_pipe = pipeline(
        device,
        "app raster",
        RASTER_WGSL,
        None,
        Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
    );
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("app composite"),
        entries: &[
            tex_entry(0, true),
            // r32float is not filterable: the binding says so.
            tex_entry(1, false),
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
        ],
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("app composite"),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    let composite_pipe = pipeline(device, "app composite", COMPOSITE_WGSL, Some(&pl), None);

    // --- tuvcast: scene upload, targets (with TEXTURE_BINDING to sample them), the pass.
    let gpu_scene = GpuScene::from_scene(device, queue, scene)?;
    let [tdepth, tbary, tids] = create_targets(device, w, h, U::TEXTURE_BINDING | U::COPY_SRC);
    let mut caster = RayCaster::new(device, RayCasterOptions::default())?;
    let targets = Targets::new(&tdepth, &tbary, &tids);
    caster.prepare(
        device,
        queue,
        &gpu_scene,
        camera,
        &targets,
        &RenderOptions::default(),
    )?;

    // Shading range from the scene's bounding sphere as seen from the camera.
    let bounds = scene.bounds();
    let eye = camera.cam_to_world().w_axis.truncate();
    let (c, r) = if bounds.is_empty() {
        (glam::DVec3::ZERO, 1.0)
    } else {
        (bounds.center(), 0.5 * bounds.diagonal())
    };
    let d = (c - eye).length();
    let (near, far) = ((d - r).max(0.0) as f32, (d + r).max(1e-6) as f32);
    let far = if far > near { far } else { near + 1.0 };
    let shade = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("app shade"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&shade, 0, bytemuck::cast_slice(&[near, far, 0.0, 0.0]));
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let (raster_view, depth_view, out_view, tdepth_view) = (
        view(&raster_tex),
        view(&depth_buf),
        view(&out_tex),
        view(&tdepth),
    );
    let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("app composite"),
        layout: &bgl,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&raster_view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&tdepth_view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: shade.as_entire_binding(),
            },
        ],
    });

    // --- One encoder: raster, tuvcast, composite, readback copies.
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("app frame"),
    });
    {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("app raster"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &raster_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: 0.05,
                        g: 0.05,
                        b: 0.1,
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&raster_pipe);
        pass.draw(0..6, 0..1);
    }
    caster.encode(&mut enc)?;
    {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("app composite"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &out_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&composite_pipe);
        pass.set_bind_group(0, &bg, &[]);
        pass.draw(0..3, 0..1);
    }
    let reads = [(&out_tex, 4u32), (&raster_tex, 4), (&tdepth, 4)]
        .map(|(tex, bpp)| (copy_rows(device, &mut enc, tex, bpp), bpp));
    queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(Error::Gpu(format!("embed example: {e}")));
    }
    let [composite, raster, depth] = reads.map(|(buf, bpp)| read_rows(device, &buf, w, h, bpp));
    Ok(EmbedOutput {
        width: w,
        height: h,
        composite: composite?,
        raster: raster?,
        depth: bytemuck::pod_collect_to_vec(&depth?),
        near,
        far,
    })
}

fn tex_entry(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}
