//! [`Resume`]: the host side of the BVH continuation (the budget: [`crate::gpu::plan`]),
//! shared by the image pass and ray batches. It holds the resume-state buffer (a
//! [`ResumeHead`] and one `u32` per ray), the continuation's indirect arguments and the arm
//! pipeline that writes them between dispatches, and records the arm and continuation
//! dispatches into a pass.

use crate::gpu::kit::bind::{entry, storage_entry, RESUME};
use crate::gpu::kit::{compute_pipeline, create, Scratch};
use crate::layout::{ResumeHead, RESUME_HEAD_BYTES};
use crate::shaders;

/// The resume state and the arm pass of one caster or batch (buffers grown as needed).
pub(crate) struct Resume {
    arm: wgpu::ComputePipeline,
    state: Scratch,
    /// The continuation's indirect arguments (`x, y, z`), written only by the arm pass. After
    /// a plan's last arm, `x` is 0 exactly when no ray is left unfinished.
    args: wgpu::Buffer,
    /// Where the host reads `args` back ([`Resume::copy_pending`]).
    pending: wgpu::Buffer,
}

/// What one prepared view or batch binds: the state buffer (binding 14 of its BVH passes)
/// and the arm pass's bind group.
pub(crate) struct ResumeBinding {
    pub state: wgpu::Buffer,
    arm_bg: wgpu::BindGroup,
}

/// The resume state's entry (binding 14) of a BVH pass's bind group.
pub(crate) fn resume_entry(state: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    entry(RESUME, state.as_entire_binding())
}

impl Resume {
    pub fn new(device: &wgpu::Device) -> Resume {
        let arm = compute_pipeline(
            device,
            "tuvcast resume arm",
            &shaders::resume_arm_module(),
            "arm_resume",
            &[storage_entry(0, false), storage_entry(1, false)],
        );
        Self::with_arm(device, arm)
    }

    fn with_arm(device: &wgpu::Device, arm: wgpu::ComputePipeline) -> Resume {
        use wgpu::BufferUsages as U;
        Resume {
            arm,
            state: Scratch::new("tuvcast resume state", U::STORAGE | U::COPY_DST),
            args: create(
                device,
                "tuvcast resume args",
                16,
                U::STORAGE | U::INDIRECT | U::COPY_SRC,
            ),
            pending: create(
                device,
                "tuvcast resume pending",
                16,
                U::MAP_READ | U::COPY_DST,
            ),
        }
    }

    /// A new state for another view or batch: its own state and arguments buffers, the arm
    /// pipeline shared with `self` (no second compile).
    pub fn sibling(&self, device: &wgpu::Device) -> Resume {
        Self::with_arm(device, self.arm.clone())
    }

    /// Bytes of the per-view state held, for leak checks (the 16-byte arguments buffer is
    /// made once in `new`, like the pipelines).
    pub fn bytes(&self) -> u64 {
        self.state.bytes()
    }

    /// Bytes of the state of `rays` rays: one word each, two for a two-level scene (the
    /// top-level leaf a ray is inside, shaders/tlas_resume.wgsl).
    pub fn state_bytes(rays: u64, two_level: bool) -> u64 {
        RESUME_HEAD_BYTES + 4 * rays.max(1) * if two_level { 2 } else { 1 }
    }

    /// A state buffer for `head.rays` rays (two words each where `two_level`), its header
    /// written with `queue` (nothing pending), and the arm pass's bind group.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        head: ResumeHead,
        two_level: bool,
    ) -> ResumeBinding {
        let state = (self.state).ensure(device, Self::state_bytes(head.rays as u64, two_level));
        queue.write_buffer(&state, 0, bytemuck::bytes_of(&head));
        let arm_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tuvcast resume arm"),
            layout: &self.arm.get_bind_group_layout(0),
            entries: &[
                entry(0, state.as_entire_binding()),
                entry(1, self.args.as_entire_binding()),
            ],
        });
        ResumeBinding { state, arm_bg }
    }

    /// Records the arm dispatch: the next continuation's arguments from the pending flag.
    /// Leaves the arm pipeline bound.
    pub fn arm(&self, pass: &mut wgpu::ComputePass<'_>, b: &ResumeBinding) {
        pass.set_pipeline(&self.arm);
        pass.set_bind_group(0, &b.arm_bg, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Records a copy of the continuation's arguments for [`Resume::read_pending`].
    pub fn copy_pending(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_buffer_to_buffer(&self.args, 0, &self.pending, 0, 16);
    }

    /// Whether the plan recorded before [`Resume::copy_pending`] left a ray unfinished
    /// (after that copy was submitted; waits for it).
    pub fn read_pending(&self, device: &wgpu::Device) -> crate::error::Result<bool> {
        let args = crate::gpu::kit::read_pod::<u32>(device, &self.pending, 4)?;
        Ok(args[0] != 0)
    }

    /// Records a continuation dispatch with whatever pipeline and bind group are set: its
    /// workgroups are the arguments the arm before it wrote (none when nothing is pending).
    pub fn resume(&self, pass: &mut wgpu::ComputePass<'_>) {
        pass.dispatch_workgroups_indirect(&self.args, 0);
    }
}
