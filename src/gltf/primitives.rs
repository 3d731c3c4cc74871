//! One glTF primitive → a [`Mesh`]: its POSITION and index accessors read and checked, strips
//! and fans unrolled into triangles. Points and lines are passed over (and counted), after
//! their indices are checked for the primitive-restart value the spec forbids.

use ::gltf::json::{
    self,
    accessor::{ComponentType, Type},
    mesh::{Mode, Semantic},
    validation::Checked,
};
use glam::Vec3;

use super::accessor::{component_size, coordinate, index};
use super::Loader;
use crate::error::Result;
use crate::scene::Mesh;

impl Loader<'_> {
    /// Decodes one primitive; `None` for points and lines. `triangles` and `vertices` are the
    /// scene's totals so far: the primitive's own are computed from its accessor counts and
    /// checked against the limits before anything is decoded.
    pub(super) fn primitive(
        &mut self,
        mi: usize,
        pi: usize,
        triangles: u64,
        vertices: u64,
    ) -> Result<Option<Mesh>> {
        let prim = &self.root.meshes[mi].primitives[pi];
        let here = format!("meshes[{mi}].primitives[{pi}]");
        let mode = match prim.mode {
            Checked::Valid(m) => m,
            Checked::Invalid => return Err(self.bad(format!("{here}: invalid mode"))),
        };
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            if let Some(ia) = prim.indices {
                self.read_indices(ia.value())?;
            }
            self.skipped_modes += 1;
            return Ok(None);
        }
        let pos_acc = prim
            .attributes
            .get(&Checked::Valid(Semantic::Positions))
            .ok_or_else(|| self.bad(format!("{here}: no POSITION attribute")))?
            .value();
        let n_pos = self.accessor(pos_acc)?.count.0;
        let n_corners = match prim.indices {
            Some(ia) => self.accessor(ia.value())?.count.0,
            None => n_pos,
        };
        let n_tris = match mode {
            Mode::Triangles => n_corners / 3,
            _ => n_corners.saturating_sub(2),
        };
        self.within(
            &format!("vertex count with {here}"),
            vertices.saturating_add(n_pos),
            self.limits.max_vertices,
        )?;
        self.within(
            &format!("triangle count with {here}"),
            triangles.saturating_add(n_tris),
            self.limits.max_triangles,
        )?;
        let positions = self.read_positions(pos_acc)?;
        let n = positions.len() as u64;
        let corners: Vec<u32> = match prim.indices {
            Some(ia) => {
                let idx = self.read_indices(ia.value())?;
                if let Some((k, &bad)) = idx.iter().enumerate().find(|(_, &i)| i as u64 >= n) {
                    return Err(self.bad(format!(
                        "{here}: index {bad} (element {k} of accessor {}) is out of range for {n} vertices",
                        ia.value()
                    )));
                }
                idx
            }
            None => {
                if n > u32::MAX as u64 {
                    return Err(self.bad(format!("{here}: more than 2^32 vertices")));
                }
                (0..n as u32).collect()
            }
        };
        let triangles = unroll(mode, &corners);
        if mode == Mode::Triangles && corners.len() % 3 != 0 {
            log::warn!(
                "{}: {here}: {} indices is not a multiple of 3; the last {} are ignored",
                self.name.display(),
                corners.len(),
                corners.len() % 3
            );
        }
        Ok(Some(Mesh {
            gltf_mesh: mi,
            primitive: pi,
            positions,
            triangles,
        }))
    }

    fn read_positions(&mut self, ai: usize) -> Result<Vec<Vec3>> {
        let (acc, ct, here) = self.typed_accessor(ai, "POSITION", Type::Vec3, "VEC3")?;
        if ct == ComponentType::U32 {
            return Err(self.bad(format!("{here}: UNSIGNED_INT positions are not allowed")));
        }
        let norm = acc.normalized;
        let comp = component_size(ct);
        let decode = move |b: &[u8]| {
            Vec3::new(
                coordinate(b, ct, norm),
                coordinate(&b[comp..], ct, norm),
                coordinate(&b[2 * comp..], ct, norm),
            )
        };
        let out = self.read_elements(ai, 3 * comp, decode, Vec3::ZERO)?;
        if let Some((k, v)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(self.bad(format!(
                "{here}: vertex {k} is not finite ({}, {}, {})",
                v.x, v.y, v.z
            )));
        }
        Ok(out)
    }

    fn read_indices(&mut self, ai: usize) -> Result<Vec<u32>> {
        let (_, ct, here) = self.typed_accessor(ai, "indices", Type::Scalar, "SCALAR")?;
        use ComponentType as C;
        if !matches!(ct, C::U8 | C::U16 | C::U32) {
            return Err(self.bad(format!(
                "{here}: componentType must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"
            )));
        }
        let idx = self.read_elements(ai, component_size(ct), move |b| index(b, ct), 0)?;
        // The spec forbids the type's largest value, which graphics APIs may read as a
        // primitive restart: what such a file draws depends on the API.
        let restart = match ct {
            C::U8 => u8::MAX as u32,
            C::U16 => u16::MAX as u32,
            _ => u32::MAX,
        };
        if let Some(k) = idx.iter().position(|&i| i == restart) {
            return Err(self.bad(format!(
                "{here}: element {k} is {restart}, the primitive-restart value, which glTF forbids in indices"
            )));
        }
        Ok(idx)
    }
}

/// Unrolls strips and fans into triangles, as the glTF spec orders their vertices:
/// strip triangle i is (v_i, v_{i+1+i%2}, v_{i+2−i%2}); fan triangle i is (v_{i+1}, v_{i+2}, v_0).
fn unroll(mode: Mode, c: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (0..c.len().saturating_sub(2))
            .map(|i| {
                let odd = i % 2;
                [c[i], c[i + 1 + odd], c[i + 2 - odd]]
            })
            .collect(),
        Mode::TriangleFan => (0..c.len().saturating_sub(2))
            .map(|i| [c[i + 1], c[i + 2], c[0]])
            .collect(),
        _ => Vec::new(),
    }
}

/// The POSITION accessor index of a primitive (for messages; 0 where there is none).
pub(super) fn pos_accessor(mesh: &json::Mesh, pi: usize) -> usize {
    mesh.primitives[pi]
        .attributes
        .get(&Checked::Valid(Semantic::Positions))
        .map_or(0, |a| a.value())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_and_fan_order_follow_the_spec() {
        assert_eq!(
            unroll(Mode::TriangleStrip, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
        assert_eq!(
            unroll(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[1, 2, 0], [2, 3, 0]]
        );
        assert!(unroll(Mode::TriangleStrip, &[0, 1]).is_empty());
    }
}
