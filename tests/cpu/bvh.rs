//! BVH build invariants, and bit-for-bit agreement of BVH traversal with the brute-force loop.

use glam::{DVec3, Vec3};
use tuvcast::accel::{
    brute_force, BuildConfig, Bvh, BvhNode, CheckedBvh, Hit, TraversalStats, WideBvh, MAX_STACK,
};
use tuvcast::{look_at, Camera, Geometry, Projection};

// ---------------------------------------------------------------------------------------------
// A test-local Möller–Trumbore in f32, double-sided.
//
// It rejects a determinant only where it is below its own rounding error (about
// 3·ε·|e1|·|e2|·|d|; the threshold is 1e-6 ≈ 8·ε relative). Such a det says nothing about the
// ray: on a zero-area triangle (say B == C after rounding) it comes out as noise like −3e-11,
// and the test then "hits" with u = v = t = −0, at the ray origin, far from the triangle. No
// BVH can agree with a brute-force loop that accepts such hits, since they lie in no box. An
// absolute epsilon (|det| < 1e-8) does not exclude them at larger coordinates. Anything above
// the noise floor is kept, so the near-grazing hits, the hardest case for the box test, are
// still exercised.

const DET_REL: f32 = 1e-6;

fn mt(tri: &[Vec3; 3], o: Vec3, d: Vec3) -> Option<(f32, f32, f32)> {
    let [a, b, c] = *tri;
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    // Written so that a NaN det is rejected too.
    if det
        .abs()
        .partial_cmp(&(DET_REL * e1.length() * e2.length() * d.length()))
        != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    Some((t, u, v))
}

// ---------------------------------------------------------------------------------------------
// A tiny fixed-seed PRNG (splitmix64), so runs are reproducible without a dependency.

struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    fn vec3(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        Vec3::new(
            self.range(lo.x, hi.x),
            self.range(lo.y, hi.y),
            self.range(lo.z, hi.z),
        )
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(Vec3::splat(-1.0), Vec3::splat(1.0));
            let l = v.length();
            if l > 1e-3 && l <= 1.0 {
                return v / l;
            }
        }
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

// ---------------------------------------------------------------------------------------------
// Procedural meshes.

fn uv_sphere(rings: u32, segments: u32, radius: f32, center: Vec3) -> Geometry {
    let mut pos = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let dir = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            pos.push(center + dir * radius);
        }
    }
    let mut tris = Vec::new();
    let idx = |r: u32, s: u32| r * segments + s % segments;
    for r in 0..rings {
        for s in 0..segments {
            // The pole rows hold zero-area triangles (all pole vertices coincide): kept on
            // purpose, they are degenerate input the build must take.
            tris.push([idx(r, s), idx(r + 1, s), idx(r + 1, s + 1)]);
            tris.push([idx(r, s), idx(r + 1, s + 1), idx(r, s + 1)]);
        }
    }
    Geometry::new(pos, tris)
}

fn soup(n: usize, seed: u64, extent: f32, size: f32) -> Geometry {
    let mut rng = Rng(seed);
    let mut pos = Vec::with_capacity(3 * n);
    let mut tris = Vec::with_capacity(n);
    for i in 0..n {
        let c = rng.vec3(Vec3::splat(-extent), Vec3::splat(extent));
        for _ in 0..3 {
            pos.push(c + rng.vec3(Vec3::splat(-size), Vec3::splat(size)));
        }
        let k = 3 * i as u32;
        tris.push([k, k + 1, k + 2]);
    }
    Geometry::new(pos, tris)
}

/// An axis-aligned grid of unit squares in the plane z = 0, two triangles each.
fn grid(nx: u32, ny: u32) -> Geometry {
    let mut pos = Vec::new();
    for y in 0..=ny {
        for x in 0..=nx {
            pos.push(Vec3::new(x as f32, y as f32, 0.0));
        }
    }
    let idx = |x: u32, y: u32| y * (nx + 1) + x;
    let mut tris = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            tris.push([idx(x, y), idx(x + 1, y), idx(x + 1, y + 1)]);
            tris.push([idx(x, y), idx(x + 1, y + 1), idx(x, y + 1)]);
        }
    }
    Geometry::new(pos, tris)
}

