//! The scene walk: the chosen scene's node hierarchy, depth-first, into instances of decoded
//! primitives and placed cameras. Its order defines triangle ids.

use std::collections::HashMap;

use ::gltf::json;
use glam::{DMat4, DQuat, DVec3, Vec3};

use super::{primitives::pos_accessor, Loader};
use crate::error::{Error, Result};
use crate::scene::{Instance, Mesh, Scene};

/// The parts of the [`Scene`] the walk builds.
#[derive(Default)]
struct Parts {
    meshes: Vec<Mesh>,
    instances: Vec<Instance>,
    cameras: Vec<crate::scene::SceneCamera>,
}

/// What the walk has built so far.
#[derive(Default)]
struct Walk {
    out: Parts,
    /// Index into `out.meshes` of each (glTF mesh, primitive) decoded so far, so that a mesh
    /// several nodes draw is decoded once.
    mesh_ids: HashMap<(usize, usize), usize>,
    /// Triangles and vertices decoded so far, each mesh once.
    triangles: u64,
    vertices: u64,
    /// Triangles drawn so far, counting instances.
    drawn: u64,
    /// Set before each placement: its first primitive starts a new instance id (a node
    /// reached twice in a row along two paths is two instances).
    new_placement: bool,
}

impl Loader<'_> {
    pub(super) fn scene(&mut self, choice: Option<usize>) -> Result<Scene> {
        let root = self.root;
        self.within("node count", root.nodes.len() as u64, self.limits.max_nodes)?;
        let index = match choice.or(root.scene.map(|s| s.value())) {
            Some(i) => i,
            None if root.scenes.is_empty() => {
                log::warn!(
                    "{}: the file has no scenes; nothing is drawn",
                    self.name.display()
                );
                return Ok(Scene::default());
            }
            None => 0,
        };
        let scene = root.scenes.get(index).ok_or_else(|| {
            Error::NotFound(format!(
                "{}: scene {index} does not exist (the file has {})",
                self.name.display(),
                root.scenes.len()
            ))
        })?;

        let mut walk = Walk::default();
        let mut visits: u64 = 0;
        // Depth-first, pre-order, children in file order: this order defines triangle ids.
        // `on_path` finds cycles; the explicit stack keeps hostile depths off the call stack.
        let mut on_path = vec![false; root.nodes.len()];
        let mut stack: Vec<(usize, DMat4, usize, bool)> = Vec::new();
        for n in scene.nodes.iter().rev() {
            stack.push((n.value(), DMat4::IDENTITY, 0, false));
        }
        while let Some((ni, parent, depth, leaving)) = stack.pop() {
            if leaving {
                on_path[ni] = false;
                continue;
            }
            let node = root
                .nodes
                .get(ni)
                .ok_or_else(|| self.bad(format!("node {ni} does not exist")))?;
            if on_path[ni] {
                return Err(self.bad(format!("node hierarchy has a cycle through node {ni}")));
            }
            visits += 1;
            self.within(
                "node visits (nodes reachable along several paths count each time)",
                visits,
                self.limits.max_nodes,
            )?;
            self.within(
                "node hierarchy depth",
                depth as u64 + 1,
                self.limits.max_depth,
            )?;
            on_path[ni] = true;
            let world = parent * local_transform(node);
            if !world.is_finite() {
                return Err(self.bad(format!("node {ni}: transform is not finite")));
            }
            if let Some(cam) = node.camera {
                let placed = self.camera(cam.value(), ni, node, world)?;
                walk.out.cameras.push(placed);
            }
            if let Some(m) = node.mesh {
                match self.instance_transforms(ni)? {
                    None => self.place_mesh(&mut walk, (ni, None), m.value(), world)?,
                    // EXT_mesh_gpu_instancing: each instance in the node's local space.
                    Some(locals) => {
                        // Instances count as visits, so that a node reached along many paths
                        // cannot multiply its instances past the limit.
                        visits += locals.len() as u64;
                        self.within(
                            "node visits, counting EXT_mesh_gpu_instancing instances",
                            visits,
                            self.limits.max_nodes,
                        )?;
                        for (k, local) in locals.into_iter().enumerate() {
                            self.place_mesh(&mut walk, (ni, Some(k)), m.value(), world * local)?;
                        }
                    }
                }
            }
            stack.push((ni, parent, depth, true));
            if let Some(children) = &node.children {
                for c in children.iter().rev() {
                    stack.push((c.value(), world, depth + 1, false));
                }
            }
        }
        let Parts {
            meshes,
            instances,
            cameras,
        } = walk.out;
        // The walk checked each index as it decoded it; this fails only on a loader bug.
        let names = root.nodes.iter().map(|n| n.name.clone()).collect();
        Scene::new(meshes, instances, cameras)
            .map(|s| s.with_node_names(names).with_source(self.name))
            .map_err(|e| self.bad(e.to_string()))
    }

    /// One instance per triangle primitive of mesh `mi`, drawn by node `ni` (as its
    /// EXT_mesh_gpu_instancing instance `k`, where it has one) at `world`; each primitive
    /// decoded on its first use.
    fn place_mesh(
        &mut self,
        walk: &mut Walk,
        (ni, k): (usize, Option<usize>),
        mi: usize,
        world: DMat4,
    ) -> Result<()> {
        let root = self.root;
        let mesh = root
            .meshes
            .get(mi)
            .ok_or_else(|| self.bad(format!("node {ni}: mesh {mi} does not exist")))?;
        walk.new_placement = true;
        for pi in 0..mesh.primitives.len() {
            let id = match walk.mesh_ids.get(&(mi, pi)) {
                Some(&id) => id,
                None => match self.primitive(mi, pi, walk.triangles, walk.vertices)? {
                    Some(geom) => {
                        walk.triangles += geom.triangles.len() as u64;
                        walk.vertices += geom.positions.len() as u64;
                        walk.out.meshes.push(geom);
                        let id = walk.out.meshes.len() - 1;
                        walk.mesh_ids.insert((mi, pi), id);
                        id
                    }
                    // Points and lines: counted by `primitive`, never placed.
                    None => continue,
                },
            };
            let placed = &walk.out.meshes[id];
            // Each mesh is held once however often it is drawn (`primitive` checked the held
            // counts); the drawn count bounds what the outputs' ids and the flattened form
            // count in (Scene::geometry_within checks the flattened form's own limit).
            walk.drawn += placed.triangles.len() as u64;
            self.within(
                "drawn triangle count (counting instances)",
                walk.drawn,
                self.limits.max_drawn_triangles,
            )?;
            self.check_world_range(placed, ni, world, pos_accessor(mesh, pi))?;
            // One id per (node, instance) pair that draws a triangle primitive.
            let iid = match walk.out.instances.last() {
                Some(last) if !walk.new_placement => last.id,
                Some(last) => last.id + 1,
                None => 0,
            };
            walk.new_placement = false;
            walk.out.instances.push(Instance {
                id: iid,
                node: ni,
                instance: k,
                mesh: id,
                world,
            });
        }
        Ok(())
    }

    /// World-space positions are rounded to f32 by [`Scene::geometry`]; a finite local position
    /// under a huge transform would become ±inf there. Affine maps keep points inside the hull of
    /// the transformed bounding box, so checking its 8 corners covers every vertex.
    fn check_world_range(
        &self,
        mesh: &Mesh,
        ni: usize,
        world: DMat4,
        accessor: usize,
    ) -> Result<()> {
        let Some((lo, hi)) = mesh
            .positions
            .iter()
            .fold(None, |acc: Option<(Vec3, Vec3)>, p| {
                Some(acc.map_or((*p, *p), |(lo, hi)| (lo.min(*p), hi.max(*p))))
            })
        else {
            return Ok(());
        };
        let max = f32::MAX as f64;
        for k in 0..8 {
            let c = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x } as f64,
                if k & 2 == 0 { lo.y } else { hi.y } as f64,
                if k & 4 == 0 { lo.z } else { hi.z } as f64,
            );
            let w = world.transform_point3(c);
            if !w.is_finite() || w.abs().max_element() > max {
                return Err(self.bad(format!(
                    "node {ni}: accessor {accessor} (POSITION) of mesh {} primitive {} is not finite in \
                     world space as f32 (a corner of its bounds maps to {w})",
                    mesh.gltf_mesh, mesh.primitive
                )));
            }
        }
        Ok(())
    }
}

fn local_transform(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let t = node
        .translation
        .map_or(DVec3::ZERO, |t| DVec3::from_array(t.map(f64::from)));
    let r = node
        .rotation
        .map_or(DQuat::IDENTITY, |q| DQuat::from_array(q.0.map(f64::from)));
    let s = node
        .scale
        .map_or(DVec3::ONE, |s| DVec3::from_array(s.map(f64::from)));
    trs(t, r, s)
}

/// `T·R·S`, the glTF order for nodes and for EXT_mesh_gpu_instancing instances.
pub(crate) fn trs(t: DVec3, r: DQuat, s: DVec3) -> DMat4 {
    // Exporters round quaternions (and quantised ones are never exactly unit); an
    // unnormalised one would scale the node.
    let r = if r.length_squared() > 0.0 {
        r.normalize()
    } else {
        DQuat::IDENTITY
    };
    DMat4::from_scale_rotation_translation(s, r, t)
}
