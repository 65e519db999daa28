#version 460
// scan4_p1_counts.comp: pass 1 of the node scan fused with the node counts - per node, what it adds
// to the next level and the output (child nodes, leaf references, child references, subtree roots), read off the
// finished reference scan - stored as the scan's input and reduced into the block sums.
#define SCAN_WIDTH 4
#define SCAN_DATA scan_nodes
#define SCAN_PASS 1
#define SCAN_PRODUCE
#include "scan.glsl"
uvec4 produce(uint j) {
    BuildNode nd = level[j];
    if (leaf_like(nd.axis)) return uvec4(0u, nd.ref_count, 0u, nd.axis == BUILD_AXIS_SUBTREE ? 1u : 0u);
    uvec2 c = scan_refs[nd.first_ref + nd.ref_count] - scan_refs[nd.first_ref];
    return uvec4(2u, 0u, c.x + c.y, 0u);
}
