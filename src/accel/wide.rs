//! The 4-wide BVH: the binary BVH collapsed into nodes of up to four children whose boxes are
//! quantized to 8 bits a plane, so that one 64-byte node fetch (16 words) tests four boxes
//! where the binary walk fetches 8 words per box, and the walk is about half as deep.
//!
//! # Why quantized, and why that stays exact
//!
//! On Mesa 25 lavapipe every 32-bit word loaded at a varying address costs a per-lane loop,
//! so the words fetched per box set the walk's cost (issue 13, "Why"). Each wide node stores
//! a grid (an origin and a power-of-two step per axis) and each child's box as whole steps on
//! it. The planes are rounded OUTWARD: the dequantized f32 box, computed exactly as the shader
//! computes it (`origin + q · 2^e`: the product is exact, so one rounding, the same whether or
//! not a driver fuses it), is checked here in f64 to contain the child's binary box. The
//! widened slab test ([`super::ray_box`]) is monotone in the box (every step of it rounds
//! monotonically), so a box that contains the binary one is entered wherever the binary one
//! is: the walk visits a superset of the leaves that can hold an accepted hit, and the answers
//! stay bit-identical to the plain list.
//!
//! Scale: the steps are powers of two taken from the node's extent, so a scene scaled by 2^k
//! gets the same grid indices with every exponent moved by k, and the same boxes scaled
//! exactly (tests/gpu/scale_sweep.rs).
//!
//! # The collapse
//!
//! Each wide node takes one binary inner node's subtree: it starts with its two children and
//! replaces the inner child with the largest surface area by its two children until it holds
//! four or only leaves. Leaves keep their triangle ranges, so the leaf order and the inline
//! vertices (`load_tri_verts`) are the binary BVH's; the binary nodes stay uploaded for the
//! stackless continuation (bvh_resume.wgsl). Wide nodes are numbered depth first (a child's
//! index is above its parent's). A lone binary leaf becomes a root with one leaf child.
//!
//! # Layout ([`WideNode`], 64 bytes)
//!
//! | words  | field    | meaning                                                          |
//! |--------|----------|------------------------------------------------------------------|
//! | 0..3   | `origin` | the grid origin (f32 bits): the binary node's box minimum        |
//! | 3      | `exps`   | bytes 0..3: biased exponent of each axis's step; byte 3: children |
//! | 4..7   | `lo`     | per axis, child j's lower plane in byte j                          |
//! | 7..10  | `hi_x`, `hi_yz` | per axis, child j's upper plane in byte j                  |
//! | 10     | `kinds`  | byte j: leaf triangle count (≤ 64), [`WIDE_INNER`] or [`WIDE_EMPTY`] |
//! | 12..16 | `child`  | inner: the wide node's index; leaf: its first reordered triangle |
//!
//! # Safety
//!
//! The shader is created unchecked, so what it reads is only in bounds if the array is. A
//! [`WideBvh`] is only made here, from a [`CheckedBvh`] (whose child indices, leaf ranges and
//! depth are proven against its geometry), and its fields are private: the upload can only be
//! given one this collapse made. [`WideBvh::check`] restates every invariant the shader relies
//! on, and the tests run it on built trees and on corrupted ones (src/accel/wide_check.rs).

use glam::Vec3;

use super::bvh::{Bvh, BvhNode};
use super::config::MAX_LEAF_LIMIT;
use super::validate::CheckedBvh;
pub use crate::layout::WideNode;

/// Children per wide node.
pub const WIDE: usize = 4;
/// `kinds` byte of an inner child.
pub const WIDE_INNER: u32 = 0xFE;
/// `kinds` byte of an unused slot.
pub const WIDE_EMPTY: u32 = 0xFF;
/// The smallest and largest biased exponents of a step: normal f32 steps whose 255 multiple
/// is still finite (2^-126 … 2^119).
const EXP_MIN: i32 = -126;
const EXP_MAX: i32 = 119;

/// One child of a wide node, as the walk sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WideChild {
    /// Wide node `index`.
    Inner(u32),
    /// Reordered triangles `first .. first + count`.
    Leaf { first: u32, count: u32 },
}

/// The 4-wide quantized BVH of one [`CheckedBvh`] (see the [module](self)). Only
/// [`WideBvh::new`] makes one.
#[derive(Clone, Debug, PartialEq)]
pub struct WideBvh {
    nodes: Vec<WideNode>,
    depth: u32,
}

