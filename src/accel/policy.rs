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

/// The ratio of drawn to held triangles from which [`Accel::Auto`] takes two levels: the
/// crossover in the committed `docs/instancing.json`, written by `tuvcast bench instancing
/// --repeat 11 --out docs` (fields of one sphere of 80, 960 and 20,480 triangles on a grid
/// framed by the camera, 1, 2, 4, … 32,768 instances, flat measured up to 3M drawn triangles;
/// 512×384 primary rays, kernel time from GPU timestamps, flat and two-level interleaved,
/// medians of 11 with the paired ratio's 95 % interval; lavapipe, Mesa 25.0.7, on 2 loaded
/// cores). From this repeat on, two levels are no slower than flat within the noise for every
/// mesh size measured. The larger meshes get there far earlier; the smallest, whose flattened
/// BVH stays small enough for the CPU's caches, sets the figure, at the largest count its sweep
/// measured (each mesh's own repeat is in the file and docs/instancing.md). Below it `auto` flattens unless the
/// flattened form would not fit (more than `max_flat` triangles, [`Accel::resolve_scene`]),
/// whatever the memory: kernel time is what it weighs. A test in
/// src/cli/bench/instancing_docs.rs holds this equal to the file's figure.
pub const AUTO_TWO_LEVEL_MIN_REPEAT: f64 = 32768.0;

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
    /// ([`AUTO_TWO_LEVEL_MIN_REPEAT`]) or the flattened form would not fit, else by triangle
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
    /// [`Accel::TwoLevel`] where the scene draws at least [`AUTO_TWO_LEVEL_MIN_REPEAT`] times
    /// the triangles it holds, or more than `max_flat`; else [`Accel::resolve`] of the drawn
    /// count. Other accels are kept.
    pub fn resolve_scene(self, scene: &crate::Scene, max_flat: u64) -> Accel {
        let drawn = scene.triangle_count();
        let held: usize = scene.meshes().iter().map(|m| m.triangles.len()).sum();
        match self {
            Accel::Auto
                if drawn as u64 > max_flat
                    || (held > 0 && drawn as f64 >= AUTO_TWO_LEVEL_MIN_REPEAT * held as f64) =>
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
