#version 460
// build_node_counts.comp: per node, what it adds to the next level and the output - (child nodes,
// leaf references, child references) - read off the reference scan; the input of the node scan.
layout(local_size_x = 64) in;
#include "build_common.glsl"
void main() {
    uint j = thread_id();
    if (j >= st.level_nodes) return;
    BuildNode nd = level[j];
    uvec4 v;
    if (nd.axis == BUILD_AXIS_LEAF) {
        v = uvec4(0u, nd.ref_count, 0u, 0u);
    } else {
        uvec2 c = scan_refs[nd.first_ref + nd.ref_count] - scan_refs[nd.first_ref];
        v = uvec4(2u, 0u, c.x + c.y, 0u);
    }
    scan_nodes[j] = v;
}
