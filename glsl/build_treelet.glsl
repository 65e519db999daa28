// build_treelet.glsl: the treelet node order, a post-pass over the levels' nodes (after the subtree
// pass): each sibling pair on a level 1 mod 3 (a "top pair") and its descendant pairs two levels
// down (at most 7 pairs, 112 bytes) are written next to each other, so the nodes a ray visits in
// three levels lie in one or two 128-byte lines instead of three far apart (the levels' order puts
// a level's nodes in a row). Only the levels' nodes [0, L) move: the root stays at 0, each band of
// three levels keeps its range (its pairs are exactly its top pairs' clusters), and the subtree
// pass's nodes (>= L, already per subtree) are untouched, as are leaves. The tree is the same up to
// numbering. Passes (record.rs): init (one thread: L, the pair count, the dispatches), the count of
// each top pair's cluster fused into a scan's pass 1 (produce_treelet.glsl; other pairs count 0),
// the scan's rest, write (each top pair's cluster to the scratch, children renumbered), copy (back).
// Scratch: the second level buffer (free after the levels; BUILD_TREELET_SCRATCH binds it as
// tree nodes), so a tree whose levels hold more nodes than it has room for keeps the levels'
// order (init sets no pairs). Pair q is nodes 2q + 1 and 2q + 2; its level follows from the levels' node counts.
#ifndef BUILD_TREELET_GLSL
#define BUILD_TREELET_GLSL

// the levels' first nodes (s_level_start[d], d < 64; s_level_start[64] = L) in shared memory
shared uint s_level_start[65];

void treelet_levels() {
    if (gl_LocalInvocationID.x == 0u) {
        uint a = 0u;
        for (uint d = 0u; d < 64u; ++d) {
            s_level_start[d] = a;
            a += st.level_stats[d].x;
        }
        s_level_start[64] = a;
    }
    barrier();
}

// the level of node c (1 <= c < L): the last d whose first node is at most c
uint treelet_level(uint c) {
    uint lo = 0u, hi = 63u;
    while (lo < hi) {
        uint mid = (lo + hi + 1u) >> 1;
        if (s_level_start[mid] <= c) lo = mid; else hi = mid - 1u;
    }
    return lo;
}

// the pair of an interior node's children if they are levels' nodes, else BUILD_NONE (a leaf, or a
// subtree root's children past the levels)
uint treelet_child_pair(KdNode n) {
    if ((n.b & 3u) == KD_LEAF) return BUILD_NONE;
    uint below = n.b >> 2;
    return below < st.treelet_level_nodes ? (below - 1u) >> 1 : BUILD_NONE;
}

// Top pair p's cluster: its pairs in breadth-first order (pairs[0] = p), their count, how many of
// them are p and its child pairs (`upper`: the pairs whose children are in the cluster), and for
// each of those pairs' two nodes the slot of its child pair (BUILD_NONE: a leaf, or children past
// the levels).
uint treelet_cluster(uint p, out uint pairs[7], out uint upper, out uint child_slot[6]) {
    uint n = 1u;
    pairs[0] = p;
    upper = 1u;
    for (uint s = 0u; s < 3u; ++s) {
        for (uint k = 0u; k < 2u; ++k) {
            child_slot[2u * s + k] = BUILD_NONE;
            if (s >= upper) continue;
            uint q = treelet_child_pair(tree_nodes[2u * pairs[s] + 1u + k]);
            if (q == BUILD_NONE) continue;
            child_slot[2u * s + k] = n;
            pairs[n] = q;
            ++n;
        }
        // (after the top pair: its child pairs are the upper ones, their children the last level)
        if (s == 0u) upper = n;
    }
    return n;
}

// whether pair p (nodes 2p + 1, 2p + 2) is a top pair: on a level 1 mod 3
bool treelet_top(uint p) {
    return p < st.treelet_pairs && treelet_level(2u * p + 1u) % 3u == 1u;
}
#endif
