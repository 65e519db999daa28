// produce_classify.glsl: the reference scan's input, per reference: which children of its node it
// goes to (left, right, both, or none for a leaf), by the shared `classify` rule. Included after
// scan.glsl or scan_lb.glsl by the two reference-scan kernels.
uvec4 produce(uint i) {
    BuildNode nd = level[cur_node[i]];
    if (leaf_like(nd.axis)) return uvec4(0u);
    uint tri = cur_tri[i];
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    return uvec4(side.x ? 1u : 0u, side.y ? 1u : 0u, 0u, 0u);
}
