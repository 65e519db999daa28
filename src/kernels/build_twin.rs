//! CPU twins of the GPU builder's passes, written from the same formulas in the same f32 order, so
//! tests can compare every pass with them (tests/build_kernels.rs).
use crate::gpu_types::*;
use crate::kdtree::SahCosts;
use crate::scene::{Aabb, Mesh};

/// The costs the twins and the single-pass harness (`build::passes`) split with: pbrt's, its
/// empty-side bonus included, which the presets no longer take (`SahCosts::default`), so that the
/// split kernels' bonus branch stays tested against the twin.
pub const TWIN_COSTS: SahCosts = SahCosts { traversal: 1.0, intersect: 80.0, empty_bonus: 0.5 };

/// Position of bin plane `k` of `[lo, hi]` (as glsl `bin_plane`).
pub fn bin_plane(lo: f32, hi: f32, k: u32) -> f32 {
    lo + (hi - lo) * (k as f32 / BUILD_TWIN_BINS as f32)
}

fn first_guess(lo: f32, hi: f32, x: f32) -> u32 {
    ((x - lo) / (hi - lo) * BUILD_TWIN_BINS as f32).clamp(0.0, (BUILD_TWIN_BINS - 1) as f32) as u32
}

/// Largest b with plane(b) <= x.
pub fn bin_of_min(lo: f32, hi: f32, x: f32) -> u32 {
    let mut b = first_guess(lo, hi, x);
    while b > 0 && x < bin_plane(lo, hi, b) {
        b -= 1;
    }
    while b < BUILD_TWIN_BINS - 1 && x >= bin_plane(lo, hi, b + 1) {
        b += 1;
    }
    b
}

/// Largest b with plane(b) < x.
pub fn bin_of_max(lo: f32, hi: f32, x: f32) -> u32 {
    let mut b = first_guess(lo, hi, x);
    while b > 0 && x <= bin_plane(lo, hi, b) {
        b -= 1;
    }
    while b < BUILD_TWIN_BINS - 1 && x > bin_plane(lo, hi, b + 1) {
        b += 1;
    }
    b
}

fn f2o(f: f32) -> u32 {
    let u = f.to_bits();
    if u & 0x8000_0000 != 0 {
        !u
    } else {
        u | 0x8000_0000
    }
}

/// The BUILD_BIN_STRIDE counters of one large node, as build_bin.comp leaves them.
pub fn bins(node: &BuildNode, tris: &[u32], bounds: &[Aabb]) -> Vec<u32> {
    let mut out = vec![0u32; BUILD_BIN_STRIDE as usize];
    let b = BUILD_TWIN_BINS as usize;
    for &t in tris {
        let tb = &bounds[t as usize];
        for a in 0..3 {
            let (clo, chi) = (node.bmin[a], node.bmax[a]);
            if !(chi > clo) {
                continue;
            }
            let x0 = tb.min[a].max(clo);
            let x1 = tb.max[a].min(chi);
            let b0 = bin_of_min(clo, chi, x0);
            let b1 = bin_of_max(clo, chi, x1);
            out[(a * 3) * b + b0 as usize] += 1;
            out[(a * 3 + 1) * b + b1 as usize] += 1;
            if x0 == x1 && b0 > 0 && x0 == bin_plane(clo, chi, b0) {
                out[(a * 3 + 2) * b + b0 as usize] += 1;
            }
            let j = 15 * b + a * 2;
            out[j] = out[j].max(!f2o(x0));
            out[j + 1] = out[j + 1].max(f2o(x1));
            let k0 = 9 * b + (a * 2) * b + b0 as usize;
            let k1 = 9 * b + (a * 2 + 1) * b + b1 as usize;
            out[k0] = out[k0].max(!f2o(x0));
            out[k1] = out[k1].max(f2o(x1));
        }
    }
    out
}

/// build_split.comp's decision for one node: (axis or 3, split, bad refines, best cost).
pub struct Decision {
    /// Split axis (0..2), or 3 for a leaf.
    pub axis: u32,
    /// Split position.
    pub split: f32,
    /// pbrt's count of splits on the path that cost more than a leaf.
    pub bad_refines: u32,
    /// SAH cost of the chosen split.
    pub cost: f32,
}

#[allow(clippy::too_many_arguments)] // the shader's argument list, kept alike
fn sah(ext: [f32; 3], a: usize, lo: f32, hi: f32, x: f32, nb: u32, na: u32, inv_area: f32) -> f32 {
    let (o1, o2) = ((a + 1) % 3, (a + 2) % 3);
    let cross = ext[o1] * ext[o2];
    let perim = ext[o1] + ext[o2];
    let pb = 2.0 * (cross + (x - lo) * perim) * inv_area;
    let pa = 2.0 * (cross + (hi - x) * perim) * inv_area;
    // (the harness's push constants carry the same)
    let c = TWIN_COSTS;
    let eb = if nb == 0 || na == 0 { c.empty_bonus as f32 } else { 0.0 };
    c.traversal as f32 + c.intersect as f32 * (1.0 - eb) * (pb * nb as f32 + pa * na as f32)
}

