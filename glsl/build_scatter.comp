#version 460
// build_scatter.comp: per reference, copies it to the next level (left, right or both children, at
// its rank among its node's references going that way) or into the output leaf references.
layout(local_size_x = 256) in;
#include "build_common.glsl"
void main() {
    uint i = thread_id();
    if (i >= st.level_refs) return;
    uint node = cur_node[i];
    BuildNode nd = level[node];
    uint tri = cur_tri[i];
    if (leaf_like(nd.axis)) {
        uint dst = nd.out_leaf + (i - nd.first_ref);
        if (dst < pc.cap_leaf_refs) leaf_refs[dst] = tri;
        return;
    }
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    uvec2 rank = scan_refs[i] - scan_refs[nd.first_ref];
    if (side.x) {
        uint dst = nd.out_left + rank.x;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = nd.out_child; }
    }
    if (side.y) {
        uint dst = nd.out_right + rank.y;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = nd.out_child + 1u; }
    }
}
