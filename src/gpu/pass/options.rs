//! The image pass's options: pipeline options ([`RayCasterOptions`], with the [`BvhKernel`]),
//! and per-view options ([`RenderOptions`], with the [`DepthKind`]). What a scene is uploaded
//! with (its acceleration) is apart, in [`crate::gpu::scene::UploadOptions`].

use crate::error::{Error, Result};
use crate::methods::Method;

/// Pipeline-creation options. `#[non_exhaustive]`: outside the crate, start from
/// `RayCasterOptions::default()` and set fields with the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct RayCasterOptions {
    pub method: Method,
    /// Most triangles one invocation tests per dispatch. Must stay below 65,535.
    pub max_chunk: u32,
    /// Most ray–triangle tests one dispatch may do (bounds each dispatch's run time).
    pub max_tests_per_dispatch: u64,
    /// Most pixels one BVH dispatch covers (square tiles, a multiple of 16 on a side).
    pub max_bvh_pixels_per_dispatch: u32,
    /// Which BVH traversal kernel casts primary rays (same answers, bit for bit). The pass
    /// casts with whatever the scene holds: a BVH scene ([`crate::GpuScene::upload_accel`])
    /// through this kernel, a plain one through the brute-force chunks, a two-level one through
    /// this kernel's two-level form (`Subgroup` has none: the one-ray kernel then; `Wide` and
    /// `WideQuad` have none: the quad's then).
    pub bvh_kernel: BvhKernel,
    /// Loop iterations one BVH invocation may take per dispatch, in
    /// [`MIN_BVH_BUDGET`](crate::gpu::plan::MIN_BVH_BUDGET)..=[`MAX_BVH_BUDGET`](crate::gpu::plan::MAX_BVH_BUDGET)
    /// (below Mesa 22.3's 65,535). Rays whose walk needs more finish in continuation
    /// dispatches, with the same answers ([`crate::gpu::plan`], the budget); lower it only to
    /// test that.
    pub bvh_budget: u32,
    /// The side in pixels of the block one `BvhKernel::Packet` invocation casts: 1, 2 or 4
    /// (default 4; the kernel's WGSL override `PACKET_SIDE`). 1 suits hardware that already
    /// merges the lanes' fetches of one node.
    pub packet_side: u32,
    /// Continuation dispatches a two-level plan records per round, at least 1 (default
    /// [`TWO_LEVEL_ROUND`](crate::gpu::budget::TWO_LEVEL_ROUND); see there): more rounds are
    /// recorded while rays are left. Lower it only to test the rounds.
    pub two_level_round: u32,
    /// Whether ray batches cast from host slices ([`crate::Renderer::cast_rays`]) are
    /// reordered before the upload (same answers; [`RaySort`]).
    pub ray_sort: RaySort,
}

/// The BVH traversal kernels. All give bit-identical answers; they differ in speed. On Mesa 25
/// and Mesa 26 lavapipe the 2x2 quad over the 4-wide quantized nodes (`WideQuad`, the default)
/// measured the fastest on spheres and soups of 1k to 1M triangles, ahead of the binary quad;
/// the subgroup-shared traversal measured no faster than the plain one (docs/accel.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
pub enum BvhKernel {
    /// One ray per invocation, its own stack (`cast_bvh`): the reference traversal.
    Plain,
    /// The lanes of a subgroup share one traversal (`cast_bvh_subgroup`); needs
    /// `Features::SUBGROUP`.
    Subgroup,
    /// A 2x2 pixel quad per invocation, the four rays sharing one traversal (`cast_bvh_quad`).
    Quad,
    /// A block of up to 4x4 pixels per invocation ([`RayCasterOptions::packet_side`]) sharing
    /// one traversal, with first-active-ray and frustum culling (`cast_bvh_packet`).
    Packet,
    /// One ray per invocation over the 4-wide quantized nodes (`cast_bvh` over `wide_walk.wgsl`; four boxes
    /// per 64-byte fetch, half the depth: src/accel/wide.rs). Two-level scenes have no wide
    /// nodes: they run the quad's two-level kernel.
    Wide,
    /// A 2x2 pixel quad per invocation sharing one walk over the 4-wide quantized nodes
    /// (`cast_bvh_quad` over `wide_walk.wgsl`): `Wide`'s layout with `Quad`'s sharing. Two-level scenes run
    /// the quad's two-level kernel. The default.
    #[default]
    WideQuad,
}

/// The block sides [`RayCasterOptions::packet_side`] may take.
pub const PACKET_SIDES: [u32; 3] = [1, 2, 4];

impl BvhKernel {
    pub const ALL: &'static [BvhKernel] = &[
        BvhKernel::Plain,
        BvhKernel::Subgroup,
        BvhKernel::Quad,
        BvhKernel::Packet,
        BvhKernel::Wide,
        BvhKernel::WideQuad,
    ];
    pub fn name(self) -> &'static str {
        match self {
            BvhKernel::Plain => "plain",
            BvhKernel::Subgroup => "subgroup",
            BvhKernel::Quad => "quad",
            BvhKernel::Packet => "packet",
            BvhKernel::Wide => "wide",
            BvhKernel::WideQuad => "wide-quad",
        }
    }
    /// Pixels (x, y) one workgroup (8x8 invocations) covers, with blocks of `packet_side`.
    pub fn group_pixels(self, packet_side: u32) -> [u32; 2] {
        match self {
            BvhKernel::Quad | BvhKernel::WideQuad => [16, 16],
            BvhKernel::Packet => [8 * packet_side, 8 * packet_side],
            _ => [8, 8],
        }
    }
    pub fn from_name(s: &str) -> Option<BvhKernel> {
        BvhKernel::ALL.iter().copied().find(|k| k.name() == s)
    }
}

