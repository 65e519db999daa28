// build_subtree_io.glsl: what both subtree kernels (build_subtree.glsl for roots of at most
// BUILD_SUBTREE_MAX references, build_subtree_big.glsl for the larger) do around their build: the
// root's references into shared memory, the workgroup's best candidate, the loop-limit probe,
// keeping the counting pass's subtree in the scratch area (build_subtree_kept.comp copies it).
// Included after each kernel's shared arrays (s_tri, s_lo, s_hi, s_nodes, s_refs, s_two and the
// counting pass's s_out_*, s_fit, s_scratch), its ST_WG, its per-invocation globals (g, t, n,
// root; node_base and ref_base in the write pass) and the counting pass's kept_ref(i) (its leaf
// reference i, from s_out_ref).
// Scratch: next_tri holds nodes (2 words each: the KdNode with the child index or first reference
// local to the subtree), next_node leaf references, cur_node each root's record
// (build_subtree_kept.glsl).
#include "build_subtree_kept.glsl"
// per subgroup: its best candidate (sg_best_publish, wg_best; build_subtree's wg_exclusive2 uses
// s_cand as its scratch)
shared float s_cost[ST_WG];
shared uint s_cand[ST_WG];
shared float s_pos[ST_WG];

// A thread's best candidate (cost, index, plane) into its subgroup's entry: the lowest cost, ties
// to the lowest candidate index (every thread calls it; a barrier before wg_best).
void sg_best_publish(float best, uint best_c, float best_x) {
    float sg_best = subgroupMin(best);
    uint sg_c = subgroupMin(best == sg_best ? best_c : 0xFFFFFFFFu);
    if (best == sg_best && best_c == sg_c && sg_c != 0xFFFFFFFFu) s_pos[gl_SubgroupID] = best_x;
    if (subgroupElect()) { s_cost[gl_SubgroupID] = sg_best; s_cand[gl_SubgroupID] = sg_c; }
}
// The workgroup's best over the subgroups' entries, the same rule (every thread the same).
void wg_best(out float wbest, out uint wc, out float split) {
    wbest = s_cost[0];
    wc = s_cand[0];
    split = s_pos[0];
    for (uint sg = 1u; sg < gl_NumSubgroups; ++sg) {
        if (s_cost[sg] < wbest || (s_cost[sg] == wbest && s_cand[sg] < wc)) {
            wbest = s_cost[sg];
            wc = s_cand[sg];
            split = s_pos[sg];
        }
    }
}

// The root's first n references and their bounds into shared memory (every thread calls it; a
// barrier follows in the caller).
void load_root() {
    for (uint r = t; r < n; r += ST_WG) {
        uint tri = tree_refs[root.first_ref + r];
        vec3 lo = tri_min(tri), hi = tri_max(tri);
        s_tri[r] = tri;
        for (uint a = 0u; a < 3u; ++a) { s_lo[a][r] = lo[a]; s_hi[a][r] = hi[a]; }
    }
    if (t == 0u) s_two = 2u;
}

// lavapipe ends an invocation's loops after 65,535 iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS),
// silently: a loop of two (its bound from shared memory, so no compiler unrolls it) that runs
// fewer, or `cut` from the caller, flags BUILD_OVF_SUBTREE_CUT and the host builds again without
// the kernel (BUILD_FLAG_TEST_CUT: every subtree, for the tests).
void flag_loop_cut(bool cut) {
    uint probe = 0u;
    for (uint k = 0u; k < s_two; ++k) probe += 1u;
    cut = cut || probe != 2u;
#ifdef KD_TEST_HOOKS
    cut = cut || (pc.flags & BUILD_FLAG_TEST_CUT) != 0u;
#endif
    if (cut) atomicOr(st.overflow, BUILD_OVF_SUBTREE_CUT);
}

#ifndef SUBTREE_WRITE
// The counting pass's end: the subtree's counts for the scan, and the subtree kept in the scratch
// area for the write pass where it fits (every thread calls it).
void count_and_keep(uint deepest) {
#ifdef SUBTREE_FOLD
    // (by atomics: this variant's last workgroup reads them, build_subtree.glsl's fold_place, and
    // scan_refs is not coherent)
    if (t == 0u) {
        atomicExchange(scan_refs[g].x, s_nodes);
        atomicExchange(scan_refs[g].y, s_refs);
    }
#else
    if (t == 0u) scan_refs[g] = uvec2(s_nodes, s_refs);
#endif
    if (t == 0u) {
        uint keep = 0u;
        uvec2 at = uvec2(0u);
        // (the tests of the fallback keep only every other subtree)
#ifdef KD_TEST_HOOKS
        if ((pc.flags & BUILD_FLAG_TEST_REBUILD) != 0u && (g & 1u) == 1u) s_fit = 0u;
#endif
        if (s_fit != 0u && has_entry(g)) {
            at = uvec2(atomicAdd(st.scratch_nodes, s_nodes), atomicAdd(st.scratch_refs, s_refs));
            keep = at.x + s_nodes <= pc.cap_refs / 2u && at.y + s_refs <= pc.cap_refs ? 1u : 0u;
        }
        if (has_entry(g)) {
            cur_node[g * ST_ENTRY] = at.x;
            cur_node[g * ST_ENTRY + 1u] = at.y;
            cur_node[g * ST_ENTRY + 2u] = deepest;
            cur_node[g * ST_ENTRY + 3u] = keep;
            cur_node[g * ST_ENTRY + 4u] = s_out_root.x;
            cur_node[g * ST_ENTRY + 5u] = s_out_root.y;
        }
        s_scratch = at;
        s_fit = keep;
        // (a subtree not kept is built again by the write pass, which runs only where there is one)
        if (keep == 0u) atomicAdd(st.subtree_rebuilds, 1u);
    }
    barrier();
    if (s_fit != 0u) {
        uvec2 at = s_scratch;
        for (uint i = t; i < s_nodes; i += ST_WG) {
            next_tri[2u * (at.x + i)] = s_out_node[i].x;
            next_tri[2u * (at.x + i) + 1u] = s_out_node[i].y;
        }
        for (uint i = t; i < s_refs; i += ST_WG) next_node[at.y + i] = kept_ref(i);
    }
}
#endif
