//! Which acceleration a scene uses, and the policy behind [`Accel::Auto`].

/// The scene size below which [`Accel::Auto`] keeps the plain triangle list: the crossover in
/// the committed `docs/crossover.json`, written by `tuvcast bench crossover --out docs` (every
/// size from 4 to 64 triangles, 1024×768 primary rays, kernel time from GPU timestamps, plain
/// list and BVH interleaved, medians of 9; lavapipe, Mesa 25.0.7, on 2 loaded cores). Its
/// first family, a sheet facing the camera, has the BVH faster at every size from 4 (the
/// smallest measured; at 4–7 triangles the two overlap within the noise); its second, an
/// overlapping random soup, never has it faster up to 64. A test in
/// src/cli/bench/docs_crossover.rs holds this equal to the file's figure.
pub const AUTO_BVH_MIN_TRIANGLES: usize = 4;

/// Where [`Accel::Auto`] takes two levels: for each mesh size measured (triangles per
/// instance), the ratio of drawn to held triangles from which two levels were no slower than
/// the flat BVH, kernel time within the noise ([`f64::INFINITY`] where no count measured got
/// there): the crossovers in the committed `docs/instancing.json`, written by `tuvcast bench
/// instancing --out docs` (fields of one sphere on a grid framed by the camera, 1, 2, 4, …
/// instances; 512×384 primary rays, kernel time from GPU timestamps, flat and two-level
/// interleaved, the paired ratio's 95 % interval; lavapipe, Mesa 25.0.7, on 2 loaded cores).
/// They fall steeply with the mesh's size: each ray pays a transform per instance it enters,
/// which weighs most with small meshes, and the flattened BVH slows as it outgrows the CPU's
/// caches, which happens sooner with big ones. So [`two_level_min_repeat`] interpolates them in
/// the scene's own triangles per instance. A test in src/cli/bench/instancing_docs.rs holds
/// this equal to the file.
pub const AUTO_TWO_LEVEL_CROSSOVERS: &[(f64, f64)] =
    &[(80.0, 32768.0), (960.0, 2.0), (20480.0, 1.0)];

/// The drawn/held ratio from which [`Accel::Auto`] takes two levels for meshes of
/// `tris_per_instance` triangles: [`AUTO_TWO_LEVEL_CROSSOVERS`] interpolated linearly in
/// log(size) and log(ratio), and held at the end points outside the sizes measured.
pub fn two_level_min_repeat(tris_per_instance: f64) -> f64 {
    let pts = AUTO_TWO_LEVEL_CROSSOVERS;
    let Some(&(x0, y0)) = pts.first() else {
        return f64::INFINITY;
    };
    if tris_per_instance <= x0 {
        return y0;
    }
    for w in pts.windows(2) {
        let ((xa, ya), (xb, yb)) = (w[0], w[1]);
        if tris_per_instance <= xb {
            if !(ya.is_finite() && yb.is_finite()) {
                return ya.max(yb);
            }
            let f = (tris_per_instance.ln() - xa.ln()) / (xb.ln() - xa.ln());
            return (ya.ln() + f * (yb.ln() - ya.ln())).exp();
        }
    }
    pts[pts.len() - 1].1
}

/// How a scene's triangles are searched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Accel {
    /// Every ray tests every triangle of the flattened scene (the brute-force reference).
    None,
    /// One binned-SAH BVH over the flattened scene (every drawn triangle in world space),
    /// built on the host, traversed in WGSL. Also named `flat`.
    Bvh,
    /// Two levels: one BVH per mesh in object space, each held once, and a top-level BVH over
    /// the instances (src/accel/two_level). Traversed in WGSL, the ray moved into each
    /// instance's object space.
    TwoLevel,
    /// For a scene: [`Accel::TwoLevel`] where instances repeat meshes enough to pay
    /// ([`two_level_min_repeat`]) or the flattened form would not fit, else by triangle
    /// count: [`Accel::None`] below [`AUTO_BVH_MIN_TRIANGLES`], else [`Accel::Bvh`].
    #[default]
    Auto,
}

impl Accel {
    pub const ALL: &'static [Accel] = &[Accel::None, Accel::Bvh, Accel::TwoLevel, Accel::Auto];

    pub fn name(self) -> &'static str {
        match self {
            Accel::None => "none",
            Accel::Bvh => "bvh",
            Accel::TwoLevel => "two-level",
            Accel::Auto => "auto",
        }
    }
    /// The accel of a name: [`Accel::name`]'s, or `flat` for [`Accel::Bvh`].
    pub fn from_name(s: &str) -> Option<Accel> {
        if s == "flat" {
            return Some(Accel::Bvh);
        }
        Accel::ALL.iter().copied().find(|a| a.name() == s)
    }
    /// What `Auto` means for `scene` when its flattened form may hold `max_flat` triangles:
    /// [`Accel::TwoLevel`] where it draws more than `max_flat`, or at least
    /// [`two_level_min_repeat`] (of its triangles per instance) times the triangles it holds;
    /// else [`Accel::resolve`] of the drawn count. Other accels are kept.
    pub fn resolve_scene(self, scene: &crate::Scene, max_flat: u64) -> Accel {
        let drawn = scene.triangle_count();
        let held: usize = scene.meshes().iter().map(|m| m.triangles.len()).sum();
        let per_instance = drawn as f64 / scene.instance_count().max(1) as f64;
        let repeat = drawn as f64 / held.max(1) as f64;
        match self {
            Accel::Auto
                if drawn as u64 > max_flat
                    || (held > 0 && repeat >= two_level_min_repeat(per_instance)) =>
            {
                Accel::TwoLevel
            }
            a => a.resolve(drawn),
        }
    }
    /// `None` or `Bvh`: what `Auto` means for a scene of `triangles`.
    pub fn resolve(self, triangles: usize) -> Accel {
        match self {
            Accel::Auto if triangles < AUTO_BVH_MIN_TRIANGLES => Accel::None,
            Accel::Auto => Accel::Bvh,
            a => a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_repeat_threshold_interpolates_the_crossovers_in_log_log() {
        let pts = AUTO_TWO_LEVEL_CROSSOVERS;
        for &(x, y) in pts {
            let got = two_level_min_repeat(x);
            assert!(
                (got - y).abs() <= 1e-9 * y.max(1.0) || got == y,
                "{x}: {got} vs {y}"
            );
        }
        // Held at the ends, and between two points it lies between their ratios.
        assert_eq!(two_level_min_repeat(1.0), pts[0].1);
        assert_eq!(two_level_min_repeat(1e9), pts[pts.len() - 1].1);
        for w in pts.windows(2) {
            let mid = (w[0].0 * w[1].0).sqrt();
            let r = two_level_min_repeat(mid);
            assert!(
                r <= w[0].1.max(w[1].1) && r >= w[0].1.min(w[1].1),
                "{mid}: {r}"
            );
        }
    }
}
