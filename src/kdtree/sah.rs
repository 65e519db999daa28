//! SAH cost of any tree, with one set of constants for every builder: interior nodes cost
//! `traversal * A(cell)/A(root)`, leaves `intersect * refs * A(cell)/A(root)`. The empty bonus is a
//! build-time heuristic and is not part of the cost, so trees from different builders compare.
use super::{KdTree, SahCosts};

/// SAH cost of any tree (see the module notes).
pub fn tree_cost(tree: &KdTree, costs: &SahCosts) -> f64 {
    if tree.nodes.is_empty() {
        return 0.0;
    }
    let root = tree.root_bounds();
    let ra = root.area();
    let norm = |a: f64| if ra > 0.0 { a / ra } else { 1.0 };
    let mut total = 0.0;
    let mut stack = vec![(0usize, root)];
    while let Some((i, cell)) = stack.pop() {
        let n = tree.nodes[i];
        if n.is_leaf() {
            total += costs.intersect * n.ref_count() as f64 * norm(cell.area());
        } else {
            total += costs.traversal * norm(cell.area());
            let (lo, hi) = KdTree::child_cells(&cell, n.axis(), n.split());
            let c = n.below_child() as usize;
            stack.push((c, lo));
            stack.push((c + 1, hi));
        }
    }
    total
}