/// Two parallel grids and a cube of axis-aligned faces: flat boxes and edges in box faces.
fn boxes_and_planes() -> Geometry {
    let mut g = grid(6, 6);
    let lift = grid(3, 3);
    let base = g.positions.len() as u32;
    g.positions
        .extend(lift.positions.iter().map(|p| *p + Vec3::new(1.0, 1.0, 2.0)));
    g.triangles
        .extend(lift.triangles.iter().map(|t| t.map(|i| i + base)));
    let base = g.positions.len() as u32;
    for z in [0.5f32, 1.5] {
        for y in [2.0f32, 3.0] {
            for x in [2.0f32, 3.0] {
                g.positions.push(Vec3::new(x, y, z));
            }
        }
    }
    // Cube corners: index = base + 4·zi + 2·yi + xi.
    let c = |xi: u32, yi: u32, zi: u32| base + 4 * zi + 2 * yi + xi;
    let faces = [
        [c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)],
        [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
        [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
        [c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)],
        [c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)],
        [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
    ];
    for [a, b, cc, d] in faces {
        g.triangles.push([a, b, cc]);
        g.triangles.push([a, cc, d]);
    }
    g.mirrored = vec![false; g.triangles.len()];
    g
}

/// Zero-area triangles (a repeated vertex, collinear vertices) mixed with a few real ones.
fn degenerate() -> Geometry {
    let mut rng = Rng(7);
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for i in 0..300u32 {
        let a = rng.vec3(Vec3::splat(-2.0), Vec3::splat(2.0));
        let b = a + rng.vec3(Vec3::splat(-0.3), Vec3::splat(0.3));
        let k = pos.len() as u32;
        match i % 3 {
            0 => pos.extend([a, a, a]),
            1 => pos.extend([a, b, (a + b) * 0.5]),
            _ => pos.extend([a, b, a + rng.vec3(Vec3::splat(-0.3), Vec3::splat(0.3))]),
        }
        tris.push([k, k + 1, k + 2]);
    }
    Geometry::new(pos, tris)
}

/// The same triangle many times: every centroid coincides, and every hit is a tie.
fn coincident(n: usize) -> Geometry {
    let pos = vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    Geometry::new(pos, vec![[0, 1, 2]; n])
}

/// Tiny triangles at x = 3^i: with two bins the centroid midpoint peels off one triangle per
/// level, so an unchecked build would be as deep as the triangle count.
fn exponential_chain(n: usize) -> Geometry {
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for i in 0..n {
        let x = 3f32.powi(i as i32);
        let k = pos.len() as u32;
        pos.extend([
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x, 0.01, 0.0),
            Vec3::new(x, 0.0, 0.01),
        ]);
        tris.push([k, k + 1, k + 2]);
    }
    Geometry::new(pos, tris)
}

// ---------------------------------------------------------------------------------------------
// Invariants.

fn tri_box(g: &Geometry, id: u32) -> (Vec3, Vec3) {
    let [a, b, c] = g.triangle(id as usize);
    (a.min(b).min(c), a.max(b).max(c))
}