/// Every candidate build_split.comp evaluates for the node, as (candidate index, axis, x, cost).
pub fn candidates(
    node: &BuildNode,
    tris: &[u32],
    bounds: &[Aabb],
    bins: Option<&[u32]>,
) -> Vec<(u32, usize, f32, f32)> {
    let n = node.ref_count;
    let ext = [0, 1, 2].map(|a| (node.bmax[a] - node.bmin[a]).max(0.0));
    let area = 2.0 * (ext[0] * ext[1] + ext[1] * ext[2] + ext[2] * ext[0]);
    let inv_area = 1.0 / area;
    let mut out = Vec::new();
    let b = BUILD_TWIN_BINS as usize;
    if let Some(s) = bins {
        let o2f = |u: u32| f32::from_bits(if u & 0x8000_0000 != 0 { u & 0x7FFF_FFFF } else { !u });
        for c in 0..(3 * (BUILD_TWIN_BINS - 1) + 6 + 6 * BUILD_TWIN_BINS) {
            let (a, x, nb, na);
            if c >= 3 * (BUILD_TWIN_BINS - 1) + 6 {
                let e = c - 3 * (BUILD_TWIN_BINS - 1) - 6;
                a = (e / (2 * BUILD_TWIN_BINS)) as usize;
                let kind = (e / BUILD_TWIN_BINS) & 1;
                let bb = (e % BUILD_TWIN_BINS) as usize;
                let raw = s[9 * b + (a * 2 + kind as usize) * b + bb];
                if raw == 0 {
                    continue;
                }
                x = if kind == 0 { o2f(!raw) } else { o2f(raw) };
                if !(x > node.bmin[a] && x < node.bmax[a]) {
                    continue;
                }
                let split_bin = if kind == 0 { bb } else { bb + 1 };
                nb = s[(a * 3) * b..(a * 3) * b + split_bin].iter().sum::<u32>();
                na = s[(a * 3 + 1) * b + split_bin..(a * 3 + 2) * b].iter().sum::<u32>();
            } else if c < 3 * (BUILD_TWIN_BINS - 1) {
                a = (c / (BUILD_TWIN_BINS - 1)) as usize;
                let k = c % (BUILD_TWIN_BINS - 1) + 1;
                let (lo, hi) = (node.bmin[a], node.bmax[a]);
                if !(hi > lo) {
                    continue;
                }
                x = bin_plane(lo, hi, k);
                if !(x > lo && x < hi) {
                    continue;
                }
                let on = s[(a * 3 + 2) * b + k as usize];
                nb = s[(a * 3) * b..(a * 3) * b + k as usize].iter().sum::<u32>() + on;
                na = s[(a * 3 + 1) * b + k as usize..(a * 3 + 2) * b].iter().sum::<u32>() + on;
            } else {
                let e = c - 3 * (BUILD_TWIN_BINS - 1);
                a = (e / 2) as usize;
                let raw = s[15 * b + a * 2 + (e & 1) as usize];
                if raw == 0 {
                    continue;
                }
                x = if e & 1 == 0 { o2f(!raw) } else { o2f(raw) };
                if !(x > node.bmin[a] && x < node.bmax[a]) {
                    continue;
                }
                (nb, na) = if e & 1 == 0 { (0, n) } else { (n, 0) };
            }
            out.push((c, a, x, sah(ext, a, node.bmin[a], node.bmax[a], x, nb, na, inv_area)));
        }
    } else {
        let m = n.min(BUILD_SMALL) as usize;
        for c in 0..6 * m as u32 {
            let a = (c as usize) / (2 * m);
            let r = (c as usize % (2 * m)) >> 1;
            let tb = &bounds[tris[r] as usize];
            let x = if c & 1 == 0 { tb.min[a] } else { tb.max[a] };
            let (lo, hi) = (node.bmin[a], node.bmax[a]);
            if !(x > lo && x < hi) {
                continue;
            }
            let (mut nb, mut na) = (0, 0);
            for &q in &tris[..m] {
                let (l, h) = crate::kdtree::cpu::classify(&bounds[q as usize], a, x);
                nb += l as u32;
                na += h as u32;
            }
            out.push((c, a, x, sah(ext, a, lo, hi, x, nb, na, inv_area)));
        }
    }
    out
}

