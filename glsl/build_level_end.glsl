// build_level_end.glsl: the end of a level, run by the build_emit_scatter workgroup that finishes
// last (last_workgroup.glsl: after every other has read the counters it rewrites), so a level
// needs no dispatch and barrier of its own for it: advances the counters to the next level from
// the node scan's totals, checks every capacity (an overflow stops the build: all later levels get
// zero work and the host re-runs with larger buffers), and writes the next level's
// indirect-dispatch arguments. A level without nodes dispatches no workgroup and runs no
// level_end, which would change nothing there (its counts stay 0, and so do its dispatches).
// (Included after build_common.glsl.)

void level_end() {
    uint L = st.level_nodes;
    // (a level without nodes has no node scan: the look-back scan writes no total for n = 0)
    uvec4 tot = L > 0u ? scan_nodes[L] : uvec4(0u);
    // the next level's references: the reference scan's total (a level without references has
    // no reference scan)
    tot.z = st.level_refs > 0u ? child_refs_start(st.level_refs) : 0u;
    // the next level's look-back tiles take tickets from here on (the ticket and the stall flag
    // live beside the tiles, build_common.glsl)
    st.scan_ticket = LB_TICKET;
    st.scan_base = st.scan_ticket;
    st.overflow |= LB_STALL;
    if (st.depth < 64u && L > 0u) {   // (levels after the last one leave its stats alone)
        st.level_stats[st.depth] = uvec4(L, st.level_refs, L - tot.x / 2u, st.level_large);
        st.level_lists[st.depth] = uvec4(st.group_nodes - min(st.level_large, st.group_nodes), st.mid_nodes, tot.w, 0u);
    }
    uint ov = 0u;
    if (tot.z > pc.cap_refs) ov |= BUILD_OVF_REFS;
    if (tot.x > pc.cap_level_nodes) ov |= BUILD_OVF_LEVEL_NODES;
    if (st.total_nodes + tot.x > pc.cap_nodes) ov |= BUILD_OVF_NODES;
    if (st.leaf_refs + tot.y > pc.cap_leaf_refs) ov |= BUILD_OVF_LEAF_REFS;
    if (st.subtrees + tot.w > pc.cap_subtrees) ov |= BUILD_OVF_SUBTREES;
    // large nodes (bin slots emit handed out) on a level recorded without its bin pass
    // (Capacities::bin_levels): the host re-runs with every bin pass; the next level is level
    // st.depth + 1 where it has nodes
    if (tot.x > 0u && st.large_counter > 0u && st.depth + 1u >= pc.bin_levels) ov |= BUILD_OVF_LEVELS;
    st.overflow |= ov;
    if (st.overflow != 0u) {
        st.level_nodes = 0u;
        st.level_refs = 0u;
    } else {
        st.total_nodes += tot.x;
        st.leaf_refs += tot.y;
        st.level_nodes = tot.x;
        st.level_refs = tot.z;
        st.subtrees += tot.w;
        if (tot.x > 0u) st.depth += 1u;
    }
    // the subtree pass after the last level: one workgroup per root, and the scan over them
    uint roots = st.overflow != 0u ? 0u : st.subtrees;
    st.disp_subtree = dispatch_args(roots);
    st.disp_subtree_scan = dispatch_args((roots + SCAN_BLOCK - 1u) / SCAN_BLOCK);
    // bin slots emit handed out: the next level's large nodes
    st.level_large = st.overflow != 0u ? 0u : min(st.large_counter, pc.cap_large);
    st.large_counter = 0u;
    st.group_nodes = st.overflow != 0u ? 0u : st.group_next;
    st.group_next = 0u;
    st.mid_nodes = st.overflow != 0u ? 0u : st.mid_next;
    st.mid_next = 0u;
    level_dispatches();
}
