#version 460
// build_treelet_copy.comp: one thread a pair: the treelet order's nodes from the scratch back into
// the tree (build_treelet.glsl).
layout(local_size_x = 256) in;
#define BUILD_TREELET_SCRATCH
#include "build_common.glsl"
void main() {
    uint p = thread_id();
    if (p >= st.treelet_pairs) return;
    for (uint k = 1u; k <= 2u; ++k) {
        uvec2 n = treelet_scratch[2u * p + k];
        tree_nodes[2u * p + k] = KdNode(n.x, n.y);
    }
}