/// Checks the structure and returns (leaves, depth) as found by walking the tree.
fn check_invariants(g: &Geometry, bvh: &Bvh, cfg: &BuildConfig) {
    let nodes = bvh.nodes();
    let n = g.triangle_count();
    assert!(!nodes.is_empty());
    assert_eq!(bvh.triangles().len(), n);
    assert_eq!(bvh.original_ids().len(), n);
    // The id map is a permutation, and the reordered triples are the originals.
    let mut seen = vec![false; n];
    for (k, &id) in bvh.original_ids().iter().enumerate() {
        assert!(!seen[id as usize], "id {id} twice");
        seen[id as usize] = true;
        assert_eq!(bvh.triangles()[k], g.triangles[id as usize]);
    }
    if n == 0 {
        assert_eq!(nodes.len(), 1);
        assert!(nodes[0].is_leaf());
        assert_eq!(nodes[0].count, 0);
        return;
    }
    // Walk: each reordered slot covered by exactly one leaf; boxes nested and exact.
    let mut covered = vec![0u32; n];
    let mut max_depth = 0u32;
    let mut visited = 0usize;
    let mut stack = vec![(0usize, 0u32, None::<usize>)];
    while let Some((i, depth, parent)) = stack.pop() {
        visited += 1;
        let node = &nodes[i];
        max_depth = max_depth.max(depth);
        if let Some(p) = parent {
            let pn = &nodes[p];
            assert!(
                node.min().cmpge(pn.min()).all() && node.max().cmple(pn.max()).all(),
                "child {i} not inside parent {p}"
            );
        }
        if node.is_leaf() {
            assert!(node.count >= 1, "empty leaf in a non-empty BVH");
            assert!(
                node.count as usize <= cfg.max_leaf,
                "leaf of {}",
                node.count
            );
            let (first, count) = (node.index as usize, node.count as usize);
            let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for (c, &id) in covered[first..first + count]
                .iter_mut()
                .zip(&bvh.original_ids()[first..first + count])
            {
                *c += 1;
                let (a, b) = tri_box(g, id);
                lo = lo.min(a);
                hi = hi.max(b);
            }
            // Exact: the box is the f32 min/max of its vertices, nothing rounded.
            assert_eq!((lo, hi), (node.min(), node.max()), "leaf {i} box not exact");
        } else {
            let second = node.index as usize;
            assert!(
                second > i + 1 && second < nodes.len(),
                "bad child index at {i}"
            );
            // Depth-first order: the first child's subtree ends right before the second.
            stack.push((second, depth + 1, Some(i)));
            stack.push((i + 1, depth + 1, Some(i)));
            let (a, b) = (&nodes[i + 1], &nodes[second]);
            assert_eq!(
                (a.min().min(b.min()), a.max().max(b.max())),
                (node.min(), node.max()),
                "inner {i} box is not the union of its children"
            );
        }
    }
    assert_eq!(visited, nodes.len(), "unreachable or shared nodes");
    assert!(
        covered.iter().all(|&c| c == 1),
        "triangle not in exactly one leaf"
    );
    assert_eq!(max_depth, bvh.depth());
    assert!(bvh.depth() as usize <= MAX_STACK);
    let st = bvh.stats();
    assert_eq!(st.node_count, nodes.len());
    assert_eq!(st.leaf_count, nodes.iter().filter(|n| n.is_leaf()).count());
    assert_eq!(
        bvh.gpu_bytes(),
        32 * nodes.len() + 12 * n + 4 * n,
        "bytes accounting"
    );
}

// ---------------------------------------------------------------------------------------------
// Agreement.

fn same(a: Option<Hit>, b: Option<Hit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            a.t.to_bits() == b.t.to_bits()
                && a.u.to_bits() == b.u.to_bits()
                && a.v.to_bits() == b.v.to_bits()
                && a.id == b.id
        }
        _ => false,
    }
}

struct Agreement {
    rays: usize,
    hits: usize,
    ties: usize,
    stats: TraversalStats,
}

/// Casts every ray by brute force, through the BVH and through its 4-wide collapse
/// (`WideBvh`, the CPU form of the wide kernel's walk) and asserts identical answers. A tie is
/// counted where another triangle than the winner reports exactly the same `t`.
fn agree(g: &Geometry, bvh: &Bvh, rays: &[(Vec3, Vec3)], t_min: f32, t_max: f32) -> Agreement {
    let mut out = Agreement {
        rays: 0,
        hits: 0,
        ties: 0,
        stats: TraversalStats::default(),
    };
    let checked = CheckedBvh::new(bvh, g).unwrap();
    let wide = WideBvh::new(&checked).expect("every test scene collapses");
    wide.check(&checked).unwrap();
    let mut wide_stats = TraversalStats::default();
    for &(o, d) in rays {
        let want = brute_force(g, o, d, t_min, t_max, mt);
        let got = bvh.intersect_counted(&g.positions, o, d, t_min, t_max, mt, &mut out.stats);
        assert!(
            same(want, got),
            "ray o={o:?} d={d:?} [{t_min}, {t_max}]: brute force {want:?}, BVH {got:?}"
        );
        let w = wide.intersect_counted(
            bvh,
            &g.positions,
            (o, d),
            (t_min, t_max),
            mt,
            &mut wide_stats,
        );
        assert!(
            same(want, w),
            "ray o={o:?} d={d:?} [{t_min}, {t_max}]: brute force {want:?}, wide {w:?}"
        );
        out.rays += 1;
        if let Some(h) = want {
            out.hits += 1;
            let tied = (0..g.triangle_count()).any(|id| {
                id as u32 != h.id && mt(&g.triangle(id), o, d).is_some_and(|(t, _, _)| t == h.t)
            });
            out.ties += tied as usize;
        }
    }
    out
}

fn bounds_f32(g: &Geometry) -> (Vec3, Vec3) {
    let b = g.bounds();
    (b.min.as_vec3(), b.max.as_vec3())
}

