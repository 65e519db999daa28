// build_subtree.glsl: after the levels, one workgroup per subtree root (a node of at most
// BUILD_SUBTREE_MAX references that the levels left as a leaf, see is_subtree) builds the root's
// whole subtree depth-first in shared memory, so the deep, small-node part of the tree costs no
// per-level passes over references. A subtree node is a 64-bit mask over its root's references
// (kept in root order, so a node's references are in the order the levels' stable scatter would
// give them). Its split is the exact sweep of build_split_tiny / build_split_mid - the same
// candidates, numbered the same way, the same costs and the same tie rule - so the tree is the one
// the levels would build, numbered depth-first per subtree.
// As in Zhou et al.'s small-node stage, the root precomputes for each candidate plane (a bound of
// one of its references) the masks of the references `classify` sends below and above it; a
// node's counts for that plane are then two popcounts of its mask with them, and its children's
// masks two ANDs, so only the root pays for counting.
// Two passes make the placement deterministic: SUBTREE_WRITE undefined (build_subtree_count)
// counts each subtree's nodes and leaf references into scan_refs[root]; after their scan and
// build_subtree_end, SUBTREE_WRITE defined (build_subtree_copy) writes at the scanned offsets.
// The counting pass also keeps what it built - nodes in local numbering in shared memory, then
// copied to a scratch area (the levels' reference buffers, free after the last level) - and the
// second pass copies it to the scanned offsets instead of building again; a subtree that does not
// fit (more than ST_OUT_N nodes or ST_OUT_R references, or the scratch is full) is built again.
// Scratch: next_tri holds nodes (2 words each: the KdNode with the child index or first reference
// local to the subtree), next_node leaf references, cur_node 8 words per root (scratch node and
// reference offsets, deepest depth, 1 if kept, the root's split and axis word or ST_NO_ROOT).
#extension GL_KHR_shader_subgroup_arithmetic : require
// the workgroup size is specialization constant 0 (GpuBuildParams::subtree_wg: 32, 64 or 128)
#define ST_WG gl_WorkGroupSize.x
layout(local_size_x_id = 0, local_size_x = 32) in;
#include "build_common.glsl"

#define ST_N BUILD_SUBTREE_MAX
// a depth-first stack holds one pending node per depth below the root, at most MAX_DEPTH_LIMIT
#define ST_STACK KD_STACK_SIZE

shared uint s_tri[ST_N];
shared float s_lo[3][ST_N];       // the root's references' bounds
shared float s_hi[3][ST_N];
// per candidate plane (axis a, side (0: a reference's min, 1: its max), reference r at
// (2a + side) * ST_N + r): the references below it and above it
shared uvec2 s_below[6u * ST_N];
shared uvec2 s_above[6u * ST_N];
shared uint s_list[ST_N];         // the current node's references (root positions), in order
shared uvec2 s_mask[ST_STACK];
shared vec4 s_bmin[ST_STACK];
shared vec4 s_bmax[ST_STACK];
shared uvec4 s_info[ST_STACK];    // depth, bad refines, tree node index, 1 for the root
shared uint s_top;
shared uint s_nodes;              // nodes this subtree added so far
shared uint s_refs;               // leaf references this subtree added so far
shared float s_cost[ST_WG];       // per subgroup: its best candidate
shared uint s_cand[ST_WG];
shared float s_pos[ST_WG];
#define ST_NO_ROOT 0xFFFFFFFFu
#define ST_ENTRY 8u
// whether root g has a scratch entry (cur_node holds pc.cap_refs words)
bool has_entry(uint g) { return (g + 1u) * ST_ENTRY <= pc.cap_refs; }
#define ST_OUT_N 256u
#define ST_OUT_R 512u
#ifndef SUBTREE_WRITE
shared uvec2 s_out_node[ST_OUT_N];   // the subtree's nodes, numbered from 0 (node_base in the write pass)
shared uint s_out_ref[ST_OUT_R];
shared uvec2 s_out_root;             // the root's own record: split bits, axis (ST_NO_ROOT: a leaf)
shared uint s_fit;
shared uvec2 s_scratch;              // where the subtree went in the scratch area
#endif

bool in_mask(uvec2 mask, uint r) { return (((r < 32u ? mask.x : mask.y) >> (r & 31u)) & 1u) != 0u; }
// position of root reference r among the node's references
uint rank_in(uvec2 mask, uint r) {
    return r < 32u ? bitCount(mask.x & ((1u << r) - 1u))
                   : bitCount(mask.x) + bitCount(mask.y & ((1u << (r - 32u)) - 1u));
}
uvec2 first_bits(uint n) {
    uint lo = n >= 32u ? 0xFFFFFFFFu : (1u << n) - 1u;
    uint hi = n >= 64u ? 0xFFFFFFFFu : (n > 32u ? (1u << (n - 32u)) - 1u : 0u);
    return uvec2(lo, hi);
}
uint popcount2(uvec2 m) { return bitCount(m.x) + bitCount(m.y); }

