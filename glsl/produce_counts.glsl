// produce_counts.glsl: the node scan's input, per node: what it adds to the next level and the
// output (child nodes, leaf references of its leaves, those of its subtree roots, subtree roots),
// from the split decisions alone. (Where a node's children's references start is no node sum:
// the levels keep a node's references contiguous and in node order, and a leaf's add nothing to
// the reference scan, so the start is the reference scan's left + right prefix at the node's
// first reference, `child_refs_start`.) So the node scan needs no finished reference scan: the
// two run side by side. Included after scan.glsl or scan_lb.glsl by the two node-scan kernels.
uvec4 produce(uint j) {
    BuildNode nd = level[j];
    if (nd.axis == BUILD_AXIS_SUBTREE) return uvec4(0u, 0u, nd.ref_count, 1u);
    if (leaf_like(nd.axis)) return uvec4(0u, nd.ref_count, 0u, 0u);
    return uvec4(2u, 0u, 0u, 0u);
}