/// Rays from outside the bounds towards random points inside them.
fn random_rays(g: &Geometry, n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng(seed);
    let (lo, hi) = bounds_f32(g);
    let c = (lo + hi) * 0.5;
    let r = ((hi - lo).length() * 0.5).max(1.0);
    (0..n)
        .map(|_| {
            let o = c + rng.unit() * r * rng.range(1.2, 3.0);
            let target = rng.vec3(lo, hi);
            (o, (target - o).normalize())
        })
        .collect()
}

/// Rays aimed exactly at vertices and edge midpoints: shared edges, shared vertices, ties.
fn edge_rays(g: &Geometry, n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng(seed);
    let (lo, hi) = bounds_f32(g);
    let c = (lo + hi) * 0.5;
    let r = ((hi - lo).length() * 0.5).max(1.0);
    (0..n)
        .map(|i| {
            let tri = g.triangle(rng.below(g.triangle_count()));
            let target = match i % 3 {
                0 => tri[rng.below(3)],
                1 => (tri[0] + tri[1]) * 0.5,
                _ => (tri[1] + tri[2]) * 0.5,
            };
            let o = c + rng.unit() * r * 2.0;
            (o, (target - o).normalize())
        })
        .collect()
}

/// Primary rays of a framing camera, both from the f64 camera and from the f32 affine
/// generator the shader evaluates.
fn camera_rays(g: &Geometry, w: u32, h: u32) -> Vec<(Vec3, Vec3)> {
    let cam = Camera::framing(&g.bounds(), w, h).unwrap();
    let rg = cam.ray_gen();
    let mut rays = Vec::new();
    for row in 0..h {
        for col in 0..w {
            let r = cam.pixel_ray(col, row);
            rays.push((r.origin.as_vec3(), r.dir.as_vec3()));
            let (x, y) = (col as f32, row as f32);
            let o = rg.o0 + rg.o_dx * x + rg.o_dy * y;
            let d = (rg.d0 + rg.d_dx * x + rg.d_dy * y).normalize();
            rays.push((o, d));
        }
    }
    rays
}

/// An orthographic camera looking straight down −Z: directions with exact zero components,
/// origins exactly above grid lines.
fn axis_rays(g: &Geometry, w: u32, h: u32) -> Vec<(Vec3, Vec3)> {
    let (lo, hi) = bounds_f32(g);
    let c = ((lo + hi) * 0.5).as_dvec3();
    let size = (hi - lo).max_element() as f64 + 2.0;
    let c2w = look_at(c + DVec3::new(0.0, 0.0, 10.0), c, DVec3::Y).unwrap();
    let cam = Camera::new(
        w,
        h,
        Projection::Orthographic {
            width: size,
            height: size,
        },
        c2w,
    )
    .unwrap();
    let mut rays = Vec::new();
    for row in 0..h {
        for col in 0..w {
            let r = cam.pixel_ray(col, row);
            rays.push((r.origin.as_vec3(), r.dir.as_vec3()));
        }
    }
    // Straight down onto every lattice point and half-lattice point of the bounds.
    let mut y = lo.y.floor() - 0.5;
    while y <= hi.y + 0.5 {
        let mut x = lo.x.floor() - 0.5;
        while x <= hi.x + 0.5 {
            rays.push((Vec3::new(x, y, hi.z + 5.0), Vec3::new(0.0, 0.0, -1.0)));
            rays.push((Vec3::new(x, y, lo.z - 5.0), Vec3::new(0.0, -0.0, 1.0)));
            x += 0.5;
        }
        y += 0.5;
    }
    rays
}

fn all_rays(g: &Geometry, n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut rays = random_rays(g, n, seed);
    if g.triangle_count() > 0 {
        rays.extend(edge_rays(g, n, seed ^ 0x55));
    }
    rays.extend(camera_rays(g, 24, 16));
    rays
}

fn build_checked(g: &Geometry, cfg: &BuildConfig) -> Bvh {
    let bvh = Bvh::build(g, cfg).unwrap();
    check_invariants(g, &bvh, cfg);
    bvh
}

// ---------------------------------------------------------------------------------------------

#[test]
fn node_layout_is_32_bytes() {
    assert_eq!(std::mem::size_of::<BvhNode>(), 32);
    assert_eq!(std::mem::offset_of!(BvhNode, aabb_min), 0);
    assert_eq!(std::mem::offset_of!(BvhNode, index), 12);
    assert_eq!(std::mem::offset_of!(BvhNode, aabb_max), 16);
    assert_eq!(std::mem::offset_of!(BvhNode, count), 28);
    let n = BvhNode::inner(Vec3::ONE, Vec3::splat(2.0), 7);
    let words: &[u32] = bytemuck::cast_slice(std::slice::from_ref(&n));
    assert_eq!(words[3], 7);
    assert_eq!(words[7], BvhNode::INNER);
    assert_eq!(f32::from_bits(words[4]), 2.0);
}