/// The split decision for one node, given its references and (large nodes) its bins, with leaves
/// of one reference (the level harness's `max_leaf_refs`).
pub fn decide(node: &BuildNode, tris: &[u32], bounds: &[Aabb], bins: Option<&[u32]>, max_depth: u32) -> Decision {
    let n = node.ref_count;
    let ext = [0, 1, 2].map(|a| (node.bmax[a] - node.bmin[a]).max(0.0));
    let area = 2.0 * (ext[0] * ext[1] + ext[1] * ext[2] + ext[2] * ext[0]);
    let try_split = n > 1 && node.depth < max_depth && area > 0.0;
    let mut d = Decision { axis: 3, split: 0.0, bad_refines: node.bad_refines, cost: f32::MAX };
    if !try_split {
        return d;
    }
    let c = candidates(node, tris, bounds, bins);
    let Some(&(_, a, x, cost)) = c.iter().min_by(|p, q| p.3.total_cmp(&q.3).then(p.0.cmp(&q.0))) else { return d };
    d.cost = cost;
    d.split = x;
    let leaf_cost = TWIN_COSTS.intersect as f32 * n as f32;
    if cost > leaf_cost {
        d.bad_refines += 1;
    }
    let leaf = (cost > 4.0 * leaf_cost && n < 16) || d.bad_refines >= 3;
    if !leaf {
        d.axis = a as u32;
    }
    d
}

/// Triangle bounds as the builder sees them.
pub fn tri_bounds(mesh: &Mesh) -> Vec<Aabb> {
    (0..mesh.triangle_count()).map(|i| mesh.tri_bounds(i)).collect()
}

/// The treelet order (`Tuning::treelets`, glsl/build_treelet.glsl), written independently of the
/// GPU pass: `nodes` as the levels number them (level d's `level_counts[d]` nodes in a row after
/// level d - 1's, the root at 0), of which the first `level_nodes` are the levels'; the same nodes
/// with each top pair (a sibling pair on a level 1 mod 3) and its descendant pairs two levels down
/// placed together, breadth-first, clusters in the order of their top pairs. An error where the
/// nodes are no such tree.
pub fn treelet_order(nodes: &[KdNode], level_counts: &[u32], level_nodes: usize) -> Result<Vec<KdNode>, String> {
    let mut start = vec![0usize];
    for &c in level_counts {
        start.push(start.last().unwrap_or(&0) + c as usize);
    }
    // (the root and whole sibling pairs: an odd count, so every child pair below it is a pair)
    if level_nodes > nodes.len() || level_nodes.is_multiple_of(2) || start.last() != Some(&level_nodes) {
        return Err(format!(
            "{level_nodes} level nodes: not the levels' counts {level_counts:?} or more than the tree's"
        ));
    }
    let level = |c: usize| start.iter().rposition(|&s| s <= c).unwrap_or(0);
    let pairs = level_nodes.saturating_sub(1) / 2;
    // a node's child pair among the levels' nodes
    let child = |n: &KdNode| {
        (!n.is_leaf() && (n.below_child() as usize) < level_nodes)
            .then(|| (n.below_child() as usize).saturating_sub(1) / 2)
    };
    let top: Vec<bool> = (0..pairs).map(|p| level(2 * p + 1) % 3 == 1).collect();
    // each top pair's cluster, breadth-first: the pair, its child pairs, theirs
    let mut clusters = Vec::new();
    for p in (0..pairs).filter(|&p| top[p]) {
        let mut c = vec![p];
        for depth in 0..2 {
            let upper: Vec<usize> = if depth == 0 { vec![p] } else { c[1..].to_vec() };
            for q in upper {
                c.extend((1..=2).filter_map(|k| child(&nodes[2 * q + k])));
            }
        }
        if c.iter().any(|&q| q >= pairs || (q != p && top[q])) {
            return Err(format!("pair {p}'s cluster {c:?} leaves its band of levels"));
        }
        clusters.push(c);
    }
    let mut new_first = vec![usize::MAX; pairs];
    let mut at = 1;
    for c in &clusters {
        new_first[c[0]] = at;
        at += 2 * c.len();
    }
    let mut out = nodes.to_vec();
    for c in &clusters {
        let base = new_first[c[0]];
        for (s, &q) in c.iter().enumerate() {
            for k in 0..2 {
                let mut n = nodes[2 * q + 1 + k];
                if let Some(cq) = child(&n) {
                    // within the cluster: its slot; else a next band's top pair
                    let below = match c.iter().position(|&x| x == cq) {
                        Some(slot) => base + 2 * slot,
                        None if cq < pairs && top[cq] => new_first[cq],
                        None => {
                            return Err(format!(
                                "node {}'s children are neither in its cluster nor a top pair",
                                2 * q + 1 + k
                            ))
                        }
                    };
                    n = KdNode::interior(n.axis(), n.split(), below as u32);
                }
                out[base + 2 * s + k] = n;
            }
        }
    }
    Ok(out)
}
