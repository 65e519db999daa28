// produce_counts.glsl: the node scan's input, per node: what it adds to the next level and the
// output (child nodes, leaf references, child references, subtree roots), read off the finished
// reference scan. Included after scan.glsl or scan_lb.glsl by the two node-scan kernels.
uvec4 produce(uint j) {
    BuildNode nd = level[j];
    if (leaf_like(nd.axis)) return uvec4(0u, nd.ref_count, 0u, nd.axis == BUILD_AXIS_SUBTREE ? 1u : 0u);
    uvec2 c = ref_prefix(nd.first_ref + nd.ref_count) - ref_prefix(nd.first_ref);
    return uvec4(2u, 0u, c.x + c.y, 0u);
}
