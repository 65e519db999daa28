// build_level_end.glsl: the end of a level, run by the build_emit_scatter workgroup that finishes
// last (last_workgroup.glsl: after every other has read the counters it rewrites), so a level
// needs no dispatch and barrier of its own for it: advances the counters to the next level from
// the node scan's totals, checks every capacity (an overflow stops the build: all later levels get
// zero work and the host re-runs with larger buffers), pauses the build before a level the
// submission did not record (the host continues it: record.rs), and writes the next level's
// indirect-dispatch arguments. A level without nodes dispatches no workgroup and runs no
// level_end, which would change nothing there (its counts stay 0, and so do its dispatches).
// (Included after build_common.glsl.)

// `ranked`: a ranked level (build_common.glsl), whose node scan's totals are `rtot` and its
// children's `rnext` (build_emit_scatter's own scan, ranked_input: the next level's references,
// the early roots' references and count, the next level's nodes); not read otherwise.
void level_end(bool ranked, uvec4 rtot, uvec4 rnext) {
    // (every field of `st` read once, up front, into registers: `st` is coherent, so each access
    // is a round trip to the L2; read together they overlap, where reads between the writes
    // below would wait one after another. No other workgroup writes these fields meanwhile: the
    // level's other passes are behind a barrier and this is the dispatch's last workgroup.)
    uint L = st.level_nodes, level_refs = st.level_refs, depth = st.depth, level_large = st.level_large;
    uint group_nodes = st.group_nodes, mid_nodes = st.mid_nodes, total_nodes = st.total_nodes;
    uint leaf_refs = st.leaf_refs, subtrees = st.subtrees, large_counter = st.large_counter;
    uint root_refs = st.root_refs;
    uint group_next = st.group_next, mid_next = st.mid_next, overflow = st.overflow;
    // (a level without nodes has no node scan: the look-back scan writes no total for n = 0)
    uvec4 tot = L > 0u ? (ranked ? rtot : scan_nodes[L]) : uvec4(0u);
    // the next level's references: the reference scan's total (a level without references has
    // no reference scan)
    uint next_level_refs = ranked ? (L > 0u ? rnext.x : 0u) : (level_refs > 0u ? child_refs_start(level_refs) : 0u);
    // the next level's nodes (tot.x, this level's children, the slots of the tree nodes it
    // numbers, less the early roots: build_emit_scatter.glsl's early_roots), the roots this level
    // put on the subtree list (its own and the early ones) and their references
    uvec3 early = ranked && L > 0u ? rnext.wzy : uvec3(tot.x, 0u, 0u);
    uint next_level_nodes = early.x, level_roots = tot.w + early.y, level_root_refs = tot.z + early.z;
    // the next level's look-back tiles take tickets from here on (the ticket and the stall flag
    // live beside the tiles, build_common.glsl)
    uint ticket = LB_TICKET;
    st.scan_ticket = ticket;
    st.scan_base = ticket;
    overflow |= LB_STALL;
    if (depth < 64u && L > 0u) {   // (levels after the last one leave its stats alone)
        st.level_stats[depth] = uvec4(L, level_refs, L - tot.x / 2u, level_large);
        st.level_lists[depth] = uvec4(group_nodes - min(level_large, group_nodes), mid_nodes, level_roots, 0u);
    }
    uint ov = 0u;
    // (a ranked level of more nodes than its scan holds, which the host's rule rules out: emit
    // and scatter did nothing; a re-run with larger capacities ranks no level)
    if (ranked && L > BUILD_RANKED_NODES_MAX) ov |= BUILD_OVF_LEVEL_NODES;
    if (next_level_refs > pc.cap_refs) ov |= BUILD_OVF_REFS;
    if (next_level_nodes > pc.cap_level_nodes) ov |= BUILD_OVF_LEVEL_NODES;
    if (total_nodes + tot.x > pc.cap_nodes) ov |= BUILD_OVF_NODES;
    // (the leaves' references from the start of tree_refs, the subtree roots' from its end; the
    // earlier levels' fit, so `room` does not wrap, and neither do the comparisons)
    uint room = pc.cap_leaf_refs - leaf_refs - root_refs;
    if (tot.y > room || level_root_refs > room - tot.y) ov |= BUILD_OVF_LEAF_REFS;
    if (subtrees + level_roots > pc.cap_subtrees) ov |= BUILD_OVF_SUBTREES;
    // directly dispatched levels: the next level's dispatches cover this much and no more
    // (BuildPush::dir_refs; u32 max where there are no bounds)
    if ((pc.flags & BUILD_FLAG_DIRECT_LEVELS) != 0u) {
        bool lists = pc.dir_lists != 0xFFFFFFFFu;
        bool wide = next_level_refs > pc.dir_refs || next_level_nodes > pc.dir_nodes;
        if (wide || (lists && (group_next > (pc.dir_lists & 0xFFFFu) || mid_next > (pc.dir_lists >> 16u)))) {
            ov |= BUILD_OVF_BOUNDS;
        }
    }
    overflow |= ov;
    bool ok = overflow == 0u;
    // the next level (depth + 1, where it has nodes) not recorded, or recorded without its bin pass
    // where it has large nodes (bin slots emit handed out; Capacities::bin_levels): the build
    // pauses. This level's results stand and the state keeps the next level's counts aside (below),
    // no later pass of this submission gets work (its levels, the subtree pass; subtree_end and
    // finish see the flag), and the host continues from the next level (record.rs, BUILD_FLAG_RESUME)
    bool unbinned = large_counter > 0u && depth + 1u >= pc.bin_levels;
    bool pause = ok && next_level_nodes > 0u && (depth + 1u >= pc.levels_end || unbinned);
    if (pause) overflow |= BUILD_OVF_LEVELS;
    st.overflow = overflow;
    if (ok) {
        total_nodes += tot.x;
        leaf_refs += tot.y;
        root_refs += level_root_refs;
        subtrees += level_roots;
        if (next_level_nodes > 0u) depth += 1u;
        st.total_nodes = total_nodes;
        st.leaf_refs = leaf_refs;
        st.root_refs = root_refs;
        st.subtrees = subtrees;
        st.depth = depth;
    }
    // the next level's counts and lists (bin slots emit handed out: its large nodes); a pause keeps
    // them aside for the continuation (build_level_init.comp) and leaves the live ones 0, as an
    // overflow does, so that the levels recorded after it find no work: those dispatched directly
    // run whatever the state holds
    bool go = ok && !pause;
    uint next_nodes = ok ? next_level_nodes : 0u, next_refs = ok ? next_level_refs : 0u;
    uint next_large = ok ? min(large_counter, pc.cap_large) : 0u;
    uint next_group = ok ? group_next : 0u, next_mid = ok ? mid_next : 0u;
    if (pause) {
        st.paused_nodes = next_nodes;
        st.paused_refs = next_refs;
        st.paused_large = next_large;
        st.paused_group = next_group;
        st.paused_mid = next_mid;
        next_nodes = 0u; next_refs = 0u; next_large = 0u; next_group = 0u; next_mid = 0u;
    }
    st.level_nodes = next_nodes;
    st.level_refs = next_refs;
    // the subtree pass after the last level: one workgroup per root, and the scan over them
    uint roots = go ? subtrees : 0u;
    st.disp_subtree = dispatch_args(roots);
    st.disp_subtree_scan = dispatch_args((roots + SCAN_BLOCK - 1u) / SCAN_BLOCK);
    st.level_large = next_large;
    st.large_counter = 0u;
    st.group_nodes = next_group;
    st.group_next = 0u;
    st.mid_nodes = next_mid;
    st.mid_next = 0u;
    level_dispatches_of(next_nodes, next_refs, next_large, next_group, next_mid);
}
