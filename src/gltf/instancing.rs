//! EXT_mesh_gpu_instancing: a node that draws its mesh once per element of its TRANSLATION,
//! ROTATION and SCALE accessors. Instance `k`'s transform `T_k·R_k·S_k` applies in the node's
//! local space, so it lands in the world at `node_world · T_k·R_k·S_k`.
//!
//! The extension's attributes are read from the loose JSON (the `gltf` crate does not model
//! it) before the unread parts are pruned; the accessors are decoded like every other, with
//! the component types the extension allows: float, and for ROTATION normalised signed byte
//! and short; TRANSLATION and SCALE also take the (normalised or not) byte and short types
//! that KHR_mesh_quantization adds. The instance count is checked against
//! [`Limits::max_nodes`](super::Limits::max_nodes): an instance costs what a node visit does.

use std::collections::HashMap;
use std::path::Path;

use ::gltf::json::accessor::{ComponentType, Type};
use glam::{DMat4, DQuat, DVec3, DVec4};
use serde_json::Value;

use super::accessor::{component_size, coordinate};
use super::nodes::trs;
use super::{invalid, Loader};
use crate::error::Result;

const EXT: &str = "EXT_mesh_gpu_instancing";

/// The accessors of one instanced node.
#[derive(Clone, Debug, Default)]
pub(super) struct Attributes {
    translation: Option<usize>,
    rotation: Option<usize>,
    scale: Option<usize>,
    /// Every attribute's accessor (custom ones too, like `_ID`): all have the instance count.
    all: Vec<(String, usize)>,
}

/// The instancing attributes of every node that has the extension, by node index.
pub(super) fn attributes(doc: &Value, name: &Path) -> Result<HashMap<usize, Attributes>> {
    let mut out = HashMap::new();
    let Some(nodes) = doc.get("nodes").and_then(Value::as_array) else {
        return Ok(out);
    };
    for (ni, node) in nodes.iter().enumerate() {
        let Some(ext) = node.pointer(&format!("/extensions/{EXT}")) else {
            continue;
        };
        let at = format!("/nodes/{ni}/extensions/{EXT}/attributes");
        let attrs = ext
            .get("attributes")
            .and_then(Value::as_object)
            .filter(|a| !a.is_empty())
            .ok_or_else(|| invalid(name, format!("{at}: must be a non-empty object")))?;
        let mut a = Attributes::default();
        for (key, v) in attrs {
            let ai = v
                .as_u64()
                .ok_or_else(|| invalid(name, format!("{at}/{key}: {v} is not an accessor index")))?
                as usize;
            match key.as_str() {
                "TRANSLATION" => a.translation = Some(ai),
                "ROTATION" => a.rotation = Some(ai),
                "SCALE" => a.scale = Some(ai),
                _ => {}
            }
            a.all.push((key.clone(), ai));
        }
        out.insert(ni, a);
    }
    Ok(out)
}

/// The accessor indices the instancing attributes read.
pub(super) fn accessors(attrs: &HashMap<usize, Attributes>) -> impl Iterator<Item = usize> + '_ {
    attrs
        .values()
        .flat_map(|a| [a.translation, a.rotation, a.scale])
        .flatten()
}

impl Loader<'_> {
    /// The local transforms of node `ni`'s instances; `None` where the node is not instanced.
    pub(super) fn instance_transforms(&mut self, ni: usize) -> Result<Option<Vec<DMat4>>> {
        let Some(a) = self.instancing.get(&ni).cloned() else {
            return Ok(None);
        };
        let here = format!("node {ni}: {EXT}");
        let (first, a0) = &a.all[0];
        let count = self.accessor(*a0)?.count.0;
        for (key, ai) in &a.all {
            let n = self.accessor(*ai)?.count.0;
            if n != count {
                return Err(self.bad(format!(
                    "{here}: {key} (accessor {ai}) has {n} elements, {first} (accessor {a0}) {count}"
                )));
            }
        }
        self.within(
            &format!("{here} instance count"),
            count,
            self.limits.max_nodes,
        )?;
        let n = count as usize;
        let t = match a.translation {
            Some(ai) => self.vectors::<3>(ai, &here, "TRANSLATION")?,
            None => vec![[0.0; 3]; n],
        };
        let r = match a.rotation {
            Some(ai) => self.vectors::<4>(ai, &here, "ROTATION")?,
            None => vec![[0.0, 0.0, 0.0, 1.0]; n],
        };
        let s = match a.scale {
            Some(ai) => self.vectors::<3>(ai, &here, "SCALE")?,
            None => vec![[1.0; 3]; n],
        };
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let m = trs(
                DVec3::from_array(t[k]),
                DQuat::from_vec4(DVec4::from_array(r[k])),
                DVec3::from_array(s[k]),
            );
            if !m.is_finite() {
                return Err(self.bad(format!("{here}: instance {k}'s transform is not finite")));
            }
            out.push(m);
        }
        Ok(Some(out))
    }

    /// `N`-vectors from accessor `ai`, attribute `key` of the extension.
    fn vectors<const N: usize>(
        &mut self,
        ai: usize,
        here: &str,
        key: &str,
    ) -> Result<Vec<[f64; N]>> {
        let (ty, ty_name) = if N == 4 {
            (Type::Vec4, "VEC4")
        } else {
            (Type::Vec3, "VEC3")
        };
        let role = format!("{here} {key}");
        let (acc, ct, msg) = self.typed_accessor(ai, &role, ty, ty_name)?;
        use ComponentType as C;
        let norm = acc.normalized;
        let allowed = match (key, ct) {
            (_, C::F32) => true,
            ("ROTATION", C::I8 | C::I16) => norm,
            ("ROTATION", _) => false,
            (_, C::I8 | C::U8 | C::I16 | C::U16) => true,
            _ => false,
        };
        if !allowed {
            return Err(self.bad(format!(
                "{msg}: component type {ct:?}{} is not allowed for {key}",
                if norm { " (normalized)" } else { "" }
            )));
        }
        let comp = component_size(ct);
        let decode =
            move |b: &[u8]| std::array::from_fn(|i| coordinate(&b[i * comp..], ct, norm) as f64);
        self.read_elements(ai, N * comp, decode, [0.0; N])
    }
}
