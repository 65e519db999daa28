//! The kd-tree: its node format (`KdNode`, mirrored in glsl/common.glsl), the CPU reference builder
//! (`cpu`), the invariant checker (`check`), the SAH cost of any tree (`sah`) and a CPU traversal
//! that mirrors glsl/kdtree_trace.glsl (`traverse`).
//!
//! Layout: nodes in one array, root at 0; an interior node's two children are adjacent (below, above);
//! a leaf names a range of `refs` (triangle ids). Cells are implied by the root box and the splits.
pub mod check;
pub mod cpu;
pub mod sah;
pub mod traverse;

pub use crate::gpu_types::{KdHeader, KdNode};
use crate::scene::Aabb;

/// Cost constants shared by every builder and by `sah::tree_cost`: pbrt-v3's traversal and
/// intersection costs, but no bonus for a split with an empty side (pbrt's 0.5), in every preset and
/// in the CPU reference. The bonus cuts off thin empty slabs around surfaces, and on the GPU each
/// of those cells is another dependent step for every ray that reaches the surface: without it the
/// traces and the builds are faster on every shared scene (BENCHMARKS.md, twenty-fourth session).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SahCosts {
    /// Cost of one traversal step.
    pub traversal: f64,
    /// Cost of one ray/triangle test.
    pub intersect: f64,
    /// SAH discount for a split with an empty side.
    pub empty_bonus: f64,
}

impl Default for SahCosts {
    fn default() -> Self {
        SahCosts { traversal: 1.0, intersect: 80.0, empty_bonus: 0.0 }
    }
}

/// Nodes of at most this many references become leaves, in every preset and in the CPU reference
/// (pbrt splits down to one): on the GPU a leaf's few more triangle tests cost less than the
/// traversal steps and levels they save, so these trees build and trace faster; 16 traced slower
/// again (BENCHMARKS.md, twenty-first session).
pub const DEFAULT_MAX_LEAF_REFS: u32 = 8;

/// The deepest tree the GPU traversal stack can walk, minus a margin.
pub const MAX_DEPTH_LIMIT: u32 = crate::gpu_types::KD_STACK_SIZE - 4;

/// pbrt's depth cap, 8 + 1.3 log2(N), limited by the traversal stack.
pub fn default_max_depth(triangles: usize) -> u32 {
    let d = (8.0 + 1.3 * (triangles.max(1) as f64).log2()).round() as u32;
    d.min(MAX_DEPTH_LIMIT)
}

#[derive(Clone, Debug, Default)]
/// A kd-tree in host memory: root cell, nodes, leaf references.
pub struct KdTree {
    /// Root cell, or None for a tree over no valid triangle.
    pub bounds: Option<Aabb>,
    /// Nodes.
    pub nodes: Vec<KdNode>,
    /// Leaf references.
    pub refs: Vec<u32>,
    /// Triangles in the mesh the tree was built for (including degenerate ones left out).
    pub tri_count: u32,
    /// Maximum depth.
    pub max_depth: u32,
}

/// Shape statistics of a tree.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TreeStats {
    /// Nodes.
    pub nodes: usize,
    /// Number of leaves.
    pub leaves: usize,
    /// Leaves without references.
    pub empty_leaves: usize,
    /// Maximum depth.
    pub max_depth: u32,
    /// Leaf references.
    pub leaf_refs: usize,
}

impl KdTree {
    /// The root cell (a point at the origin for an empty tree).
    pub fn root_bounds(&self) -> Aabb {
        self.bounds.unwrap_or(Aabb { min: glam::Vec3::ZERO, max: glam::Vec3::ZERO })
    }

    /// A KdHeader.
    pub fn header(&self) -> KdHeader {
        let b = self.root_bounds();
        KdHeader {
            bmin: b.min.extend(0.0).into(),
            bmax: b.max.extend(0.0).into(),
            node_count: self.nodes.len() as u32,
            ref_count: self.refs.len() as u32,
            tri_count: self.tri_count,
            max_depth: self.max_depth,
        }
    }

