//! An [`InstancedLayout`] as a GLB, in the two forms a glTF file can place a mesh many times:
//! one node per placement ([`GlbForm::Nodes`]), or one node per group with
//! EXT_mesh_gpu_instancing's TRANSLATION / ROTATION / SCALE accessors ([`GlbForm::Ext`]).
//!
//! Both put the parent transform on a root node 0 and the placements under it in instance-id
//! order, so the loader walks them in the same order and the two load to the same scene: the
//! same instance ids, world transforms and flattened triangles (tests/cpu/instanced_scenes.rs).
//! An optional camera goes last, as a second root node that draws nothing, so it shifts no
//! instance id.

use glam::DQuat;
use serde_json::{json, Value};

use super::{InstancedLayout, Trs};
use crate::camera::{Camera, Projection};
use crate::lab::glb_writer::GlbWriter;

const EXT: &str = "EXT_mesh_gpu_instancing";

/// How the file places the meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GlbForm {
    /// Node 0 is the parent; placement `k` is node `1 + k`, named `instance k`, with its own
    /// T·R·S and the group's mesh.
    Nodes,
    /// Node 0 is the parent; group `g` is node `1 + g`, named `group g`, drawing its mesh once
    /// per element of its EXT_mesh_gpu_instancing attributes.
    Ext,
}

impl GlbForm {
    /// Lower-case name, for file names and command lines.
    pub fn name(self) -> &'static str {
        match self {
            GlbForm::Nodes => "nodes",
            GlbForm::Ext => "ext",
        }
    }
}

/// A node's T·R·S properties.
fn trs_json(t: &Trs) -> Value {
    json!({ "translation": t.translation, "rotation": t.rotation, "scale": t.scale })
}

/// Merges `b`'s keys into the object `a`.
fn with(mut a: Value, b: Value) -> Value {
    if let (Some(a), Value::Object(b)) = (a.as_object_mut(), b) {
        a.extend(b);
    }
    a
}

/// The glTF camera for `camera`, and its node's transform. `znear` (which glTF requires and
/// the loader does not use) is a thousandth of the layout's size, so it scales with it.
fn camera_json(camera: &Camera, size: f64) -> (Value, Value) {
    let znear = 1e-3 * size.max(f64::MIN_POSITIVE);
    let cam = match camera.projection() {
        Projection::Perspective { fy, .. } => json!({ "type": "perspective", "perspective": {
            "yfov": 2.0 * (0.5 * camera.height() as f64 / fy).atan(),
            "aspectRatio": camera.width() as f64 / camera.height() as f64,
            "znear": znear,
        } }),
        Projection::Orthographic { width, height } => {
            json!({ "type": "orthographic", "orthographic": {
                "xmag": 0.5 * width, "ymag": 0.5 * height, "znear": 0.0, "zfar": 1e3 * size,
            } })
        }
    };
    let c2w = camera.cam_to_world();
    let r = DQuat::from_mat4(&c2w).normalize();
    let node = json!({
        "name": "camera",
        "camera": 0,
        "translation": c2w.w_axis.truncate().as_vec3().to_array(),
        "rotation": [r.x as f32, r.y as f32, r.z as f32, r.w as f32],
    });
    (cam, node)
}

/// The GLB of `layout` in `form`, with `camera` as the file's camera where given.
pub fn write_glb(layout: &InstancedLayout, form: GlbForm, camera: Option<&Camera>) -> Vec<u8> {
    let mut w = GlbWriter::new();
    let meshes: Vec<Value> = (layout.meshes.iter())
        .map(|prims| {
            let prims: Vec<Value> = (prims.iter())
                .map(|p| {
                    let pos: Vec<[f32; 3]> = p.positions.iter().map(|v| v.to_array()).collect();
                    let a = w.positions(&pos);
                    let i = w.indices(&p.triangles);
                    json!({ "attributes": { "POSITION": a }, "indices": i, "mode": 4 })
                })
                .collect();
            json!({ "primitives": prims })
        })
        .collect();
    let mut nodes = vec![Value::Null];
    for (g, group) in layout.groups.iter().enumerate() {
        match form {
            GlbForm::Nodes => {
                for t in &group.locals {
                    let name = format!("instance {}", nodes.len() - 1);
                    let node = json!({ "name": name, "mesh": group.mesh });
                    nodes.push(with(node, trs_json(t)));
                }
            }
            // glTF accessors hold at least one element: an empty group has no node.
            GlbForm::Ext if group.locals.is_empty() => {}
            GlbForm::Ext => {
                let t: Vec<[f32; 3]> = group.locals.iter().map(|l| l.translation).collect();
                let r: Vec<[f32; 4]> = group.locals.iter().map(|l| l.rotation).collect();
                let s: Vec<[f32; 3]> = group.locals.iter().map(|l| l.scale).collect();
                let attributes = json!({
                    "TRANSLATION": w.vec3(&t), "ROTATION": w.vec4(&r), "SCALE": w.vec3(&s),
                });
                nodes.push(json!({
                    "name": format!("group {g}"),
                    "mesh": group.mesh,
                    "extensions": { EXT: { "attributes": attributes } },
                }));
            }
        }
    }
    let children: Vec<usize> = (1..nodes.len()).collect();
    nodes[0] = with(
        json!({ "name": "parent", "children": children }),
        trs_json(&layout.parent),
    );
    let mut roots = vec![0];
    let mut doc = json!({ "scene": 0, "meshes": meshes });
    if let Some(camera) = camera {
        let (cam, node) = camera_json(camera, layout.bounds().diagonal());
        roots.push(nodes.len());
        nodes.push(node);
        doc["cameras"] = json!([cam]);
    }
    doc["nodes"] = Value::Array(nodes);
    doc["scenes"] = json!([{ "nodes": roots }]);
    if form == GlbForm::Ext {
        doc["extensionsUsed"] = json!([EXT]);
        doc["extensionsRequired"] = json!([EXT]);
    }
    w.finish(doc)
}