#[test]
fn empty_one_and_two_triangles() {
    let cfg = BuildConfig::default();
    let empty = Geometry::new(vec![], vec![]);
    let bvh = build_checked(&empty, &cfg);
    assert!(bvh.is_empty());
    assert_eq!(bvh.depth(), 0);
    assert_eq!(bvh.bytes_per_triangle(), 0.0);
    assert_eq!(bvh.gpu_bytes(), 32);
    for (o, d) in [
        (Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0)),
        (Vec3::ZERO, Vec3::X),
    ] {
        assert_eq!(
            bvh.intersect(&empty.positions, o, d, 0.0, f32::INFINITY, mt),
            None
        );
    }

    let one = Geometry::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let bvh = build_checked(&one, &cfg);
    assert_eq!(bvh.nodes().len(), 1);
    let hit = bvh
        .intersect(
            &one.positions,
            Vec3::new(0.25, 0.25, 1.0),
            Vec3::NEG_Z,
            0.0,
            10.0,
            mt,
        )
        .unwrap();
    assert_eq!((hit.t, hit.id), (1.0, 0));
    agree(&one, &bvh, &all_rays(&one, 200, 1), 0.0, f32::INFINITY);

    let mut two = one.clone();
    two.positions.push(Vec3::new(1.0, 1.0, 0.0));
    two.triangles.push([1, 3, 2]);
    two.mirrored.push(false);
    for max_leaf in [1, 4] {
        let cfg = cfg.with_max_leaf(max_leaf);
        let bvh = build_checked(&two, &cfg);
        let a = agree(&two, &bvh, &all_rays(&two, 300, 2), 0.0, f32::INFINITY);
        assert!(a.hits > 0);
    }
}

#[test]
fn sphere_agrees_with_brute_force() {
    let g = uv_sphere(48, 96, 1.5, Vec3::new(0.3, -0.2, 0.1));
    for cfg in [
        BuildConfig::default(),
        BuildConfig::default().with_bins(8).with_max_leaf(1),
        BuildConfig::default().with_bins(32).with_max_leaf(8),
    ] {
        let bvh = build_checked(&g, &cfg);
        let a = agree(&g, &bvh, &all_rays(&g, 600, 11), 0.0, f32::INFINITY);
        assert!(a.hits > 600, "{} hits", a.hits);
        // Sanity on the work: far below brute force.
        let per_ray = a.stats.triangles_tested as f64 / a.rays as f64;
        assert!(
            per_ray < 0.05 * g.triangle_count() as f64,
            "{per_ray} tests/ray"
        );
    }
}

#[test]
fn soup_agrees_with_brute_force_in_ranges() {
    let g = soup(4000, 0xC0FFEE, 5.0, 0.6);
    let cfg = BuildConfig::default();
    let bvh = build_checked(&g, &cfg);
    let rays = all_rays(&g, 800, 3);
    agree(&g, &bvh, &rays, 0.0, f32::INFINITY);
    // Finite ranges: hits beyond t_max and before t_min must be dropped identically.
    agree(&g, &bvh, &rays, 0.0, 9.0);
    agree(&g, &bvh, &rays, 8.0, 14.0);
    // Origins inside the soup.
    let mut rng = Rng(99);
    let inside: Vec<_> = (0..800)
        .map(|_| (rng.vec3(Vec3::splat(-4.0), Vec3::splat(4.0)), rng.unit()))
        .collect();
    agree(&g, &bvh, &inside, 0.0, f32::INFINITY);
    agree(&g, &bvh, &inside, -3.0, 2.0);
}

#[test]
fn grid_and_axis_aligned_faces_agree_with_ties() {
    for g in [grid(16, 12), boxes_and_planes()] {
        for max_leaf in [1, 4] {
            let cfg = BuildConfig::default().with_max_leaf(max_leaf);
            let bvh = build_checked(&g, &cfg);
            let mut rays = all_rays(&g, 500, 5);
            rays.extend(axis_rays(&g, 40, 40));
            let a = agree(&g, &bvh, &rays, 0.0, f32::INFINITY);
            assert!(a.ties > 50, "only {} ties of {} hits", a.ties, a.hits);
        }
    }
}

