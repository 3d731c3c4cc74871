//! `tuvcast bench accel --ray-query`: the peer a wgpu user would pick instead of
//! tuvcast's BVH, wgpu's `EXPERIMENTAL_RAY_QUERY` (VK_KHR_ray_query), which traverses the
//! driver's own acceleration structure. Same scenes, camera and ray generation as the accel
//! bench; answers compared on the hit mask and t only (the driver's triangle test is not MT97).
//! Every GPU wait is bounded by a per-scene budget; a scene that runs past it is reported as
//! "did not finish", and since its work may still occupy the device, the ray-query part stops.

use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use tuvcast::{Camera, Frame, Geometry, GpuContext};

/// Median of 5 timed frames, as the brief for this peer asks.
const FRAMES: usize = 5;

/// The ray-query device, pipeline and layout; `None` when the adapter lacks the feature.
pub struct RayQueryBench {
    adapter: String,
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    budget: Duration,
    /// Set when a timeout left work in flight: no further scenes are run.
    stopped: Option<String>,
}

/// One scene's outcome.
#[derive(serde::Serialize, Clone, Debug)]
pub struct RqRow {
    pub scene: String,
    pub triangles: usize,
    /// `None` when the scene did not finish within the budget.
    pub build_ms: Option<f64>,
    pub median_ms: Option<f64>,
    pub mrays_per_s: Option<f64>,
    pub frames_done: usize,
    pub mask_agreement_pct: Option<f64>,
    pub common_hits: Option<usize>,
    /// Pixels only the ray query hits / only tuvcast hits.
    pub rq_only_hits: Option<usize>,
    pub tuvcast_only_hits: Option<usize>,
    pub t_rel_err_median: Option<f64>,
    pub t_rel_err_max: Option<f64>,
    /// Common hits whose t differs by more than 1e-3 relative (a different surface: a ray
    /// that slipped through one answer's mesh and hit a farther triangle).
    pub t_outliers: Option<usize>,
    /// "did not finish in N s (...)", or "skipped: ..." for scenes after a timeout.
    pub note: String,
}

fn vec4(v: glam::Vec3) -> [f32; 4] {
    [v.x, v.y, v.z, 0.0]
}

enum Wait {
    Done,
    TimedOut,
}