impl WideBvh {
    /// Collapses and quantizes `checked`. `None` where a leaf holds more than
    /// [`MAX_LEAF_LIMIT`] triangles (a tree from parts: the walk's budget assumes at most
    /// that many) or where a box cannot be quantized (coordinates beyond 2^119): the wide
    /// kernel then leaves every ray to the continuation, with the same answers.
    pub fn new(checked: &CheckedBvh<'_>) -> Option<WideBvh> {
        let bvh = checked.bvh();
        let nodes = bvh.nodes();
        if (nodes.iter()).any(|n| n.is_leaf() && n.count as usize > MAX_LEAF_LIMIT) {
            return None;
        }
        let mut out = Collapse {
            bvh,
            wide: Vec::with_capacity(nodes.len() / 3 + 1),
            depth: 0,
        };
        out.node(0, 0)?;
        Some(WideBvh {
            nodes: out.wide,
            depth: out.depth,
        })
    }

    /// The nodes, root first; never empty.
    pub fn nodes(&self) -> &[WideNode] {
        &self.nodes
    }

    /// Longest root-to-leaf path in wide edges (a leaf child of the root is at 1): at most the
    /// binary depth.
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// Bytes of the node array on the GPU.
    pub fn gpu_bytes(&self) -> usize {
        std::mem::size_of_val(&self.nodes[..])
    }

    #[cfg(test)]
    pub(super) fn set_depth_for_test(&mut self, depth: u32) {
        self.depth = depth;
    }

    #[cfg(test)]
    pub(super) fn nodes_mut(&mut self) -> &mut Vec<WideNode> {
        &mut self.nodes
    }
}

/// The number of wide nodes [`WideBvh::new`] makes of `nodes` (a well-formed binary tree),
/// without quantizing: one per binary node that the collapse opens as a wide node.
pub fn wide_node_count(nodes: &[BvhNode]) -> usize {
    let mut count = 0;
    let mut todo = vec![0usize];
    while let Some(b) = todo.pop() {
        count += 1;
        let inner = gather(nodes, b).into_iter().flatten();
        todo.extend(inner.filter(|&c| !nodes[c].is_leaf()));
    }
    count
}

/// Child `j` of `n`, or `None` for an unused slot.
pub fn wide_child(n: &WideNode, j: usize) -> Option<WideChild> {
    let kind = (n.kinds >> (8 * j)) & 0xFF;
    match kind {
        WIDE_EMPTY => None,
        WIDE_INNER => Some(WideChild::Inner(n.child[j])),
        count => Some(WideChild::Leaf {
            first: n.child[j],
            count,
        }),
    }
}

/// The step of axis `a` of `n`: 2^(biased exponent − 127), as the shader builds it from the bits.
fn step(n: &WideNode, a: usize) -> f32 {
    f32::from_bits(((n.exps >> (8 * a)) & 0xFF) << 23)
}

fn byte(word: u32, j: usize) -> f32 {
    ((word >> (8 * j)) & 0xFF) as f32
}

/// Child `j`'s dequantized box, in f32 exactly as the shader computes it (`wide_box`).
pub fn wide_box(n: &WideNode, j: usize) -> (Vec3, Vec3) {
    let his = [n.hi_x, n.hi_yz[0], n.hi_yz[1]];
    let (mut lo, mut hi) = (Vec3::ZERO, Vec3::ZERO);
    for a in 0..3 {
        let (o, s) = (f32::from_bits(n.origin[a]), step(n, a));
        lo[a] = o + byte(n.lo[a], j) * s;
        hi[a] = o + byte(his[a], j) * s;
    }
    (lo, hi)
}

/// The collapse's state: the binary tree, the wide nodes so far, the deepest leaf seen.
struct Collapse<'a> {
    bvh: &'a Bvh,
    wide: Vec<WideNode>,
    depth: u32,
}

impl Collapse<'_> {
    /// Emits the wide node of binary node `b` (at wide depth `d`) and, depth first, those of
    /// its inner children; returns its index. `None` where a box cannot be quantized.
    fn node(&mut self, b: usize, d: u32) -> Option<u32> {
        let bvh = self.bvh;
        let nodes = bvh.nodes();
        let children = gather(nodes, b);
        let at = self.wide.len();
        self.wide.push(WideNode::default());
        let mut n = quantize(&nodes[b], &children.map(|c| c.map(|c| &nodes[c])))?;
        n.kinds = 0;
        let mut count = 0;
        for (j, c) in children.iter().enumerate() {
            let (kind, index) = match *c {
                None => (WIDE_EMPTY, 0),
                Some(c) if nodes[c].is_leaf() => {
                    self.depth = self.depth.max(d + 1);
                    (nodes[c].count, nodes[c].index)
                }
                Some(c) => (WIDE_INNER, self.node(c, d + 1)?),
            };
            count += u32::from(c.is_some());
            n.kinds |= kind << (8 * j);
            n.child[j] = index;
        }
        n.exps |= count << 24;
        self.wide[at] = n;
        Some(at as u32)
    }
}