#[test]
fn degenerate_triangles() {
    let g = degenerate();
    let bvh = build_checked(&g, &BuildConfig::default());
    agree(&g, &bvh, &all_rays(&g, 600, 17), 0.0, f32::INFINITY);
}

#[test]
fn coincident_centroids_split_by_index() {
    let g = coincident(37);
    let cfg = BuildConfig::default();
    let bvh = build_checked(&g, &cfg);
    assert!(bvh.stats().index_median_splits > 0);
    // Every hit is a 37-way tie; the lowest id must win, as in the brute-force loop.
    let hit = bvh
        .intersect(
            &g.positions,
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::NEG_Z,
            0.0,
            10.0,
            mt,
        )
        .unwrap();
    assert_eq!((hit.t, hit.id), (3.0, 0));
    let a = agree(&g, &bvh, &all_rays(&g, 300, 23), 0.0, f32::INFINITY);
    assert_eq!(a.ties, a.hits);
}

#[test]
fn depth_is_bounded_on_pathological_input() {
    let g = exponential_chain(70);
    let mut rays = all_rays(&g, 300, 29);
    // Along the chain, through every triangle, both ways.
    rays.push((Vec3::new(-1.0, 0.002, 0.002), Vec3::X));
    rays.push((Vec3::new(1e36, 0.002, 0.002), Vec3::NEG_X));
    let peel = BuildConfig::default().with_bins(2).with_max_leaf(1);
    for cfg in [peel, BuildConfig::default()] {
        let bvh = build_checked(&g, &cfg);
        assert!(bvh.depth() as usize <= MAX_STACK);
        agree(&g, &bvh, &rays, 0.0, f32::INFINITY);
    }
    let bvh = Bvh::build(&g, &peel).unwrap();
    assert!(bvh.stats().depth_fallbacks > 0, "{:?}", bvh.stats());
    assert_eq!(bvh.depth() as usize, MAX_STACK);
}

#[test]
fn parallel_and_sequential_builds_are_identical() {
    let g = soup(40_000, 42, 50.0, 0.5);
    let par = Bvh::build(&g, &BuildConfig::default()).unwrap();
    let seq = Bvh::build(&g, &BuildConfig::default().with_parallel(false)).unwrap();
    assert_eq!(par.nodes(), seq.nodes());
    assert_eq!(par.original_ids(), seq.original_ids());
    check_invariants(&g, &par, &BuildConfig::default());
    let a = agree(&g, &par, &random_rays(&g, 100, 31), 0.0, f32::INFINITY);
    assert!(a.hits > 0);
}

#[test]
fn far_camera_agrees() {
    // The origin far from the geometry, where the test's rounding is largest.
    let g = grid(8, 8);
    let bvh = build_checked(&g, &BuildConfig::default());
    let mut rng = Rng(77);
    let rays: Vec<_> = (0..600)
        .map(|i| {
            let o = Vec3::new(4.0, 4.0, 0.0) + rng.unit() * 5000.0;
            let target = if i % 2 == 0 {
                Vec3::new(rng.below(9) as f32, rng.below(9) as f32, 0.0)
            } else {
                rng.vec3(Vec3::ZERO, Vec3::new(8.0, 8.0, 0.0))
            };
            (o, (target - o).normalize())
        })
        .collect();
    agree(&g, &bvh, &rays, 0.0, f32::INFINITY);
}

#[test]
fn bad_config_and_bad_indices_are_errors() {
    let g = grid(2, 2);
    for cfg in [
        BuildConfig::default().with_bins(1),
        BuildConfig::default().with_bins(33),
        BuildConfig::default().with_max_leaf(0),
        BuildConfig::default().with_traversal_cost(f32::NAN),
    ] {
        assert!(Bvh::build(&g, &cfg).is_err(), "{cfg:?}");
    }
    let bad = Geometry::new(vec![Vec3::ZERO; 3], vec![[0, 1, 3]]);
    assert!(Bvh::build(&bad, &BuildConfig::default()).is_err());
}

#[test]
fn reorder_follows_original_ids() {
    let g = soup(100, 5, 3.0, 0.5);
    let bvh = Bvh::build(&g, &BuildConfig::default()).unwrap();
    let ids: Vec<u32> = (0..100).collect();
    assert_eq!(bvh.reorder(&ids).unwrap(), bvh.original_ids());
    assert!(bvh.bytes_per_triangle() > 16.0);
}