impl RayQueryBench {
    /// Creates the device; `Ok(None)` (after printing why) when ray queries are unavailable.
    // The one unsafe call of the CLI: opting in to wgpu's experimental ray queries.
    #[allow(unsafe_code)]
    pub fn new(budget_s: f64) -> Result<Option<RayQueryBench>> {
        let ray_query = wgpu::Features::EXPERIMENTAL_RAY_QUERY;
        let ctx = GpuContext::with_request(|adapter, request| {
            if adapter.features().contains(ray_query) {
                request.label = Some("tuvcast ray query bench");
                request.required_features |= ray_query;
                // The ray-tracing limits default to 0: take the adapter's own.
                request.required_limits = adapter.limits();
                // SAFETY: a benchmark of wgpu's experimental ray queries; we accept that
                // the experimental API may have bugs (wgpu's condition for enabling it).
                request.experimental_features = unsafe { wgpu::ExperimentalFeatures::enabled() };
            }
        })
        .context("ray query: device")?;
        let name = ctx.adapter_name();
        if !ctx.device.features().contains(ray_query) {
            println!("ray query: {name} lacks EXPERIMENTAL_RAY_QUERY; skipped");
            return Ok(None);
        }
        let GpuContext { device, queue, .. } = ctx;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ray_query.wgsl"),
            source: wgpu::ShaderSource::Wgsl(tuvcast::shaders::RAY_QUERY.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ray query"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::AccelerationStructure {
                        vertex_return: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: false },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ray query"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("cast_ray_query"),
            layout: Some(&pl),
            module: &module,
            entry_point: Some("cast_ray_query"),
            compilation_options: Default::default(),
            cache: None,
        });
        Ok(Some(RayQueryBench {
            adapter: name,
            device,
            queue,
            pipeline,
            layout,
            budget: Duration::from_secs_f64(budget_s),
            stopped: None,
        }))
    }

    pub fn adapter_name(&self) -> &str {
        &self.adapter
    }

    /// Waits for `idx` until `deadline`.
    fn wait(&self, idx: wgpu::SubmissionIndex, deadline: Instant) -> Result<Wait> {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.device.poll(wgpu::PollType::Wait {
            submission_index: Some(idx),
            timeout: Some(left),
        }) {
            Ok(_) => Ok(Wait::Done),
            Err(wgpu::PollError::Timeout) => Ok(Wait::TimedOut),
            Err(e) => bail!("ray query: poll: {e}"),
        }
    }

    /// Builds the BLAS/TLAS for `g`, renders `camera`'s primary rays [`FRAMES`] times and
    /// compares the last frame's t with tuvcast's `reference` frame of the same view.
    pub fn scene(
        &mut self,
        label: &str,
        g: &Geometry,
        camera: &Camera,
        reference: &Frame,
    ) -> Result<RqRow> {
        let mut row = RqRow {
            scene: label.into(),
            triangles: g.triangle_count(),
            build_ms: None,
            median_ms: None,
            mrays_per_s: None,
            frames_done: 0,
            mask_agreement_pct: None,
            common_hits: None,
            rq_only_hits: None,
            tuvcast_only_hits: None,
            t_rel_err_median: None,
            t_rel_err_max: None,
            t_outliers: None,
            note: String::new(),
        };
        if let Some(why) = &self.stopped {
            row.note = format!("skipped: {why}");
            return Ok(row);
        }
        let max_prims = self.device.limits().max_blas_primitive_count as usize;
        if g.triangle_count() > max_prims {
            row.note = format!(
                "skipped: {} triangles > max_blas_primitive_count {max_prims}",
                g.triangle_count()
            );
            return Ok(row);
        }
        let (w, h) = (camera.width(), camera.height());
        let pixels = w as u64 * h as u64;
        let budget_s = self.budget.as_secs_f64();
        let start = Instant::now();
        let deadline = start + self.budget;
        let dev = &self.device;
        use wgpu::util::DeviceExt;
        let pos: Vec<f32> = g.positions.iter().flat_map(|p| p.to_array()).collect();
        let idx: Vec<u32> = g.triangles.iter().flatten().copied().collect();
        let vbuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("rq positions"),
            contents: bytemuck::cast_slice(&pos),
            usage: wgpu::BufferUsages::BLAS_INPUT,
        });
        let ibuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("rq indices"),
            contents: bytemuck::cast_slice(&idx),
            usage: wgpu::BufferUsages::BLAS_INPUT,
        });
        let size = wgpu::BlasTriangleGeometrySizeDescriptor {
            vertex_format: wgpu::VertexFormat::Float32x3,
            vertex_count: g.positions.len() as u32,
            index_format: Some(wgpu::IndexFormat::Uint32),
            index_count: Some(idx.len() as u32),
            flags: wgpu::AccelerationStructureGeometryFlags::OPAQUE,
        };
        let blas = dev.create_blas(
            &wgpu::CreateBlasDescriptor {
                label: Some("rq blas"),
                flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
                update_mode: wgpu::AccelerationStructureUpdateMode::Build,
            },
            wgpu::BlasGeometrySizeDescriptors::Triangles {
                descriptors: vec![size.clone()],
            },
        );
        let mut tlas = dev.create_tlas(&wgpu::CreateTlasDescriptor {
            label: Some("rq tlas"),
            max_instances: 1,
            flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
            update_mode: wgpu::AccelerationStructureUpdateMode::Build,
        });
        let identity = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        tlas[0] = Some(wgpu::TlasInstance::new(&blas, identity, 0, 0xff));
        // Build: host upload finished above; time encoder → submit → idle.
        let t_build = Instant::now();
        let mut enc = dev.create_command_encoder(&Default::default());
        enc.build_acceleration_structures(
            std::iter::once(&wgpu::BlasBuildEntry {
                blas: &blas,
                geometry: wgpu::BlasGeometries::TriangleGeometries(vec![
                    wgpu::BlasTriangleGeometry {
                        size: &size,
                        vertex_buffer: &vbuf,
                        first_vertex: 0,
                        vertex_stride: 12,
                        index_buffer: Some(&ibuf),
                        first_index: Some(0),
                        transform_buffer: None,
                        transform_buffer_offset: None,
                    },
                ]),
            }),
            std::iter::once(&tlas),
        );
        let sub = self.queue.submit([enc.finish()]);
        if let Wait::TimedOut = self.wait(sub, deadline)? {
            return Ok(self.timed_out(row, budget_s, "during the BLAS/TLAS build"));
        }
        row.build_ms = Some(t_build.elapsed().as_secs_f64() * 1e3);

        let rg = camera.ray_gen();
        let mut params: Vec<f32> = Vec::with_capacity(28);
        for v in [rg.o0, rg.o_dx, rg.o_dy, rg.d0, rg.d_dx, rg.d_dy] {
            params.extend(vec4(v));
        }
        let mut bytes: Vec<u8> = bytemuck::cast_slice(&params).to_vec();
        bytes.extend(w.to_le_bytes());
        bytes.extend(h.to_le_bytes());
        // Same t range as tuvcast's default (0, inf); Vulkan wants a finite tmax here.
        bytes.extend(0.0f32.to_le_bytes());
        bytes.extend(f32::MAX.to_le_bytes());
        let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("rq params"),
            contents: &bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let out_size = pixels * 4;
        let obuf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rq t"),
            size: out_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let rbuf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rq readback"),
            size: out_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("rq"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: tlas.as_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: ubuf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: obuf.as_entire_binding(),
                },
            ],
        });
        let mut times = Vec::new();
        for _ in 0..FRAMES {
            let t0 = Instant::now();
            let mut enc = dev.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bg, &[]);
                pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
            }
            enc.copy_buffer_to_buffer(&obuf, 0, &rbuf, 0, out_size);
            let sub = self.queue.submit([enc.finish()]);
            if let Wait::TimedOut = self.wait(sub, deadline)? {
                row.frames_done = times.len();
                let what = format!("{} of {FRAMES} frames done", times.len());
                // Keep everything alive while the device may still use it.
                std::mem::forget((vbuf, ibuf, blas, tlas, ubuf, obuf, rbuf, bg));
                return Ok(self.timed_out(row, budget_s, &what));
            }
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        row.frames_done = times.len();
        times.sort_by(f64::total_cmp);
        let med = times[times.len() / 2];
        row.median_ms = Some(med);
        row.mrays_per_s = Some(pixels as f64 / (med * 1e-3) / 1e6);

        // Read back the last frame (not timed).
        let slice = rbuf.slice(..);
        slice.map_async(wgpu::MapMode::Read, |r| {
            if let Err(e) = r {
                log::error!("ray query readback: {e}");
            }
        });
        dev.poll(wgpu::PollType::wait_indefinitely())
            .context("ray query: readback")?;
        let t: Vec<f32> = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| anyhow::anyhow!("ray query: readback: {e:?}"))?;
            bytemuck::cast_slice(&view).to_vec()
        };
        rbuf.unmap();
        compare(&mut row, &t, reference);
        Ok(row)
    }

    fn timed_out(&mut self, mut row: RqRow, budget_s: f64, what: &str) -> RqRow {
        row.note = format!("did not finish in {budget_s:.0} s ({what})");
        self.stopped = Some(format!(
            "an earlier scene ({}) timed out and may still occupy the device",
            row.scene
        ));
        row
    }

    /// True when a timeout left work in flight (the device must not be dropped: dropping
    /// waits for it).
    pub fn is_stopped(&self) -> bool {
        self.stopped.is_some()
    }
}

