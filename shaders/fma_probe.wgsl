// Does this device fuse multiply-adds? Input x = (a, a, fl(a*a), 0) with a = 1 + 2^-12, so
// a*a = 1 + 2^-11 + 2^-24 exactly, and fl(a*a) drops the 2^-24. Output:
// [0] fma(a, a, -p): 2^-24 where fma rounds once, 0 where it is a multiply then an add;
// [1] a * a - p written plainly: 2^-24 where the compiler contracts it into an fma;
// [2] dot((a, 0, 0), (a, 0, 0)) - p ... as [1], for the dot builtin (via a vec3 with a
//     second term that forces a real reduction: (a, 1, 0)·(a, -1, 0) + 1 - p).
// See src/lab/accuracy/fma_probe.rs `probe_fma`.

@group(0) @binding(0) var<storage, read> x: vec4<f32>;
@group(0) @binding(1) var<storage, read_write> out: vec4<f32>;

@compute @workgroup_size(1, 1, 1)
fn fma_probe() {
    let a = x.x;
    let b = x.y;
    let p = x.z;
    let one = 1.0 + x.w;
    out.x = fma(a, b, -p);
    out.y = a * b - p;
    // (a, -p, 0)·(b, 1, 0) = a*b - p.
    out.z = dot(vec3<f32>(a, -p, x.w), vec3<f32>(b, one, x.w));
    out.w = 0.0;
}
