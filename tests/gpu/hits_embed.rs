//! The embeddable form of the all-hits queries (`HitQuery` over the caller's buffers,
//! recorded into the caller's encoder) against the one-call `HitCaster`, on the flat BVH and
//! the chunked list (pinned), with the watertight method: the same counts and the same sorted
//! list, bit for bit (the same passes). And its refusals: an output of the wrong kind, and
//! buffers too small.

use tuvcast::gpu::kit::read_pod;
use tuvcast::gpu::rays::hits::{exclusive_scan, HitsKind, ListHit, QueryOutput};
use tuvcast::lab::instanced::{sphere_field, Arrangement, FieldSpec};
use tuvcast::procedural::SplitMix64;
use tuvcast::{
    Accel, GpuScene, HitCaster, HitQuery, Method, RayCasterOptions, RayDesc, UploadOptions,
};

use crate::common::gpu::renderer;

fn buffer(device: &wgpu::Device, bytes: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: bytes.max(16),
        usage,
        mapped_at_creation: false,
    })
}

#[test]
fn hit_query_over_caller_buffers_equals_hit_caster_watertight_bvh_and_list() {
    use wgpu::BufferUsages as U;
    let spec = FieldSpec::new(4, 320).with_arrangement(Arrangement::Random);
    let scene = sphere_field(&spec).scene().unwrap();
    let mut rng = SplitMix64(5);
    let mut f = || rng.next_f32() * 8.0 - 4.0;
    let rays: Vec<RayDesc> = (0..2000)
        .map(|_| RayDesc::new([f(), f(), f()], [f(), f(), f()]))
        .collect();
    let m = Method::Watertight;
    let opts = RayCasterOptions::default().with_method(m);
    for accel in [Accel::Bvh, Accel::None] {
        let r = renderer(m, accel);
        let (d, q) = (r.device(), r.queue());
        let up = UploadOptions::with_accel(accel);
        let gpu = GpuScene::upload_scene(d, q, &scene, &up, m).unwrap();
        let want = HitCaster::new(opts)
            .unwrap()
            .list(d, q, &gpu, &rays)
            .unwrap();
        let n = rays.len() as u32;
        let rb = buffer(d, n as u64 * 32, U::STORAGE | U::COPY_DST);
        q.write_buffer(&rb, 0, bytemuck::cast_slice(&rays));
        // Count into the caller's buffer, read it back, scan, fill into the caller's list.
        let cb = buffer(d, n as u64 * 4, U::STORAGE | U::COPY_SRC);
        let back = buffer(d, n as u64 * 4, U::MAP_READ | U::COPY_DST);
        let mut count = HitQuery::new(d, opts, HitsKind::Count).unwrap();
        count
            .prepare(d, q, &gpu, &rb, n, QueryOutput::PerRay(&cb))
            .unwrap();
        let mut enc = d.create_command_encoder(&Default::default());
        count.encode(&mut enc).unwrap();
        enc.copy_buffer_to_buffer(&cb, 0, &back, 0, n as u64 * 4);
        q.submit([enc.finish()]);
        let counts: Vec<u32> = read_pod(d, &back, n as usize).unwrap();
        let offsets = exclusive_scan(&counts).unwrap();
        assert_eq!(offsets, want.offsets, "{accel:?}");
        let total = *offsets.last().unwrap();
        let longest = counts.iter().copied().max().unwrap();
        assert!(
            total > 100 && longest > 2,
            "{accel:?}: {total} hits, {longest} at most"
        );
        let ob = buffer(d, offsets.len() as u64 * 4, U::STORAGE | U::COPY_DST);
        q.write_buffer(&ob, 0, bytemuck::cast_slice(&offsets));
        let bytes = total as u64 * 20;
        let lb = buffer(d, bytes, U::STORAGE | U::COPY_SRC);
        let lback = buffer(d, bytes, U::MAP_READ | U::COPY_DST);
        let mut fill = HitQuery::new(d, opts, HitsKind::Fill).unwrap();
        // The wrong kind of output is refused.
        assert!(fill
            .prepare(d, q, &gpu, &rb, n, QueryOutput::PerRay(&cb))
            .is_err());
        // A list buffer smaller than `total` is refused.
        let tiny = buffer(d, 16, U::STORAGE);
        let small = QueryOutput::List {
            offsets: &ob,
            list: &tiny,
            total,
            longest,
        };
        assert!(fill.prepare(d, q, &gpu, &rb, n, small).is_err());
        let out = QueryOutput::List {
            offsets: &ob,
            list: &lb,
            total,
            longest,
        };
        fill.prepare(d, q, &gpu, &rb, n, out).unwrap();
        let mut enc = d.create_command_encoder(&Default::default());
        fill.encode(&mut enc).unwrap();
        enc.copy_buffer_to_buffer(&lb, 0, &lback, 0, bytes);
        q.submit([enc.finish()]);
        let list: Vec<ListHit> = read_pod(d, &lback, total as usize).unwrap();
        let t: Vec<f32> = list.iter().map(|h| h.t).collect();
        let ids: Vec<u32> = list.iter().map(|h| h.id).collect();
        assert_eq!(t, want.t, "{accel:?}");
        assert_eq!(ids, want.ids, "{accel:?}");
        // No rays: nothing recorded, no error.
        count
            .prepare(d, q, &gpu, &rb, 0, QueryOutput::PerRay(&cb))
            .unwrap();
        assert_eq!(count.dispatch_count(), 0);
    }
}
