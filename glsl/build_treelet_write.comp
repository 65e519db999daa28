#version 460
// build_treelet_write.comp: one thread a pair; a top pair writes its cluster (build_treelet.glsl)
// to the scratch at its new place, 1 + 2 x its scanned prefix, each interior node's children
// renumbered: within the cluster, its slot's place; a next band's top pair, that pair's new
// place; past the levels (a subtree root's), unchanged.
layout(local_size_x = 256) in;
#define BUILD_TREELET_SCRATCH
#include "build_common.glsl"
#include "build_treelet.glsl"
void main() {
    treelet_levels();
    uint p = thread_id();
    if (!treelet_top(p)) return;
    uint pairs[7], upper, child_slot[6];
    uint n = treelet_cluster(p, pairs, upper, child_slot);
    uint base = 1u + 2u * scan_refs[p].x;
    for (uint s = 0u; s < n; ++s) {
        for (uint k = 0u; k < 2u; ++k) {
            KdNode nd = tree_nodes[2u * pairs[s] + 1u + k];
            uint q = treelet_child_pair(nd);
            if (q != BUILD_NONE) {
                uint slot = s < upper ? child_slot[2u * s + k] : BUILD_NONE;
                uint below = slot != BUILD_NONE ? base + 2u * slot : 1u + 2u * scan_refs[q].x;
                nd.b = (below << 2) | (nd.b & 3u);
            }
            treelet_scratch[base + 2u * s + k] = uvec2(nd.a, nd.b);
        }
    }
}
