#version 460
// build_level_end.comp (one thread): advances the counters to the next level from the node scan's
// totals, checks every capacity (an overflow stops the build: all later levels get zero work and the
// host re-runs with larger buffers), and writes the next level's indirect-dispatch arguments.
layout(local_size_x = 1) in;
#include "build_common.glsl"
void main() {
    uint L = st.level_nodes;
    // (a level without nodes has no node scan: the look-back scan writes no total for n = 0)
    uvec4 tot = L > 0u ? scan_nodes[L] : uvec4(0u);
    // the next level's look-back tiles take tickets from here on
    st.scan_base = st.scan_ticket;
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
    st.disp_subtree_scan = dispatch_args((roots + 1023u) / 1024u);
    // bin slots emit handed out: the next level's large nodes
    st.level_large = st.overflow != 0u ? 0u : min(st.large_counter, pc.cap_large);
    st.large_counter = 0u;
    st.group_nodes = st.overflow != 0u ? 0u : st.group_next;
    st.group_next = 0u;
    st.disp_split_wg = dispatch_args(st.group_nodes);
    st.mid_nodes = st.overflow != 0u ? 0u : st.mid_next;
    st.mid_next = 0u;
    st.disp_split_mid = dispatch_args(st.mid_nodes);
    st.disp_refs = dispatch_args((st.level_refs + 255u) / 256u);
    bool any_large = st.level_large > 0u || (pc.flags & BUILD_FLAG_NO_ZERO_SKIP) != 0u;
    st.disp_bin = dispatch_args(any_large ? (st.level_refs + 255u) / 256u : 0u);
    st.disp_refs_scan = dispatch_args((st.level_refs + 1023u) / 1024u);
    st.disp_nodes = dispatch_args((st.level_nodes + 63u) / 64u);
    st.disp_nodes_scan = dispatch_args((st.level_nodes + 1023u) / 1024u);
}
