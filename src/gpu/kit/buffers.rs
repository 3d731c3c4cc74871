//! Buffer creation and growth, written once: [`grow`] reuses a buffer while it is big enough
//! and otherwise replaces it with one half again as large (capped at what one binding may
//! hold), so repeated work at one size allocates nothing and growth is amortised.

/// Largest bytes one storage binding may hold on `device`.
pub fn binding_max(limits: &wgpu::Limits) -> u64 {
    limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
}

/// The size to allocate for `need` bytes when `have` bytes are held: `need`, or half again
/// `have` where that is more, never past `max` (but never below `need`).
pub fn grown_size(need: u64, have: u64, max: u64) -> u64 {
    if have == 0 {
        need
    } else {
        need.max((have + have / 2).min(max))
    }
}

/// A buffer of `size` bytes with `usage`, not mapped.
pub fn create(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage,
        mapped_at_creation: false,
    })
}

/// Returns a buffer of at least `size` bytes (and at least 16: no zero-sized bindings),
/// reusing `slot`'s when it is big enough, else growing it ([`grown_size`]).
pub fn grow(
    device: &wgpu::Device,
    slot: &mut Option<wgpu::Buffer>,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let size = size.max(16);
    if let Some(b) = slot {
        if b.size() >= size {
            return b.clone();
        }
    }
    let have = slot.as_ref().map_or(0, |b| b.size());
    let b = create(
        device,
        label,
        grown_size(size, have, binding_max(&device.limits())),
        usage,
    );
    *slot = Some(b.clone());
    b
}

/// A `STORAGE | COPY_DST` buffer holding `data` (at least 16 bytes, a multiple of 4: no
/// zero-sized bindings).
pub fn upload_bytes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    data: &[u8],
) -> wgpu::Buffer {
    let b = create(
        device,
        label,
        (data.len() as u64).max(16).div_ceil(4) * 4,
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
    );
    if !data.is_empty() {
        queue.write_buffer(&b, 0, data);
    }
    b
}

/// One reusable scratch buffer: a label, a usage and the buffer [`grow`] keeps.
pub struct Scratch {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: Option<wgpu::Buffer>,
}

impl Scratch {
    pub fn new(label: &'static str, usage: wgpu::BufferUsages) -> Scratch {
        Scratch {
            label,
            usage,
            buffer: None,
        }
    }
    /// A buffer of at least `size` bytes ([`grow`]).
    pub fn ensure(&mut self, device: &wgpu::Device, size: u64) -> wgpu::Buffer {
        grow(device, &mut self.buffer, self.label, size, self.usage)
    }
    /// Bytes allocated (0 before the first [`Scratch::ensure`]).
    pub fn bytes(&self) -> u64 {
        self.buffer.as_ref().map_or(0, |b| b.size())
    }
}

#[cfg(test)]
mod tests {
    use super::grown_size;

    #[test]
    fn growth_is_half_again_capped_but_never_short() {
        assert_eq!(grown_size(100, 0, 1000), 100);
        assert_eq!(grown_size(110, 100, 1000), 150);
        assert_eq!(grown_size(400, 100, 1000), 400);
        assert_eq!(grown_size(900, 800, 1000), 1000);
        assert_eq!(grown_size(1200, 800, 1000), 1200);
    }
}
