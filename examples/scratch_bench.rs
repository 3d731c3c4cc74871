use glam::DVec3;
use tuvcast::*;
fn main() {
    for n in [1000usize, 10000] {
        let g = procedural::uv_sphere_about(n);
        let c2w = look_at(DVec3::new(0.0, 0.3, 2.6), DVec3::ZERO, DVec3::Y).unwrap();
        let camera = Camera::perspective_vfov(1024, 768, 50.0, c2w).unwrap();
        let mut r = Renderer::new(Default::default()).unwrap();
        let s = r.upload(&g).unwrap();
        r.render(&s, &camera, &RenderOptions::default()).unwrap();
        let mut v = vec![];
        for _ in 0..3 { r.render(&s, &camera, &RenderOptions::default()).unwrap(); v.push(r.last_stats().gpu_wall_ms); }
        v.sort_by(f64::total_cmp);
        let t = v[1];
        println!("{} tris: {:.1} ms, {:.3} G tests/s, {:.2} Mrays/s ({})", g.triangle_count(), t, r.last_stats().tests as f64 / t / 1e6, 1024.0*768.0/t/1e3, r.adapter_name());
    }
}
