//! The CPU side of an upload: validation and packing of a [`Geometry`] into the layout the
//! shaders read, written once for the plain list and the BVH. Pure host code (no device), so it
//! can be tested and fuzzed without one.

use crate::accel::CheckedBvh;
use crate::error::{Error, Result};
use crate::gpu::kit::buffers::binding_max;
use crate::scene::Geometry;

/// Bytes per vertex on the GPU: one `vec4<f32>` (xyz, w unused), because 16-byte loads are
/// markedly faster than three scalar loads on lavapipe (0.48 vs 0.36 G tests/s measured).
pub const VERTEX_BYTES: u64 = 16;
/// Bytes per triangle on the GPU: one `vec4<u32>` (a, b, c, flags: bit 0 = mirrored).
pub const TRIANGLE_BYTES: u64 = 16;

/// The CPU side of an upload: the validated contents of the two storage buffers, as
/// [`pack`] builds them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Packed {
    /// One `vec4<f32>` per vertex (xyz, w = 1).
    pub positions: Vec<[f32; 4]>,
    /// One `vec4<u32>` per triangle (a, b, c, flags: bit 0 = mirrored).
    pub triangles: Vec<[u32; 4]>,
}

impl Packed {
    /// Size of the vertex buffer to allocate: a zero-sized buffer cannot be bound, so at least
    /// one element.
    pub fn vertex_buffer_bytes(&self) -> u64 {
        self.positions.len().max(1) as u64 * VERTEX_BYTES
    }
    /// Size of the triangle buffer to allocate (at least one element).
    pub fn triangle_buffer_bytes(&self) -> u64 {
        self.triangles.len().max(1) as u64 * TRIANGLE_BYTES
    }
}

/// The shaders run without naga's bounds checks, so every index is checked here, and
/// non-finite positions (which would give NaN hits) are refused ([`Error::InvalidArgument`]).
pub fn validate(g: &Geometry) -> Result<()> {
    let n = g.positions.len() as u64;
    if let Some((i, t)) = g
        .triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&k| k as u64 >= n))
    {
        return Err(Error::InvalidArgument(format!(
            "triangle {i} has indices {t:?}, but there are only {n} vertices"
        )));
    }
    if let Some((i, p)) = g.positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "vertex {i} is not finite: {p}"
        )));
    }
    Ok(())
}

/// One `vec4<f32>` per vertex (xyz, w = 1).
pub fn pack_positions(g: &Geometry) -> Vec<[f32; 4]> {
    g.positions.iter().map(|p| [p.x, p.y, p.z, 1.0]).collect()
}

/// One `vec4<u32>` per triangle (a, b, c, flags: bit 0 = `mirrored`, false where absent).
pub fn pack_triangles(triangles: &[[u32; 3]], mirrored: &[bool]) -> Vec<[u32; 4]> {
    triangles
        .iter()
        .zip(mirrored.iter().chain(std::iter::repeat(&false)))
        .map(|(t, &m)| [t[0], t[1], t[2], u32::from(m)])
        .collect()
}

/// A BVH's triangles in leaf order with their vertices inline (shaders/bvh_bindings.wgsl), by
/// corner: `corners[j][k]` is corner j of reordered triangle k (`vec4`, w = 1), and its record
/// names them as vertices 3k, 3k + 1 and 3k + 2 (with its flags), where the triangles start
/// at slot `first` of the combined arrays (two levels; 0 for one BVH). From a [`CheckedBvh`] only: its vertex
/// indices are proven in range of its geometry, its leaves of its triangle list, so every
/// inline vertex a leaf names exists.
pub fn pack_leaf_order(
    checked: &CheckedBvh<'_>,
    mirrored: &[bool],
    first: u32,
) -> ([Vec<[f32; 4]>; 3], Vec<[u32; 4]>) {
    let (triangles, positions) = (checked.bvh().triangles(), &checked.geometry().positions);
    let corners = [0, 1, 2].map(|j| {
        (triangles.iter())
            .map(|t| positions[t[j] as usize].extend(1.0).to_array())
            .collect()
    });
    // Wrapping: past 2^32 / 3 triangles the upload refuses the scene (its vertex count).
    let inline: Vec<[u32; 3]> = (0..triangles.len() as u32)
        .map(|k| {
            let i = first.wrapping_add(k).wrapping_mul(3);
            [i, i.wrapping_add(1), i.wrapping_add(2)]
        })
        .collect();
    (corners, pack_triangles(&inline, mirrored))
}

/// Validates `g` ([`validate`]) and packs it into the layout the shaders read. Fails with
/// [`Error::DeviceLimit`], before allocating, where a buffer would exceed `limits`'
/// `max_storage_buffer_binding_size` or `max_buffer_size`, or where ids would not fit 32 bits.
pub fn pack(g: &Geometry, limits: &wgpu::Limits) -> Result<Packed> {
    validate(g)?;
    if g.positions.len() as u64 > u32::MAX as u64 || g.triangles.len() as u64 >= u32::MAX as u64 {
        return Err(Error::DeviceLimit(format!(
            "{} vertices / {} triangles: ids are 32-bit",
            g.positions.len(),
            g.triangles.len()
        )));
    }
    let vb = (g.positions.len().max(1) as u64) * VERTEX_BYTES;
    let tb = (g.triangles.len().max(1) as u64) * TRIANGLE_BYTES;
    let max = binding_max(limits);
    for (what, bytes) in [("vertex", vb), ("triangle", tb)] {
        if bytes > max {
            return Err(Error::DeviceLimit(format!(
                "the {what} buffer needs {bytes} bytes, but the device allows {max} per storage binding \
                 ({} vertices, {} triangles)",
                g.positions.len(),
                g.triangles.len()
            )));
        }
    }
    Ok(Packed {
        positions: pack_positions(g),
        triangles: pack_triangles(&g.triangles, &g.mirrored),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{BuildConfig, Bvh};

    /// Every reordered triangle's inline vertices are its own, in index order, and its record
    /// points at them from `first` on, with its flag.
    #[test]
    fn leaf_order_holds_each_triangles_vertices_inline() {
        let mut g = crate::procedural::icosphere(1);
        g.mirrored = (0..g.triangle_count()).map(|i| i % 3 == 0).collect();
        let bvh = Bvh::build(&g, &BuildConfig::default()).unwrap();
        let checked = CheckedBvh::new(&bvh, &g).unwrap();
        let mirrored: Vec<bool> = (bvh.original_ids().iter())
            .map(|&id| g.is_mirrored(id as usize))
            .collect();
        let first = 7;
        let (corners, tris) = pack_leaf_order(&checked, &mirrored, first);
        let n = g.triangle_count();
        assert_eq!(corners.each_ref().map(|c| c.len()), [n; 3]);
        assert_eq!(tris.len(), n);
        for (k, (t, &id)) in tris.iter().zip(bvh.original_ids()).enumerate() {
            let i = 3 * (first + k as u32);
            assert_eq!(*t, [i, i + 1, i + 2, u32::from(g.is_mirrored(id as usize))]);
            for (j, p) in g.triangle(id as usize).iter().enumerate() {
                assert_eq!(
                    corners[j][k],
                    [p.x, p.y, p.z, 1.0],
                    "triangle {k}, vertex {j}"
                );
            }
        }
    }
}
