#version 460
// build_scatter.comp: per reference, copies it to the next level (left, right or both children, at
// its rank among its node's references going that way) or into the output leaf references. The
// destinations come from the node and reference scans (the same sums build_emit places the
// children by), so it runs concurrently with build_emit.
layout(local_size_x = 256) in;
#include "build_common.glsl"
void main() {
    uint i = thread_id();
    if (i >= st.level_refs) return;
    uint node = cur_node[i];
    BuildNode nd = level[node];
    uvec4 s = scan_nodes[node];
    uint tri = cur_tri[i];
    if (leaf_like(nd.axis)) {
        uint dst = st.leaf_refs + s.y + (i - nd.first_ref);
        if (dst < pc.cap_leaf_refs) tree_refs[dst] = tri;
        return;
    }
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    uvec2 first = scan_refs[nd.first_ref];
    uvec2 rank = scan_refs[i] - first;
    // the below child's refs start at s.z, the above child's after them; children s.x and s.x + 1
    if (side.x) {
        uint dst = s.z + rank.x;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = s.x; }
    }
    if (side.y) {
        uint below = scan_refs[nd.first_ref + nd.ref_count].x - first.x;
        uint dst = s.z + below + rank.y;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = s.x + 1u; }
    }
}