void main() {
    uint g = group_id();
    uint t = gl_LocalInvocationID.x;
    if (g >= st.subtrees) return;
#ifdef SUBTREE_WRITE
    if (st.overflow != 0u) return;
    uvec2 offs = scan_refs[g];   // exclusive prefix over the roots of (nodes, leaf refs)
    uint node_base = st.subtree_node_base + offs.x;
    uint ref_base = st.subtree_ref_base + offs.y;
#endif
    BuildNode root = subtree_roots[g];
#ifdef SUBTREE_WRITE
    // the counting pass kept this subtree: copy it, the children and first references shifted
    // from local numbering to the scanned offsets
    if (has_entry(g) && cur_node[g * ST_ENTRY + 3u] == 1u) {
        uint no = cur_node[g * ST_ENTRY], ro = cur_node[g * ST_ENTRY + 1u];
        uvec2 cnt = scan_refs[g + 1u] - offs;
        for (uint i = t; i < cnt.x; i += ST_WG) {
            uint a = next_tri[2u * (no + i)], b = next_tri[2u * (no + i) + 1u];
            if ((b & 3u) == KD_LEAF) a += ref_base; else b += node_base << 2u;
            tree_nodes[node_base + i] = KdNode(a, b);
        }
        for (uint i = t; i < cnt.y; i += ST_WG) tree_refs[ref_base + i] = next_node[ro + i];
        if (t == 0u) {
            uint axis = cur_node[g * ST_ENTRY + 5u];
            if (axis != ST_NO_ROOT)
                tree_nodes[root.global_index] = KdNode(cur_node[g * ST_ENTRY + 4u], (node_base << 2u) | axis);
            atomicMax(st.subtree_depth, cur_node[g * ST_ENTRY + 2u]);
        }
        return;
    }
#endif
    uint n = min(root.ref_count, ST_N);
    for (uint r = t; r < n; r += ST_WG) {
        uint tri = tree_refs[root.first_ref + r];
        vec3 lo = tri_min(tri), hi = tri_max(tri);
        s_tri[r] = tri;
        for (uint a = 0u; a < 3u; ++a) { s_lo[a][r] = lo[a]; s_hi[a][r] = hi[a]; }
    }
    if (t == 0u) {
        s_top = 1u;
        s_nodes = 0u;
        s_refs = 0u;
        s_mask[0] = first_bits(n);
        s_bmin[0] = root.bmin;
        s_bmax[0] = root.bmax;
        s_info[0] = uvec4(root.depth, root.bad_refines, root.global_index, 1u);
#ifndef SUBTREE_WRITE
        s_fit = 1u;
        s_out_root = uvec2(0u, ST_NO_ROOT);
#endif
    }
    barrier();
    // every candidate plane's below / above masks (the `classify` rule, as the level kernels count)
    for (uint e = t; e < 6u * ST_N; e += ST_WG) {
        uint r = e % ST_N, as_ = e / ST_N, a = as_ >> 1u;
        if (r >= n) continue;
        float x = (as_ & 1u) == 0u ? s_lo[a][r] : s_hi[a][r];
        uvec2 below = uvec2(0u), above = uvec2(0u);
        for (uint q = 0u; q < n; ++q) {
            bvec2 sd = classify(s_lo[a][q], s_hi[a][q], x);
            uint bit = 1u << (q & 31u);
            if (q < 32u) { below.x |= sd.x ? bit : 0u; above.x |= sd.y ? bit : 0u; }
            else { below.y |= sd.x ? bit : 0u; above.y |= sd.y ? bit : 0u; }
        }
        s_below[e] = below;
        s_above[e] = above;
    }
    uint deepest = root.depth;
    barrier();
    for (;;) {
        // A: the node on top of the stack and the list of its references
        uint top = s_top;
        if (top == 0u) break;
        uvec2 mask = s_mask[top - 1u];
        vec3 bmin = s_bmin[top - 1u].xyz, bmax = s_bmax[top - 1u].xyz;
        uvec4 info = s_info[top - 1u];
        uint refs_before = s_refs;
        uint m = popcount2(mask);
        for (uint r = t; r < n; r += ST_WG)
            if (in_mask(mask, r)) s_list[rank_in(mask, r)] = r;
        vec3 ext = max(bmax - bmin, vec3(0.0));
        float area = cell_area(ext);
        bool try_split = worth_splitting_cell(m, info.x, bmin, bmax) && top < ST_STACK;
        deepest = max(deepest, info.x);
        barrier();
        // B: candidate c = a * 2m + 2q + side (q: the node's q-th reference), one per thread in turn
        float best = 3.4e38;
        uint best_c = 0xFFFFFFFFu;
        float best_x = 0.0;
        if (try_split) {
            float inv_area = 1.0 / area;
            for (uint c = t; c < 6u * m; c += ST_WG) {
                uint a = c / (2u * m);
                uint q = (c - a * 2u * m) >> 1u, side_ = c & 1u;
                uint r = s_list[q];
                float x = side_ == 0u ? s_lo[a][r] : s_hi[a][r];
                float lo = bmin[a], hi = bmax[a];
                if (!(x > lo && x < hi)) continue;
                uint e = (2u * a + side_) * ST_N + r;
                uint nb = popcount2(mask & s_below[e]), na = popcount2(mask & s_above[e]);
                float cost = sah(ext, a, lo, hi, x, nb, na, inv_area);
                // a thread's candidates come in increasing order: ties keep the first
                if (cost < best) { best = cost; best_c = c; best_x = x; }
            }
        }
        // the lowest cost, ties to the lowest candidate index: per subgroup, then across them
        float sg_best = subgroupMin(best);
        uint sg_c = subgroupMin(best == sg_best ? best_c : 0xFFFFFFFFu);
        if (best == sg_best && best_c == sg_c && sg_c != 0xFFFFFFFFu) s_pos[gl_SubgroupID] = best_x;
        if (subgroupElect()) { s_cost[gl_SubgroupID] = sg_best; s_cand[gl_SubgroupID] = sg_c; }
        barrier();
        // C: the decision (every thread the same); a leaf's references written
        float wbest = s_cost[0];
        uint wc = s_cand[0];
        float split = s_pos[0];
        for (uint sg = 1u; sg < gl_NumSubgroups; ++sg) {
            if (s_cost[sg] < wbest || (s_cost[sg] == wbest && s_cand[sg] < wc)) {
                wbest = s_cost[sg];
                wc = s_cand[sg];
                split = s_pos[sg];
            }
        }
        uint bad = info.y;
        uint axis = decide_axis(m, bad, try_split, false, wbest, wc);
#ifdef SUBTREE_WRITE
        // (the root's leaf, node and references, is already written by the levels)
        if (axis == BUILD_AXIS_LEAF && info.w == 0u) {
            uint first = ref_base + refs_before;
            for (uint q = t; q < m; q += ST_WG) tree_refs[first + q] = s_tri[s_list[q]];
            if (t == 0u) tree_nodes[info.z] = KdNode(first, (m << 2) | KD_LEAF);
        }
#else
        // the same, kept in local numbering (info.z: the node's index from 0)
        if (axis == BUILD_AXIS_LEAF && info.w == 0u && s_fit != 0u) {
            if (refs_before + m <= ST_OUT_R && info.z < ST_OUT_N) {
                for (uint q = t; q < m; q += ST_WG) s_out_ref[refs_before + q] = s_tri[s_list[q]];
                if (t == 0u) s_out_node[info.z] = uvec2(refs_before, (m << 2) | KD_LEAF);
            } else if (t == 0u) s_fit = 0u;
        }
#endif
        // D: thread 0 pops the node, or replaces it with its children
        if (t == 0u) {
            if (axis == BUILD_AXIS_LEAF) {
                if (info.w == 0u) s_refs = refs_before + m;
                s_top = top - 1u;
            } else {
                uint q = (wc - axis * 2u * m) >> 1u;
                uint e = (2u * axis + (wc & 1u)) * ST_N + s_list[q];
                uint ci = s_nodes;
                s_nodes = ci + 2u;
#ifdef SUBTREE_WRITE
                uint cg = node_base + ci;
                tree_nodes[info.z] = KdNode(floatBitsToUint(split), (cg << 2) | axis);
#else
                uint cg = ci;   // local numbering
                if (info.w == 1u) s_out_root = uvec2(floatBitsToUint(split), axis);
                else if (info.z < ST_OUT_N) s_out_node[info.z] = uvec2(floatBitsToUint(split), (cg << 2) | axis);
                if (ci + 2u > ST_OUT_N) s_fit = 0u;
#endif
                vec3 lo_hi = bmax, hi_lo = bmin;
                lo_hi[axis] = split;
                hi_lo[axis] = split;
                // the above child replaces the node; the below child goes on top (built first)
                s_mask[top - 1u] = mask & s_above[e];
                s_bmin[top - 1u] = vec4(hi_lo, 0.0);
                s_bmax[top - 1u] = vec4(bmax, 0.0);
                s_info[top - 1u] = uvec4(info.x + 1u, bad, cg + 1u, 0u);
                s_mask[top] = mask & s_below[e];
                s_bmin[top] = vec4(bmin, 0.0);
                s_bmax[top] = vec4(lo_hi, 0.0);
                s_info[top] = uvec4(info.x + 1u, bad, cg, 0u);
                s_top = top + 1u;
            }
        }
        barrier();
    }
#ifdef SUBTREE_WRITE
    if (t == 0u) atomicMax(st.subtree_depth, deepest);
#else
    if (t == 0u) scan_refs[g] = uvec2(s_nodes, s_refs);
    // keep the subtree in the scratch area for the write pass (when it fits)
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
    }
    barrier();
    if (s_fit != 0u) {
        uvec2 at = s_scratch;
        for (uint i = t; i < s_nodes; i += ST_WG) {
            next_tri[2u * (at.x + i)] = s_out_node[i].x;
            next_tri[2u * (at.x + i) + 1u] = s_out_node[i].y;
        }
        for (uint i = t; i < s_refs; i += ST_WG) next_node[at.y + i] = s_out_ref[i];
    }
#endif
}
