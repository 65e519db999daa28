//! The CPU reference builder: the quality yardstick for the GPU builder and the sequential baseline
//! for speed. pbrt-v3's KdTreeAccel, with a full SAH sweep over all three axes at every node:
//! sorted bounds events per axis, every distinct event position strictly inside the cell is a
//! candidate. Classification (`classify`): below if min < split, above if max > split, and a
//! triangle lying flat in the split plane goes to both children, where any traversal finds it. A
//! triangle that only touches the plane goes to the side it lies on (no duplication along shared
//! edges of a grid). The sweep counts exactly what the classification does.
//! Leaves where no split beats the leaf cost (with pbrt's three bad refines), nodes of at most
//! `DEFAULT_MAX_LEAF_REFS` references, or at the depth cap.
use super::{default_max_depth, KdNode, KdTree, SahCosts, DEFAULT_MAX_LEAF_REFS};
use crate::scene::{Aabb, Mesh};

#[derive(Clone, Copy, Debug)]
/// Knobs of the CPU reference builder.
pub struct CpuBuildParams {
    /// SAH cost constants.
    pub costs: SahCosts,
    /// None: pbrt's 8 + 1.3 log2(N).
    pub max_depth: Option<u32>,
    /// Nodes with at most this many references always become leaves.
    pub max_leaf_refs: usize,
}

impl Default for CpuBuildParams {
    fn default() -> Self {
        CpuBuildParams { costs: SahCosts::default(), max_depth: None, max_leaf_refs: DEFAULT_MAX_LEAF_REFS as usize }
    }
}

const END: u8 = 0;
const PLANAR: u8 = 1;
const START: u8 = 2;

/// (goes below, goes above) for a triangle with bounds `b` at a split: every builder's rule.
pub fn classify(b: &Aabb, axis: usize, split: f32) -> (bool, bool) {
    let planar = b.min[axis] == split && b.max[axis] == split;
    (b.min[axis] < split || planar, b.max[axis] > split || planar)
}

struct Ctx<'a> {
    p: &'a CpuBuildParams,
    bounds: Vec<Aabb>,
    nodes: Vec<KdNode>,
    refs: Vec<u32>,
    edges: Vec<(f32, u8)>, // (position, END / PLANAR / START)
    depth_reached: u32,
}

/// Builds a tree over the non-degenerate triangles of `mesh` (assumed validated).
pub fn build(mesh: &Mesh, p: &CpuBuildParams) -> KdTree {
    let n = mesh.triangle_count();
    let bounds: Vec<Aabb> = (0..n).map(|i| mesh.tri_bounds(i)).collect();
    let prims: Vec<u32> = (0..n as u32).filter(|&i| !mesh.is_degenerate(i as usize)).collect();
    let mut root = Aabb::EMPTY;
    for &i in &prims {
        root = root.union(&bounds[i as usize]);
    }
    let mut c =
        Ctx { p, bounds, nodes: vec![KdNode::default()], refs: Vec::new(), edges: Vec::new(), depth_reached: 0 };
    let max_depth = p.max_depth.unwrap_or_else(|| default_max_depth(prims.len())).min(super::MAX_DEPTH_LIMIT);
    if prims.is_empty() {
        c.nodes[0] = KdNode::leaf(0, 0);
        return KdTree { bounds: None, nodes: c.nodes, refs: c.refs, tri_count: n as u32, max_depth: 0 };
    }
    c.build_node(0, root, prims, max_depth, 0, 0);
    KdTree { bounds: Some(root), nodes: c.nodes, refs: c.refs, tri_count: n as u32, max_depth: c.depth_reached }
}

