#version 460
// scan2_p1_classify.comp: pass 1 of the reference scan fused with the classification - per
// reference, which children of its node it goes to (left, right, both, or none for a leaf), by the
// shared `classify` rule, stored as the scan's input and reduced into the block sums.
#define SCAN_WIDTH 2
#define SCAN_DATA scan_refs
#define SCAN_PASS 1
#define SCAN_PRODUCE
#include "scan.glsl"
uvec4 produce(uint i) {
    BuildNode nd = level[cur_node[i]];
    if (leaf_like(nd.axis)) return uvec4(0u);
    uint tri = cur_tri[i];
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    return uvec4(side.x ? 1u : 0u, side.y ? 1u : 0u, 0u, 0u);
}
