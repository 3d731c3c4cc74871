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

/// How a scene's triangles are searched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Accel {
    /// Every ray tests every triangle (the brute-force reference).
    None,
    /// A binned-SAH BVH built on the host, traversed in WGSL.
    Bvh,
    /// [`Accel::None`] below [`AUTO_BVH_MIN_TRIANGLES`] triangles, else [`Accel::Bvh`].
    #[default]
    Auto,
}

impl Accel {
    pub const ALL: &'static [Accel] = &[Accel::None, Accel::Bvh, Accel::Auto];

    pub fn name(self) -> &'static str {
        match self {
            Accel::None => "none",
            Accel::Bvh => "bvh",
            Accel::Auto => "auto",
        }
    }
    pub fn from_name(s: &str) -> Option<Accel> {
        Accel::ALL.iter().copied().find(|a| a.name() == s)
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
