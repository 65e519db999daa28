#version 460
// build_treelet_init.comp (one thread): the treelet pass's extent (build_treelet.glsl): L, the
// levels' nodes, and (L - 1) / 2 pairs, or none where the build overflowed (it re-runs), the
// scratch (the second level buffer: 8 tree nodes a level node's room) cannot hold L nodes or the
// scan (Buffers::sizes: at least 4 pairs a level node's room) the pairs; the dispatches of its
// scan (1024 pairs a workgroup) and of its write and copy (256).
layout(local_size_x = 1) in;
#include "build_common.glsl"
void main() {
    uint l = (pc.flags & BUILD_FLAG_NO_SUBTREE) != 0u ? st.total_nodes : st.subtree_node_base;
    uint pair_cap = max(pc.cap_refs, 4u * min(pc.cap_level_nodes, 0x3FFFFFFFu));
    bool room = l / 8u < pc.cap_level_nodes && (l - 1u) / 2u < pair_cap;
    uint pairs = (st.overflow == 0u && l > 0u && room) ? (l - 1u) / 2u : 0u;
    st.treelet_level_nodes = l;
    st.treelet_pairs = pairs;
    st.disp_refs_scan = dispatch_args((pairs + SCAN_BLOCK - 1u) / SCAN_BLOCK);
    st.disp_refs = dispatch_args((pairs + 255u) / 256u);
}
