//! Open3D's ids from tuvcast's. tuvcast numbers the triangles of its one flattened scene
//! ([`tuvcast::Scene::geometry`]: instance order, then each mesh's own order); Open3D numbers
//! geometries by `add_*` call and triangles within each. Each `add_*` call appends its
//! instances to the scene, so geometry `g` owns the contiguous triangle-id range
//! `first[g]..first[g + 1]`, and its `primitive_ids` are the offsets within that range.

use tuvcast::ids::SourceIds;
use tuvcast::{Scene, MISS_ID};

/// Per `add_*` call, its first triangle id in the flattened scene, and the total at the end.
#[derive(Clone, Debug)]
pub struct Geometries {
    first: Vec<u64>,
}

impl Default for Geometries {
    fn default() -> Self {
        Geometries { first: vec![0] }
    }
}

/// The ids of a batch of hits, each `u32::MAX` on a miss.
pub struct HitIds {
    pub geometry: Vec<u32>,
    pub primitive: Vec<u32>,
    pub instance: Vec<u32>,
}

impl Geometries {
    /// Records a geometry of `triangles` triangles; returns its id.
    pub fn push(&mut self, triangles: u64) -> u32 {
        let total = *self.first.last().unwrap_or(&0);
        self.first.push(total + triangles);
        (self.first.len() - 2) as u32
    }

    pub fn count(&self) -> usize {
        self.first.len() - 1
    }

    /// (geometry id, triangle within it) of a flattened triangle id; `None` for a miss.
    fn locate(&self, id: u32) -> Option<(u32, u32)> {
        let id = id as u64;
        if id == MISS_ID as u64 || id >= *self.first.last()? {
            return None;
        }
        // The last geometry starting at or before `id` (an empty geometry shares its start
        // with the next one, so take the last of equals).
        let g = self.first.partition_point(|&f| f <= id) - 1;
        Some((g as u32, (id - self.first[g]) as u32))
    }

    /// The Open3D ids of `triangle_ids` (the library's), with the scene's instance ids.
    pub fn hit_ids(&self, scene: &Scene, triangle_ids: &[u32]) -> HitIds {
        let (geometry, primitive) = triangle_ids
            .iter()
            .map(|&id| self.locate(id).unwrap_or((MISS_ID, MISS_ID)))
            .unzip();
        HitIds {
            geometry,
            primitive,
            instance: SourceIds::of(scene, triangle_ids).instance,
        }
    }
}
