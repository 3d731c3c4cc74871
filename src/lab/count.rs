//! [`RayCounter`]: the all-hits count pass over explicit rays (`shaders/cast_count.wgsl`),
//! used by the accuracy and stability suites. Per ray it returns the method's nearest hit, how
//! many triangles it reports hit, and how many tests gave non-finite output. A lab pass, built
//! from the same toolkit ([`crate::gpu::kit`]) and planner ([`crate::gpu::plan`]) as the
//! product's passes.

use glam::Vec3;

pub use crate::layout::{CountOut, CountParams};

use crate::error::Result;
use crate::gpu::kit::bind::{entry, OUTPUT, RAYS};
use crate::gpu::kit::params::{offset, slot_binding};
use crate::gpu::kit::{
    compute_pipeline, create, pass_layout_entries, read_pod, scoped, wait, Output, ParamSlots,
};
use crate::gpu::plan::{chunks, RAY_WORKGROUP};
use crate::gpu::scene::GpuScene;
use crate::layout::RayDesc;
use crate::shaders::{self, Intersector};

/// A ray in f32, exactly as the shader receives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray32 {
    pub orig: Vec3,
    pub dir: Vec3,
}

/// Triangles per dispatch (lavapipe's per-invocation loop limit is 65,535).
const CHUNK: u32 = 32_768;

/// The count pipeline for one method (or lab candidate).
pub struct RayCounter {
    method: Intersector,
    pipeline: wgpu::ComputePipeline,
}

impl RayCounter {
    /// A counter for a product method or a lab candidate (`lab::candidates`).
    pub fn new(device: &wgpu::Device, method: impl Into<Intersector>) -> Result<RayCounter> {
        let method = method.into();
        method.data_method().check(device)?;
        let what = || format!("creating the {} count pipeline", method.name());
        let pipeline = scoped(device, wgpu::ErrorFilter::Validation, what, || {
            let params = std::mem::size_of::<CountParams>() as u64;
            Ok(compute_pipeline(
                device,
                "tuvcast count",
                &shaders::compose(method, shaders::CAST_COUNT),
                "cast_count",
                &pass_layout_entries(params, Output::HitsAndRays, false),
            ))
        })?;
        Ok(RayCounter { method, pipeline })
    }

    pub fn method(&self) -> Intersector {
        self.method
    }

    /// Casts `rays` against `scene` (uploaded for this method) and reads the results back.
    ///
    /// Plain-list scenes only: a BVH scene is refused with
    /// [`Error::InvalidArgument`](crate::Error::InvalidArgument). The pass counts every hit of every triangle, which is what the suites
    /// measure; a BVH scene holds its triangles reordered and split over bindings, so this
    /// kernel would read only the first binding (past its end where the triangles are split)
    /// and report reordered ids. Counting all hits gains nothing from a BVH, so refusing is
    /// the honest answer, not a missing feature.
    pub fn run(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        rays: &[Ray32],
        t_min: f32,
        t_max: f32,
    ) -> Result<Vec<CountOut>> {
        scene.check_serves(self.method.data_method(), "counter")?;
        if scene.is_bvh() {
            return Err(crate::Error::InvalidArgument(
                "the count pass tests every triangle of the plain list (a BVH scene's are reordered \
                 and split over bindings): upload the scene with Accel::None"
                    .into(),
            ));
        }
        use wgpu::BufferUsages as U;
        let n = rays.len().max(1) as u64;
        // The shader reads (origin, 0), (direction, 0): a RayDesc with zero t bounds.
        let ray_data: Vec<RayDesc> = rays
            .iter()
            .map(|r| RayDesc {
                origin: r.orig.to_array(),
                t_min: 0.0,
                dir: r.dir.to_array(),
                t_max: 0.0,
            })
            .collect();
        let buf = |label, size, usage| create(device, label, size, usage);
        let ray_buf = buf("tuvcast count rays", n * 32, U::STORAGE | U::COPY_DST);
        if !ray_data.is_empty() {
            queue.write_buffer(&ray_buf, 0, bytemuck::cast_slice(&ray_data));
        }
        let out_size = n * std::mem::size_of::<CountOut>() as u64;
        let out = buf("tuvcast count out", out_size, U::STORAGE | U::COPY_SRC);
        let readback = buf(
            "tuvcast count readback",
            out_size,
            U::MAP_READ | U::COPY_DST,
        );
        let slots: Vec<CountParams> = chunks(scene.triangle_count(), CHUNK)
            .iter()
            .enumerate()
            .map(|(i, c)| CountParams {
                ray_count: rays.len() as u32,
                tri_first: c.first,
                tri_count: c.count,
                first_chunk: u32::from(i == 0),
                t_min,
                t_max,
                _pad: [0; 2],
            })
            .collect();
        let params = ParamSlots::new("tuvcast count params").write(device, queue, &slots);
        let mut entries = vec![
            entry(0, slot_binding::<CountParams>(&params)),
            entry(OUTPUT, out.as_entire_binding()),
            entry(RAYS, ray_buf.as_entire_binding()),
        ];
        entries.extend(scene.bind_entries());
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast count"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let groups = (rays.len() as u32).div_ceil(RAY_WORKGROUP).max(1);
        let what = || "counting hits".to_string();
        scoped(device, wgpu::ErrorFilter::Validation, what, || {
            // One submission per chunk, each waited for, to bound each one's run time.
            for i in 0..slots.len() {
                let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("tuvcast count"),
                });
                {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("tuvcast count"),
                        timestamp_writes: None,
                    });
                    pass.set_pipeline(&self.pipeline);
                    pass.set_bind_group(0, &bg, &[offset(i as u32)]);
                    pass.dispatch_workgroups(groups, 1, 1);
                }
                if i + 1 == slots.len() {
                    enc.copy_buffer_to_buffer(&out, 0, &readback, 0, out_size);
                }
                queue.submit([enc.finish()]);
                wait(device)?;
            }
            Ok(())
        })?;
        read_pod(device, &readback, rays.len())
    }
}
