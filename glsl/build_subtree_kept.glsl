// build_subtree_kept.glsl: the counting pass's record of each subtree root, which both subtree
// kernels (build_subtree_io.glsl) write and build_subtree_kept.comp reads. cur_node holds
// ST_ENTRY words per root: scratch node and reference offsets, deepest depth, 1 if kept, the
// root's own record in local numbering, as its other nodes' (a leaf's first reference, or the
// split and the children | axis word; ST_NO_ROOT: none made).
#define ST_NO_ROOT 0xFFFFFFFFu
#define ST_ENTRY 8u
// roots a workgroup of build_subtree_kept.comp copies (256 threads: 32 a root)
#define ST_KEPT_ROOTS 8u
// whether root g has a scratch entry (cur_node holds pc.cap_refs words)
bool has_entry(uint g) { return (g + 1u) * ST_ENTRY <= pc.cap_refs; }
// whether the counting pass kept root g's subtree in the scratch area (the write pass copies it)
bool subtree_kept(uint g) { return has_entry(g) && cur_node[g * ST_ENTRY + 3u] == 1u; }

// The subtree pass's placement, once the roots' counts are scanned (scan_refs[r]: the exclusive
// prefix of root r's nodes and leaf references, the totals at st.subtrees): the totals checked
// against the capacities (an overflow: no write pass, the host re-runs larger), the subtrees'
// nodes and references after the levels', and the dispatches of the kept subtrees' copy and of
// the write pass (no workgroups where the counting pass kept them all). One thread:
// build_subtree_end.comp, or the last workgroup of build_subtree_count_fold (build_subtree.glsl).
void subtree_place(uvec2 tot) {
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
