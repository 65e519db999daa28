#version 460
// build_subtree_end.comp (one thread): between build_subtree's passes - the scanned totals of the
// subtrees' nodes and leaf references, checked against the capacities (an overflow: no write pass,
// the host re-runs larger); the subtrees' nodes and references go after the levels'; the write
// pass's dispatches: the kept subtrees' copy, and the build again of those not kept (no workgroups
// where the counting pass kept them all).
layout(local_size_x = 1) in;
#include "build_common.glsl"
#include "build_subtree_kept.glsl"
void main() {
    // (no roots, no scan workgroups: nothing wrote the total)
    uvec2 tot = st.subtrees > 0u ? scan_refs[st.subtrees] : uvec2(0u);
    if (st.overflow == 0u) {
        uint ov = 0u;
        if (st.total_nodes + tot.x > pc.cap_nodes) ov |= BUILD_OVF_NODES;
        // (the roots' references, which the write pass reads, stay at the end of tree_refs: the
        // subtrees' leaf references must not reach them; the levels' checks keep the room from
        // wrapping)
        if (tot.y > pc.cap_leaf_refs - st.leaf_refs - st.root_refs) ov |= BUILD_OVF_LEAF_REFS;
        st.overflow |= ov;
        st.subtree_node_base = st.total_nodes;
        st.subtree_ref_base = st.leaf_refs;
        if (ov == 0u) {
            st.total_nodes += tot.x;
            st.leaf_refs += tot.y;
        }
    }
    bool go = st.overflow == 0u;
    st.disp_subtree_kept = dispatch_args(go ? (st.subtrees + ST_KEPT_ROOTS - 1u) / ST_KEPT_ROOTS : 0u);
    st.disp_subtree_rebuild = go && st.subtree_rebuilds > 0u ? st.disp_subtree : dispatch_args(0u);
}
