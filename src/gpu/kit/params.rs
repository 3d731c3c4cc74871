//! [`ParamSlots`]: per-dispatch parameters packed into 256-byte slots of one uniform buffer,
//! bound once with a dynamic offset per dispatch.

use bytemuck::Pod;

use super::buffers::Scratch;

/// Dynamic-offset stride of the parameter slots: wgpu's `min_uniform_buffer_offset_alignment`
/// is at most 256 on every backend, so one stride works everywhere.
pub const PARAM_STRIDE: u64 = 256;

/// A uniform buffer of parameter slots, grown as needed and reused.
pub struct ParamSlots {
    buffer: Scratch,
}

impl ParamSlots {
    pub fn new(label: &'static str) -> ParamSlots {
        ParamSlots {
            buffer: Scratch::new(
                label,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
        }
    }

    /// Writes `slots[i]` at `i × PARAM_STRIDE` (growing the buffer when it is too small) and
    /// returns the buffer. At least one slot is allocated: a zero-sized buffer cannot be bound.
    pub fn write<T: Pod>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        slots: &[T],
    ) -> wgpu::Buffer {
        let buf = self
            .buffer
            .ensure(device, slots.len().max(1) as u64 * PARAM_STRIDE);
        let bytes = pack(slots);
        if !bytes.is_empty() {
            queue.write_buffer(&buf, 0, &bytes);
        }
        buf
    }

    /// Bytes allocated.
    pub fn bytes(&self) -> u64 {
        self.buffer.bytes()
    }
}

/// The bytes of `slots`, one per [`PARAM_STRIDE`], zero-padded.
pub fn pack<T: Pod>(slots: &[T]) -> Vec<u8> {
    let size = std::mem::size_of::<T>();
    assert!(
        size as u64 <= PARAM_STRIDE,
        "a parameter slot holds 256 bytes"
    );
    let mut bytes = vec![0u8; slots.len() * PARAM_STRIDE as usize];
    for (i, s) in slots.iter().enumerate() {
        let at = i * PARAM_STRIDE as usize;
        bytes[at..at + size].copy_from_slice(bytemuck::bytes_of(s));
    }
    bytes
}

/// The dynamic offset of slot `slot`.
pub fn offset(slot: u32) -> u32 {
    slot * PARAM_STRIDE as u32
}

/// The binding of one slot of `buffer` for a `T`: binding 0 of every pass.
pub fn slot_binding<T>(buffer: &wgpu::Buffer) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset: 0,
        size: wgpu::BufferSize::new(std::mem::size_of::<T>() as u64),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_are_256_bytes_apart() {
        let b = pack(&[[1u32, 2], [3, 4]]);
        assert_eq!(b.len(), 512);
        assert_eq!(&b[..8], bytemuck::cast_slice::<u32, u8>(&[1, 2]));
        assert!(b[8..256].iter().all(|&x| x == 0));
        assert_eq!(&b[256..264], bytemuck::cast_slice::<u32, u8>(&[3, 4]));
        assert_eq!(offset(3), 768);
        assert!(pack::<u32>(&[]).is_empty());
    }
}