impl Ctx<'_> {
    fn make_leaf(&mut self, node: usize, prims: &[u32]) {
        self.nodes[node] = KdNode::leaf(self.refs.len() as u32, prims.len() as u32);
        self.refs.extend_from_slice(prims);
    }

    fn build_node(
        &mut self,
        node: usize,
        cell: Aabb,
        prims: Vec<u32>,
        depth_left: u32,
        depth: u32,
        mut bad_refines: u32,
    ) {
        self.depth_reached = self.depth_reached.max(depth);
        let n = prims.len();
        if n <= self.p.max_leaf_refs || depth_left == 0 {
            self.make_leaf(node, &prims);
            return;
        }
        let costs = self.p.costs;
        let area = cell.area();
        let leaf_cost = costs.intersect * n as f64;
        if area <= 0.0 {
            self.make_leaf(node, &prims);
            return;
        }
        let inv_area = 1.0 / area;
        let ext = cell.extent().as_dvec3();
        let mut best: Option<(f64, usize, f32)> = None;
        // compute the cost of all splits on each axis
        for axis in 0..3 {
            self.edges.clear();
            for &pi in &prims {
                let b = &self.bounds[pi as usize];
                if b.min[axis] == b.max[axis] {
                    self.edges.push((b.min[axis], PLANAR));
                } else {
                    self.edges.push((b.min[axis], START));
                    self.edges.push((b.max[axis], END));
                }
            }
            self.edges.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let (o1, o2) = ((axis + 1) % 3, (axis + 2) % 3);
            let (lo, hi) = (cell.min[axis], cell.max[axis]);
            let mut n_below = 0usize; // min < t
            let mut n_above = n; // max >= t (before this group's ends and planars leave)
            let mut i = 0;
            while i < self.edges.len() {
                let t = self.edges[i].0;
                let (mut starts, mut ends, mut planar) = (0usize, 0usize, 0usize);
                while i < self.edges.len() && self.edges[i].0 == t {
                    match self.edges[i].1 {
                        END => ends += 1,
                        PLANAR => planar += 1,
                        _ => starts += 1,
                    }
                    i += 1;
                }
                let nb = n_below + planar;
                let na = n_above - ends;
                if t > lo && t < hi {
                    let below_w = (t - lo) as f64;
                    let above_w = (hi - t) as f64;
                    let cross = ext[o1] * ext[o2];
                    let perim = ext[o1] + ext[o2];
                    let p_below = 2.0 * (cross + below_w * perim) * inv_area;
                    let p_above = 2.0 * (cross + above_w * perim) * inv_area;
                    let eb = if nb == 0 || na == 0 { costs.empty_bonus } else { 0.0 };
                    let cost =
                        costs.traversal + costs.intersect * (1.0 - eb) * (p_below * nb as f64 + p_above * na as f64);
                    if best.is_none_or(|b| cost < b.0) {
                        best = Some((cost, axis, t));
                    }
                }
                n_below += starts + planar;
                n_above -= ends + planar;
            }
        }
        let Some((best_cost, axis, split)) = best else {
            self.make_leaf(node, &prims);
            return;
        };
        if best_cost > leaf_cost {
            bad_refines += 1;
        }
        if (best_cost > 4.0 * leaf_cost && n < 16) || bad_refines >= 3 {
            self.make_leaf(node, &prims);
            return;
        }
        let below: Vec<u32> =
            prims.iter().copied().filter(|&i| classify(&self.bounds[i as usize], axis, split).0).collect();
        let above: Vec<u32> =
            prims.iter().copied().filter(|&i| classify(&self.bounds[i as usize], axis, split).1).collect();
        drop(prims);
        let c = self.nodes.len();
        self.nodes.push(KdNode::default());
        self.nodes.push(KdNode::default());
        self.nodes[node] = KdNode::interior(axis, split, c as u32);
        let (lo_cell, hi_cell) = KdTree::child_cells(&cell, axis, split);
        self.build_node(c, lo_cell, below, depth_left - 1, depth + 1, bad_refines);
        self.build_node(c + 1, hi_cell, above, depth_left - 1, depth + 1, bad_refines);
    }
}