crate::builder::with_fields!(RayCasterOptions {
    with_method: method: Method,
    with_max_chunk: max_chunk: u32,
    with_max_tests_per_dispatch: max_tests_per_dispatch: u64,
    with_max_bvh_pixels_per_dispatch: max_bvh_pixels_per_dispatch: u32,
    with_bvh_kernel: bvh_kernel: BvhKernel,
    with_bvh_budget: bvh_budget: u32,
    with_packet_side: packet_side: u32,
    with_two_level_round: two_level_round: u32,
    with_ray_sort: ray_sort: RaySort,
});

impl RayCasterOptions {
    /// Checks the options every pipeline that takes them relies on: chunks must stay below
    /// Mesa 22.3's 65,535 loop iterations per invocation, and BVH tiles must not be tiny.
    pub fn validate(&self) -> Result<()> {
        if self.max_chunk == 0 || self.max_chunk >= 65_535 {
            return Err(Error::InvalidArgument(format!(
                "max_chunk must be in 1..65535, got {}",
                self.max_chunk
            )));
        }
        crate::gpu::plan::check_bvh_budget(self.bvh_budget)?;
        if !PACKET_SIDES.contains(&self.packet_side) {
            return Err(Error::InvalidArgument(format!(
                "packet_side must be 1, 2 or 4, got {}",
                self.packet_side
            )));
        }
        if self.two_level_round == 0 {
            return Err(Error::InvalidArgument(
                "two_level_round must be at least 1".into(),
            ));
        }
        if self.max_bvh_pixels_per_dispatch < 256 {
            return Err(Error::InvalidArgument(format!(
                "max_bvh_pixels_per_dispatch must be at least 256, got {}",
                self.max_bvh_pixels_per_dispatch
            )));
        }
        Ok(())
    }
}

impl Default for RayCasterOptions {
    fn default() -> Self {
        RayCasterOptions {
            method: Method::Mt,
            max_chunk: 32_768,
            max_tests_per_dispatch: 1 << 28,
            max_bvh_pixels_per_dispatch: 1 << 18,
            bvh_kernel: BvhKernel::WideQuad,
            bvh_budget: crate::gpu::plan::DEFAULT_BVH_BUDGET,
            packet_side: 4,
            two_level_round: crate::gpu::budget::TWO_LEVEL_ROUND,
            ray_sort: RaySort::Auto,
        }
    }
}

/// Whether a host ray batch is reordered before it is cast (the answers are the same).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
pub enum RaySort {
    /// Sort when the batch's neighbours are less alike than sorting would make them (the
    /// module docs' rule).
    #[default]
    Auto,
    /// Always sort.
    On,
    /// Never sort: cast in the caller's order.
    Off,
}

impl RaySort {
    pub const ALL: &'static [RaySort] = &[RaySort::Auto, RaySort::On, RaySort::Off];

    pub fn name(self) -> &'static str {
        match self {
            RaySort::Auto => "auto",
            RaySort::On => "on",
            RaySort::Off => "off",
        }
    }

    pub fn from_name(s: &str) -> Option<RaySort> {
        RaySort::ALL.iter().copied().find(|k| k.name() == s)
    }
}

/// Which depth the depth target receives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum DepthKind {
    /// Distance along the unit ray direction.
    #[default]
    RayT,
    /// Camera-space depth along the optical axis.
    CameraZ,
}

impl DepthKind {
    /// The value of `CastParams::depth_kind`.
    pub(crate) fn code(self) -> u32 {
        match self {
            DepthKind::RayT => 0,
            DepthKind::CameraZ => 1,
        }
    }
}

/// Per-view options. `#[non_exhaustive]`: outside the crate, start from
/// `RenderOptions::default()` and set fields with the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct RenderOptions {
    /// Hits need `t > t_min` (keeps a ray that starts on a surface from hitting it).
    pub t_min: f32,
    /// Hits need `t < t_max`.
    pub t_max: f32,
    pub depth: DepthKind,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            t_min: 0.0,
            t_max: f32::INFINITY,
            depth: DepthKind::RayT,
        }
    }
}

crate::builder::with_fields!(RenderOptions {
    with_t_min: t_min: f32,
    with_t_max: t_max: f32,
    with_depth: depth: DepthKind,
});

impl RenderOptions {
    /// NaN bounds are refused; infinite ones are fine (and `t_min = -inf` too).
    pub fn validate(&self) -> Result<()> {
        if !(self.t_min.is_finite() || self.t_min == f32::NEG_INFINITY)
            || self.t_max.is_nan()
            || self.t_min.is_nan()
        {
            return Err(Error::InvalidArgument(format!(
                "t_min ({}) and t_max ({}) must not be NaN",
                self.t_min, self.t_max
            )));
        }
        Ok(())
    }
}
