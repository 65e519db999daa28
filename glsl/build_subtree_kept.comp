#version 460
// build_subtree_kept.comp: the subtree pass's write pass for the subtrees its counting pass kept
// (build_subtree_io.glsl's scratch area): each is copied to its scanned offsets, its children and
// first references shifted from local numbering, by a team of KEPT_TEAM threads, ST_KEPT_ROOTS
// roots a workgroup. It holds no shared memory, so an SM runs as many teams as it has threads; the
// write pass of build_subtree.glsl (whose shared memory is sized to build a subtree) then runs
// only where the counting pass left a subtree to build again (build_subtree_end: no workgroups
// where it kept them all). Both take disjoint roots, so they run side by side.
layout(local_size_x = 256) in;
#include "build_common.glsl"
#include "build_subtree_kept.glsl"
#define KEPT_TEAM (256u / ST_KEPT_ROOTS)
// a kept node's record (local numbering) at the subtree's offsets
KdNode shifted(uint a, uint b, uint node_base, uint ref_base) {
    if ((b & 3u) == KD_LEAF) a += ref_base; else b += node_base << 2u;
    return KdNode(a, b);
}
void main() {
    uint g = group_id() * ST_KEPT_ROOTS + gl_LocalInvocationID.x / KEPT_TEAM;
    uint lane = gl_LocalInvocationID.x % KEPT_TEAM;
    if (g >= st.subtrees || st.overflow != 0u || !subtree_kept(g)) return;
    uvec2 offs = scan_refs[g];   // exclusive prefix over the roots of (nodes, leaf refs)
    uint node_base = st.subtree_node_base + offs.x, ref_base = st.subtree_ref_base + offs.y;
    uint no = cur_node[g * ST_ENTRY], ro = cur_node[g * ST_ENTRY + 1u];
    uvec2 cnt = scan_refs[g + 1u] - offs;
    for (uint i = lane; i < cnt.x; i += KEPT_TEAM) {
        uint a = next_tri[2u * (no + i)], b = next_tri[2u * (no + i) + 1u];
        tree_nodes[node_base + i] = shifted(a, b, node_base, ref_base);
    }
    for (uint i = lane; i < cnt.y; i += KEPT_TEAM) tree_refs[ref_base + i] = next_node[ro + i];
    if (lane == 0u) {
        // the root's own record, leaf or not (ST_NO_ROOT: none was made)
        uint b = cur_node[g * ST_ENTRY + 5u];
        if (b != ST_NO_ROOT)
            tree_nodes[subtree_roots[g].global_index] = shifted(cur_node[g * ST_ENTRY + 4u], b, node_base, ref_base);
        atomicMax(st.subtree_depth, cur_node[g * ST_ENTRY + 2u]);
    }
}