/// Hit mask agreement and t relative error over pixels both call a hit.
fn compare(row: &mut RqRow, t: &[f32], reference: &Frame) {
    let n = t.len().min(reference.t.len());
    let (mut agree, mut rq_only, mut tv_only) = (0usize, 0usize, 0usize);
    let mut rel = Vec::new();
    for ((&tq, &rt), &id) in t.iter().zip(&reference.t).zip(&reference.ids).take(n) {
        let a = tq.is_finite();
        let b = id != tuvcast::MISS_ID;
        match (a, b) {
            (true, false) => rq_only += 1,
            (false, true) => tv_only += 1,
            _ => agree += 1,
        }
        if a && b {
            let r = rt as f64;
            rel.push(((tq as f64 - r) / r.abs().max(f64::MIN_POSITIVE)).abs());
        }
    }
    row.mask_agreement_pct = Some(100.0 * agree as f64 / n.max(1) as f64);
    row.common_hits = Some(rel.len());
    row.rq_only_hits = Some(rq_only);
    row.tuvcast_only_hits = Some(tv_only);
    row.t_outliers = Some(rel.iter().filter(|&&e| e > 1e-3).count());
    if !rel.is_empty() {
        rel.sort_by(f64::total_cmp);
        row.t_rel_err_median = Some(rel[rel.len() / 2]);
        row.t_rel_err_max = rel.last().copied();
    }
}

/// Prints one row.
pub fn print_row(r: &RqRow) {
    let opt = |v: Option<f64>, p: usize| v.map_or("-".into(), |v| format!("{v:.p$}"));
    let e = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2e}"));
    println!(
        "ray-query {:<16} {:>9} tris build {:>9} ms {:>9} ms/frame {:>7} Mrays/s mask {:>8}% ({} common hits, {}/{} only ray query/tuvcast) t rel err median {} max {} (>1e-3: {}) {}",
        r.scene,
        r.triangles,
        opt(r.build_ms, 1),
        opt(r.median_ms, 1),
        opt(r.mrays_per_s, 3),
        opt(r.mask_agreement_pct, 4),
        r.common_hits.map_or("-".into(), |c| c.to_string()),
        r.rq_only_hits.map_or("-".into(), |c| c.to_string()),
        r.tuvcast_only_hits.map_or("-".into(), |c| c.to_string()),
        e(r.t_rel_err_median),
        e(r.t_rel_err_max),
        r.t_outliers.map_or("-".into(), |c| c.to_string()),
        r.note
    );
}
