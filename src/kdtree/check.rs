//! Tree invariants, checkable on any tree from any builder:
//! * structure (`structure`, O(n)): children exist and come after their parent, leaf ranges and
//!   triangle ids are in range;
//! * every node is reached exactly once from the root;
//! * each split lies inside its cell (so the children partition the parent's cell);
//! * the root cell holds every non-degenerate triangle;
//! * coverage: every non-degenerate triangle that overlaps the interior of a leaf's cell (exact
//!   separating-axis test in f64) is referenced by that leaf; a triangle that meets a cell only on
//!   its boundary (e.g. lies flat in a split plane) must be referenced on a side that holds all of
//!   its points in the cell. Together these mean: every point of a triangle lies in the closed cell
//!   of some leaf that references it, which is what traversal needs. (A triangle that merely touches
//!   a plane along an edge need not be duplicated into the other side.)
//! * depth within the traversal stack;
//! * no stored reference left over (`refs_tile`): the leaves' ranges tile the references.
use super::{KdTree, MAX_DEPTH_LIMIT};
use crate::scene::{Aabb, Mesh};
use glam::DVec3;

/// Counts gathered while checking.
#[derive(Clone, Copy, Debug, Default)]
pub struct CheckReport {
    /// Leaves the checker visited.
    pub leaves_checked: usize,
    /// Triangle/cell overlap tests made.
    pub overlaps_checked: usize,
}

/// What every host-side use of a read-back tree relies on, in O(nodes + refs): interior nodes'
/// children exist and come after them (so every walk ends), leaves' ranges lie inside the
/// references, and every reference names a triangle. Every read-back GPU tree gets it; `check` starts
/// with it.
pub fn structure(t: &KdTree) -> Result<(), String> {
    let (nn, nr) = (t.nodes.len() as u64, t.refs.len() as u64);
    if nn == 0 {
        return Err("no nodes".into());
    }
    for (i, n) in t.nodes.iter().enumerate() {
        if n.is_leaf() {
            let (f, c) = (n.first_ref() as u64, n.ref_count() as u64);
            if f + c > nr {
                return Err(format!("leaf {i} references [{f}, {}) of {nr} references", f + c));
            }
        } else {
            let c = n.below_child() as u64;
            if c <= i as u64 || c + 1 >= nn {
                return Err(format!("interior node {i} has children {c} and {} of {nn} nodes", c + 1));
            }
        }
    }
    if let Some(r) = t.refs.iter().find(|&&r| r >= t.tri_count) {
        return Err(format!("a leaf references triangle {r} of {}", t.tri_count));
    }
    Ok(())
}

/// Whether the leaves' reference ranges tile the tree's references exactly: every stored reference
/// belongs to one leaf (none left behind, as a subtree root the GPU builder's subtree pass split
/// once left its own), and no two leaves share one. O(leaves log leaves).
pub fn refs_tile(t: &KdTree) -> Result<(), String> {
    let mut ranges: Vec<(usize, usize)> = t
        .nodes
        .iter()
        .filter(|n| n.is_leaf() && n.ref_count() > 0)
        .map(|n| (n.first_ref() as usize, n.ref_count() as usize))
        .collect();
    ranges.sort_unstable();
    let mut at = 0;
    for (f, c) in ranges {
        if f != at {
            return Err(format!("references {at}..{f} belong to no leaf (or overlap one): {} stored", t.refs.len()));
        }
        at = f + c;
    }
    if at != t.refs.len() {
        return Err(format!("references {at}..{} belong to no leaf", t.refs.len()));
    }
    Ok(())
}