/// The binary nodes that wide node `b` takes as its children: `b` itself where it is a leaf
/// (the lone root), else its children with the largest inner one opened until there are four.
fn gather(nodes: &[BvhNode], b: usize) -> [Option<usize>; WIDE] {
    let mut c: Vec<usize> = if nodes[b].is_leaf() {
        vec![b]
    } else {
        vec![b + 1, nodes[b].index as usize]
    };
    while c.len() < WIDE {
        let widest = (c.iter().enumerate())
            .filter(|(_, &i)| !nodes[i].is_leaf())
            .max_by(|(_, &x), (_, &y)| area(&nodes[x]).total_cmp(&area(&nodes[y])));
        let Some((k, &i)) = widest else { break };
        c.splice(k..=k, [i + 1, nodes[i].index as usize]);
    }
    let mut out = [None; WIDE];
    for (o, i) in out.iter_mut().zip(c) {
        *o = Some(i);
    }
    out
}

/// Half the surface area of a node's box (f64: no overflow for boxes near f32's range).
fn area(n: &BvhNode) -> f64 {
    let e = (n.max() - n.min()).as_dvec3();
    e.x * e.y + e.y * e.z + e.z * e.x
}

/// The grid of `parent`'s box and `children`'s planes on it, rounded outward and checked in
/// f64 (`origin`, `exps` and the planes; `kinds` and `child` are the caller's).
fn quantize(parent: &BvhNode, children: &[Option<&BvhNode>; WIDE]) -> Option<WideNode> {
    let mut n = WideNode::default();
    let mut his = [0u32; 3];
    for (a, his_a) in his.iter_mut().enumerate() {
        let (o, top) = (parent.aabb_min[a], parent.aabb_max[a]);
        n.origin[a] = o.to_bits();
        let extent = top as f64 - o as f64;
        // The smallest step whose 255 multiples span the extent (rounding may need one more).
        let e0 = if extent > 0.0 {
            ((extent / 255.0).log2().ceil() as i32).clamp(EXP_MIN, EXP_MAX)
        } else {
            EXP_MIN
        };
        let (e, planes) = (e0..=(e0 + 2).min(EXP_MAX))
            .find_map(|e| axis_planes(o, e, children, a).map(|p| (e, p)))?;
        n.exps |= ((e + 127) as u32) << (8 * a);
        for (j, (lo, hi)) in planes.iter().enumerate() {
            n.lo[a] |= lo << (8 * j);
            *his_a |= hi << (8 * j);
        }
    }
    n.hi_x = his[0];
    n.hi_yz = [his[1], his[2]];
    Some(n)
}

/// Children's (lo, hi) planes on axis `a` of the grid `o + q · 2^e`, rounded outward; `None`
/// where 255 steps do not reach a child's upper bound. An unused slot gets (0, 0).
fn axis_planes(
    o: f32,
    e: i32,
    children: &[Option<&BvhNode>; WIDE],
    a: usize,
) -> Option<[(u32, u32); WIDE]> {
    let s = f32::from_bits(((e + 127) as u32) << 23);
    // The shader's value of plane q: one rounding of an exact sum.
    let deq = |q: u32| (o + q as f32 * s) as f64;
    let mut out = [(0, 0); WIDE];
    for (p, c) in out.iter_mut().zip(children) {
        let Some(c) = c else { continue };
        let (lo, hi) = (c.aabb_min[a] as f64, c.aabb_max[a] as f64);
        let (o64, s64) = (o as f64, s as f64);
        let mut ql = ((lo - o64) / s64).floor().clamp(0.0, 255.0) as u32;
        while ql > 0 && deq(ql) > lo {
            ql -= 1;
        }
        let mut qh = ((hi - o64) / s64).ceil().clamp(0.0, 255.0) as u32;
        while qh < 255 && deq(qh) < hi {
            qh += 1;
        }
        let (dl, dh) = (deq(ql), deq(qh));
        if !(dl <= lo && dh >= hi && dl.is_finite() && dh.is_finite()) {
            return None;
        }
        *p = (ql, qh);
    }
    Some(out)
}
