#version 460
// build_finish.comp (one thread): the tree header, so the ray cast reads the GPU-built tree directly.
layout(local_size_x = 1) in;
#include "build_common.glsl"
void main() {
    KdHeader h;
    if (st.valid_tris == 0u) {
        h.bmin = vec4(0.0);
        h.bmax = vec4(0.0);
    } else {
        h.bmin = vec4(o2f(st.root_min.x), o2f(st.root_min.y), o2f(st.root_min.z), 0.0);
        h.bmax = vec4(o2f(st.root_max.x), o2f(st.root_max.y), o2f(st.root_max.z), 0.0);
    }
    h.node_count = st.total_nodes;
    h.ref_count = st.leaf_refs;
    h.tri_count = pc.tri_count;
    h.max_depth = max(st.depth, st.subtree_depth);
    tree_header = h;
    // nodes left for a level that was not recorded (the build paused: build_level_end.glsl): the
    // tree is unfinished, the host continues it (at the depth cap every node is a leaf)
    if (st.level_nodes > 0u || st.paused_nodes > 0u) st.overflow |= BUILD_OVF_LEVELS;
}