/// Returns the first violated invariant as a message.
pub fn check(tree: &KdTree, mesh: &Mesh) -> Result<CheckReport, String> {
    structure(tree)?; // (including: at least one node)
    let nn = tree.nodes.len();
    if tree.tri_count as usize != mesh.triangle_count() {
        return Err(format!("tree built for {} triangles, mesh has {}", tree.tri_count, mesh.triangle_count()));
    }
    let valid: Vec<u32> = (0..mesh.triangle_count() as u32).filter(|&i| !mesh.is_degenerate(i as usize)).collect();
    let Some(root) = tree.bounds else {
        if valid.is_empty() {
            return Ok(CheckReport::default());
        }
        return Err("tree has no bounds but the mesh has non-degenerate triangles".into());
    };
    for &t in &valid {
        let b = mesh.tri_bounds(t as usize);
        if !(root.min.cmple(b.min).all() && b.max.cmple(root.max).all()) {
            return Err(format!("triangle {t} lies outside the root cell"));
        }
    }
    let mut seen = vec![false; nn];
    let mut rep = CheckReport::default();
    // (node, cell, depth, triangles overlapping the cell)
    let mut stack = vec![(0usize, root, 0u32, valid)];
    while let Some((i, cell, depth, cand)) = stack.pop() {
        if std::mem::replace(&mut seen[i], true) {
            return Err(format!("node {i} is reached twice"));
        }
        if depth > MAX_DEPTH_LIMIT {
            return Err(format!("depth {depth} exceeds the limit {MAX_DEPTH_LIMIT}"));
        }
        let n = tree.nodes[i];
        if n.is_leaf() {
            // (ranges and triangle ids: `structure`)
            let (f, c) = (n.first_ref() as usize, n.ref_count() as usize);
            let mut mine: Vec<u32> = tree.refs[f..f + c].to_vec();
            mine.sort_unstable();
            if mine.windows(2).any(|w| w[0] == w[1]) {
                return Err(format!("leaf {i} references a triangle twice"));
            }
            rep.leaves_checked += 1;
            for &t in &cand {
                if mine.binary_search(&t).is_err() {
                    return Err(format!(
                        "triangle {t} overlaps the cell of leaf {i} ({:?}..{:?}) but the leaf does not reference it",
                        cell.min, cell.max
                    ));
                }
            }
        } else {
            let (axis, s) = (n.axis(), n.split());
            if !(s >= cell.min[axis] && s <= cell.max[axis]) {
                return Err(format!(
                    "node {i}: split {s} on axis {axis} outside its cell [{}, {}]",
                    cell.min[axis], cell.max[axis]
                ));
            }
            let c = n.below_child() as usize;
            let (lo, hi) = KdTree::child_cells(&cell, axis, s);
            let mut cl = Vec::new();
            let mut ch = Vec::new();
            for &t in &cand {
                rep.overlaps_checked += 2;
                let tri = mesh.tri_f64(t as usize);
                let (ol, oh) = (tri_box_overlap(&lo, &tri, true), tri_box_overlap(&hi, &tri, true));
                let (need_lo, need_hi) = if ol || oh {
                    (ol, oh)
                } else {
                    // only boundary contact: the side(s) that hold all of its points
                    let b = mesh.tri_bounds(t as usize);
                    let (cl_, ch_) = (tri_box_overlap(&lo, &tri, false), tri_box_overlap(&hi, &tri, false));
                    if b.max[axis] <= s {
                        (cl_, false)
                    } else if b.min[axis] >= s {
                        (false, ch_)
                    } else {
                        (cl_, ch_)
                    }
                };
                if need_lo {
                    cl.push(t);
                }
                if need_hi {
                    ch.push(t);
                }
            }
            stack.push((c, lo, depth + 1, cl));
            stack.push((c + 1, hi, depth + 1, ch));
        }
    }
    // (after the walk, so that a leaf missing its triangles is named as such)
    refs_tile(tree)?;
    Ok(rep)
}

/// Separating-axis triangle/box test (Akenine-Moeller) in f64. `open`: against the box's interior
/// (in the dimensions where it has extent), so touching does not count; else the closed box.
/// The three box axes compare the f32 coordinates with the bounds directly (exact). The other ten
/// axes are computed relative to the box centre; there a contact within 1e-12 of the box's size is
/// rounding noise and counts as touching, so the checker never demands a reference for it.
pub fn tri_box_overlap(b: &Aabb, tri: &[DVec3; 3], open: bool) -> bool {
    let (bmin, bmax) = (b.min.as_dvec3(), b.max.as_dvec3());
    for k in 0..3 {
        let lo = tri[0][k].min(tri[1][k]).min(tri[2][k]);
        let hi = tri[0][k].max(tri[1][k]).max(tri[2][k]);
        let separated =
            if open && bmax[k] > bmin[k] { lo >= bmax[k] || hi <= bmin[k] } else { lo > bmax[k] || hi < bmin[k] };
        if separated {
            return false;
        }
    }
    let c = (bmin + bmax) * 0.5;
    let h = (bmax - bmin) * 0.5;
    let scale = h.max_element().max(c.abs().max_element()).max(f64::MIN_POSITIVE);
    let v = [tri[0] - c, tri[1] - c, tri[2] - c];
    let sep = |lo: f64, hi: f64, r: f64, len: f64| {
        let tol = 1e-12 * scale * len;
        if open && r > tol {
            lo >= r - tol || hi <= -r + tol
        } else {
            lo > r + tol || hi < -r - tol
        }
    };
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    // edge cross axes
    for ei in &e {
        for k in 0..3 {
            let mut a = DVec3::ZERO;
            a[k] = 1.0;
            let axis = a.cross(*ei);
            if axis == DVec3::ZERO {
                continue;
            }
            let p = [v[0].dot(axis), v[1].dot(axis), v[2].dot(axis)];
            let r = h.x * axis.x.abs() + h.y * axis.y.abs() + h.z * axis.z.abs();
            let lo = p[0].min(p[1]).min(p[2]);
            let hi = p[0].max(p[1]).max(p[2]);
            if sep(lo, hi, r, axis.length()) {
                return false;
            }
        }
    }
    // triangle plane
    let nrm = e[0].cross(e[1]);
    if nrm != DVec3::ZERO {
        let d = nrm.dot(v[0]);
        let r = h.x * nrm.x.abs() + h.y * nrm.y.abs() + h.z * nrm.z.abs();
        if sep(d, d, r, nrm.length()) {
            return false;
        }
    }
    true
}
