#version 460
// build_subtree_end.comp (one thread): between build_subtree's passes - the scanned totals of the
// subtrees' nodes and leaf references, checked against the capacities (an overflow: no write pass,
// the host re-runs larger); the subtrees' nodes and references go after the levels'.
layout(local_size_x = 1) in;
#include "build_common.glsl"
void main() {
    // (no roots, no scan workgroups: nothing wrote the total)
    uvec2 tot = st.subtrees > 0u ? scan_refs[st.subtrees] : uvec2(0u);
    if (st.overflow == 0u) {
        uint ov = 0u;
        if (st.total_nodes + tot.x > pc.cap_nodes) ov |= BUILD_OVF_NODES;
        if (st.leaf_refs + tot.y > pc.cap_leaf_refs) ov |= BUILD_OVF_LEAF_REFS;
        st.overflow |= ov;
        st.subtree_node_base = st.total_nodes;
        st.subtree_ref_base = st.leaf_refs;
        if (ov == 0u) {
            st.total_nodes += tot.x;
            st.leaf_refs += tot.y;
        }
    }
    if (st.overflow != 0u) st.disp_subtree = dispatch_args(0u);
}
