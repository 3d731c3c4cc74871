//! The header of a BVH pass's resume state (shaders/resume_state.wgsl): the continuation's
//! grid and the walks' step budgets (src/gpu/plan.rs, the budget). Checked against the WGSL by
//! tests/shaders.rs. The buffer holds this header, then one `u32` per ray.

use bytemuck::{Pod, Zeroable};

/// WGSL: `ResumeHead`, 32 bytes. The host writes it in `prepare` with `pending` 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct ResumeHead {
    /// Set by a dispatch that leaves a ray unfinished; cleared by the arm pass.
    pub pending: u32,
    /// The continuation's workgroups.
    pub groups: [u32; 3],
    /// Steps per invocation of a first pass.
    pub walk_budget: u32,
    /// Steps per ray of a continuation dispatch.
    pub resume_budget: u32,
    /// Rays of the view or batch; in two levels a second `rays` words follow the per-ray
    /// nodes (each ray's top-level leaf while it is inside an instance).
    pub rays: u32,
    pub _pad: u32,
}

/// Bytes of the header in front of the per-ray states.
pub const RESUME_HEAD_BYTES: u64 = std::mem::size_of::<ResumeHead>() as u64;

pub(super) fn resume_head_fields() -> Vec<(&'static str, usize)> {
    let g = std::mem::offset_of!(ResumeHead, groups);
    vec![
        ("pending", std::mem::offset_of!(ResumeHead, pending)),
        ("groups_x", g),
        ("groups_y", g + 4),
        ("groups_z", g + 8),
        ("walk_budget", std::mem::offset_of!(ResumeHead, walk_budget)),
        (
            "resume_budget",
            std::mem::offset_of!(ResumeHead, resume_budget),
        ),
        ("rays", std::mem::offset_of!(ResumeHead, rays)),
    ]
}
