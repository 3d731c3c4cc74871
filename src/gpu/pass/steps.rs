//! The dispatch plan shared by the batches over caller buffers that end in the BVH's
//! continuation: the ray batch ([`crate::RayBatch`]) and the point query
//! ([`crate::PointQuery`]). Each plans its first-pass blocks, then as many arm + resume rounds
//! as the walk bound needs ([`crate::gpu::plan::resume_dispatches`]), and records them the same
//! way; only the parameters in each slot and the first pass's pipeline differ.

use crate::error::{Error, Result};
use crate::gpu::kit::params::offset;
use crate::gpu::pass::resume::{Resume, ResumeBinding};
use crate::gpu::plan::resume_dispatches;

/// One dispatch of a prepared batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Step {
    /// The list or the BVH first pass: (param slot, workgroups).
    Cast(u32, u32),
    /// Arms the next continuation ([`Resume::arm`]).
    Arm,
    /// The BVH continuation over the whole batch, indirect, with this param slot.
    Resume(u32),
}

/// The first pass's blocks, one step per param slot `0..blocks.len()`.
pub(crate) fn cast_steps(groups: impl Iterator<Item = u32>) -> Vec<Step> {
    (0..).zip(groups).map(|(i, g)| Step::Cast(i, g)).collect()
}

/// Appends the continuation's rounds (param slot `slot`) to `steps`: every round the walk bound
/// needs, or in two levels at most `two_level_round` of them (the caller then checks for
/// unfinished work and records more). Whether the rounds cover the bound.
pub(crate) fn push_resume_rounds(
    steps: &mut Vec<Step>,
    slot: u32,
    walk_steps: u64,
    budget: u32,
    two_level: Option<u32>,
) -> bool {
    let bound = resume_dispatches(walk_steps, 0, budget);
    let n = two_level.map_or(bound, |round| bound.min(round));
    for _ in 0..n {
        steps.extend([Step::Arm, Step::Resume(slot)]);
    }
    steps.push(Step::Arm);
    n == bound
}

/// The pipelines and bindings [`record_steps`] dispatches with.
pub(crate) struct StepBindings<'a> {
    /// The first pass (the list's or the BVH's).
    pub cast: &'a wgpu::ComputePipeline,
    pub bind_group: &'a wgpu::BindGroup,
    /// The continuation's pipeline, bind group and resume state, where there is a BVH.
    pub resume: Option<(
        &'a wgpu::ComputePipeline,
        &'a wgpu::BindGroup,
        &'a ResumeBinding,
    )>,
}

/// Records `steps` into `pass` (from the first `Resume` on for a `continuation`). `what` names
/// the batch in the error for a continuation step without a BVH (a planning bug, never a
/// caller's).
pub(crate) fn record_steps(
    pass: &mut wgpu::ComputePass<'_>,
    steps: &[Step],
    continuation: bool,
    b: &StepBindings<'_>,
    resume: &Resume,
    what: &str,
) -> Result<()> {
    let from = if continuation {
        (steps.iter().position(|s| matches!(s, Step::Resume(_)))).unwrap_or(steps.len())
    } else {
        0
    };
    let mut cast_bound = false;
    for &step in &steps[from..] {
        match (step, &b.resume) {
            (Step::Cast(slot, groups), _) => {
                if !cast_bound {
                    pass.set_pipeline(b.cast);
                    cast_bound = true;
                }
                pass.set_bind_group(0, b.bind_group, &[offset(slot)]);
                pass.dispatch_workgroups(groups, 1, 1);
            }
            (Step::Arm, Some((_, _, r))) => {
                resume.arm(pass, r);
                cast_bound = false;
            }
            (Step::Resume(slot), Some((pipeline, bg, _))) => {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, *bg, &[offset(slot)]);
                resume.resume(pass);
                cast_bound = false;
            }
            (_, None) => {
                return Err(Error::InvalidArgument(format!(
                    "a continuation step in a {what} without a BVH"
                )))
            }
        }
    }
    Ok(())
}

/// A caller's buffer must have `STORAGE` and hold `count` elements (`items`: "rays",
/// "points") of `per` bytes within one binding.
pub(crate) fn check_buffer(
    device: &wgpu::Device,
    name: &str,
    buf: &wgpu::Buffer,
    (count, items): (u32, &str),
    per: u64,
) -> Result<()> {
    if !buf.usage().contains(wgpu::BufferUsages::STORAGE) {
        return Err(Error::InvalidArgument(format!(
            "the {name} buffer lacks BufferUsages::STORAGE (has {:?})",
            buf.usage()
        )));
    }
    let need = count as u64 * per;
    if buf.size() < need {
        return Err(Error::InvalidArgument(format!(
            "the {name} buffer has {} bytes; {count} {items} need {need}",
            buf.size()
        )));
    }
    let max = device.limits().max_storage_buffer_binding_size;
    if need > max {
        return Err(Error::DeviceLimit(format!(
            "{count} {items} need a {need}-byte {name} binding, above the device's \
             max_storage_buffer_binding_size of {max}: split the batch"
        )));
    }
    Ok(())
}