    /// The leaf-ordered triangles the trace reads (glsl/leaf_tris.comp's layout): per leaf
    /// reference, its triangle's three vertices as f32 bits in three 16-byte cells, the triangle id
    /// in the first cell's last word. None for a tree without references, or with one out of range.
    pub fn leaf_triangles(&self, mesh: &crate::scene::Mesh) -> Option<Vec<[u32; 4]>> {
        if self.refs.is_empty() {
            return None;
        }
        let mut out = Vec::with_capacity(self.refs.len() * 3);
        for &r in &self.refs {
            let tri = mesh.indices.get(r as usize)?;
            for (k, &v) in tri.iter().enumerate() {
                let p = mesh.positions.get(v as usize)?;
                out.push([p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), if k == 0 { r } else { 0 }]);
            }
        }
        Some(out)
    }

    /// Each node's leaf box as glsl/leaf_boxes.comp writes it (two 16-byte cells a node: a leaf's
    /// min and max over its triangles' vertices, an empty leaf's (f32::MAX, -f32::MAX), an
    /// interior node's zeros), for the trace's `KD_LEAF_BOXES`; None without references or where
    /// a reference or an index is out of range.
    pub fn leaf_boxes(&self, mesh: &crate::scene::Mesh) -> Option<Vec<[f32; 4]>> {
        if self.refs.is_empty() {
            return None;
        }
        let mut out = Vec::with_capacity(self.nodes.len() * 2);
        for n in &self.nodes {
            if !n.is_leaf() {
                out.extend([[0.0; 4]; 2]);
                continue;
            }
            let (f, c) = (n.first_ref() as usize, n.ref_count() as usize);
            let (mut lo, mut hi) = ([f32::MAX; 3], [-f32::MAX; 3]);
            for &r in self.refs.get(f..f + c)? {
                for &v in mesh.indices.get(r as usize)? {
                    let p = mesh.positions.get(v as usize)?;
                    for k in 0..3 {
                        (lo[k], hi[k]) = (lo[k].min(p[k]), hi[k].max(p[k]));
                    }
                }
            }
            out.extend([[lo[0], lo[1], lo[2], 0.0], [hi[0], hi[1], hi[2], 0.0]]);
        }
        Some(out)
    }

    /// Header followed by nodes: the bytes of the GPU tree buffer.
    pub fn gpu_bytes(&self) -> Vec<u8> {
        let mut v = bytemuck::bytes_of(&self.header()).to_vec();
        v.extend_from_slice(bytemuck::cast_slice(&self.nodes));
        v
    }

    /// A 64-bit FNV-1a hash of the root cell, the nodes and the leaf references: equal digests mean
    /// (but for a collision) the same tree node for node, so runs, devices and builds compare by it.
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |w: u32| {
            for b in w.to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
            }
        };
        if let Some(b) = self.bounds {
            b.min.to_array().iter().chain(&b.max.to_array()).for_each(|c| eat(c.to_bits()));
        }
        self.nodes.iter().for_each(|n| {
            eat(n.a);
            eat(n.b)
        });
        self.refs.iter().for_each(|&r| eat(r));
        h
    }

    /// Shape statistics.
    pub fn stats(&self) -> TreeStats {
        let mut s = TreeStats { nodes: self.nodes.len(), ..Default::default() };
        let mut stack = vec![(0usize, 0u32)];
        while let Some((i, d)) = stack.pop() {
            let Some(n) = self.nodes.get(i) else { continue };
            s.max_depth = s.max_depth.max(d);
            if n.is_leaf() {
                s.leaves += 1;
                s.leaf_refs += n.ref_count() as usize;
                if n.ref_count() == 0 {
                    s.empty_leaves += 1;
                }
            } else {
                let c = n.below_child() as usize;
                stack.push((c, d + 1));
                stack.push((c + 1, d + 1));
            }
        }
        s
    }

    /// The below/above cells of an interior node with cell `b`.
    pub fn child_cells(b: &Aabb, axis: usize, split: f32) -> (Aabb, Aabb) {
        let mut lo = *b;
        let mut hi = *b;
        lo.max[axis] = split;
        hi.min[axis] = split;
        (lo, hi)
    }
}
