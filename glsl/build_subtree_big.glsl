// build_subtree_big.glsl: the subtree pass for roots of BUILD_SUBTREE_MAX + 1 to
// BUILD_SUBTREE_BIG_MAX references (`Tuning::subtree_big`, BUILD_FLAG_SUBTREE_BIG: the levels then
// stop at that size; build_subtree.glsl takes the roots of at most BUILD_SUBTREE_MAX). One
// workgroup a root builds its whole subtree a node at a time from a depth-first stack (the below
// child first, numbered depth-first), as build_subtree's deep order does, and with its rules: the
// exact sweep of build_split_mid (candidates a * 2m + 2q + side, the same costs, ties to the lowest
// index) and pbrt's bad refines, so the tree is the one the levels would build. What differs is
// the representation: a node is a 256-bit mask over its root's references (kept in root order),
// and a candidate's counts are counted over the node's references (6 m^2 classifications a node)
// instead of popcounts against masks the root precomputed (which take 6 N^2 / 4 bytes of shared
// memory: 96 KiB at N = 256).
// The two passes, the scratch it keeps the counting pass's subtree in and the write pass's copy
// are build_subtree.glsl's, in build_subtree_io.glsl (SUBTREE_WRITE undefined: build_subtree_big_count; defined:
// build_subtree_big_copy); a root of at most BUILD_SUBTREE_MAX references is left to it.
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_EXT_control_flow_attributes : require
// the workgroup size is specialization constant 0 (GpuBuildParams::subtree_wg: 32, 64 or 128)
#define ST_WG gl_WorkGroupSize.x
layout(local_size_x_id = 0, local_size_x = 32) in;
#include "build_common.glsl"

#define SB_N BUILD_SUBTREE_BIG_MAX
#define SB_W (SB_N / 32u)
// a depth-first stack holds one pending node per depth below the root, at most MAX_DEPTH_LIMIT
#define SB_STACK KD_STACK_SIZE

shared uint s_tri[SB_N];
shared float s_lo[3][SB_N];       // the root's references' bounds
shared float s_hi[3][SB_N];
shared uint s_list[SB_N];         // the current node's references (root positions), in order
// the stack: per pending node its mask, cell and info (x: depth | bad refines << 16 | 1 << 31 for
// the root; y: tree node index)
shared uint s_mask[SB_STACK][SB_W];
shared uint s_cb[SB_W];           // the current node's children's masks, being classified
shared uint s_ca[SB_W];
shared vec3 s_bmin[SB_STACK];
shared vec3 s_bmax[SB_STACK];
shared uvec2 s_info[SB_STACK];
#define SB_ROOT_BIT 0x80000000u
shared uint s_top;
shared uint s_deepest;
shared uint s_two;                // 2 (the loop-limit probe's bound)
shared uvec4 s_dec;               // the node's decision: axis, split bits, bad refines
shared uint s_nodes;              // nodes this subtree added so far
shared uint s_refs;               // leaf references this subtree added so far
#define SB_OUT_N 512u
#define SB_OUT_R 1024u
#ifndef SUBTREE_WRITE
shared uvec2 s_out_node[SB_OUT_N];   // the subtree's nodes, numbered from 0 (node_base in the write pass)
shared uint s_out_ref[SB_OUT_R];
shared uvec2 s_out_root;             // the root's own record, as s_out_node's (ST_NO_ROOT: none yet)
shared uint s_fit;
shared uvec2 s_scratch;              // where the subtree went in the scratch area
#endif

// what every thread of the workgroup shares about the subtree being built
uint g, t, n;
BuildNode root;
#ifdef SUBTREE_WRITE
uint node_base, ref_base;
#endif
#ifndef SUBTREE_WRITE
uint kept_ref(uint i) { return s_out_ref[i]; }   // (the counting pass's leaf reference i, kept)
#endif
#include "build_subtree_io.glsl"

// The SAH cost of candidate c = a * 2m + 2q + side of the node whose references are s_list[0..m):
// its plane at the q-th reference's min (side 0) or max (side 1) on axis a, in x; 3.4e38 (never
// chosen) where the plane is not strictly inside the cell. The counts are `classify`'s, as the
// level kernels count.
float candidate_cost(uint c, uint m, vec3 bmin, vec3 bmax, vec3 ext, float inv_area, out float x) {
    uint a = c / (2u * m), side_ = c & 1u, r = s_list[(c % (2u * m)) >> 1u];
    x = side_ == 0u ? s_lo[a][r] : s_hi[a][r];
    float lo = bmin[a], hi = bmax[a];
    if (!(x > lo && x < hi)) return 3.4e38;
    // (8 references an iteration: see the loop limit above; s_list is padded with references of
    // the node's own, whose counts are taken off after)
    uint nb = 0u, na = 0u;
    uint m8 = (m + 7u) & ~7u;
    for (uint q0 = 0u; q0 < m8; q0 += 8u) {
        [[unroll]] for (uint k = 0u; k < 8u; ++k) {
            uint q = q0 + k;
            uint rq = s_list[min(q, m - 1u)];
            bvec2 sd = classify(s_lo[a][rq], s_hi[a][rq], x);
            nb += (sd.x && q < m) ? 1u : 0u;
            na += (sd.y && q < m) ? 1u : 0u;
        }
    }
    return sah(ext, a, lo, hi, x, nb, na, inv_area);
}

// What a phase of build_deep needs of the node on top of the stack, read from shared memory at the
// start of each phase (so nothing a phase computed lives across a barrier).
struct SbNode {
    uint top, m, depth, bad;
    bool is_root, try_split;
    vec3 bmin, bmax;
    uvec2 info;
};
SbNode sb_top() {
    SbNode v;
    v.top = s_top;
    uint i = v.top - 1u;
    v.bmin = s_bmin[i];
    v.bmax = s_bmax[i];
    v.info = s_info[i];
    v.depth = v.info.x & 0xFFFFu;
    v.bad = (v.info.x >> 16) & 0x7FFFu;
    v.is_root = (v.info.x & SB_ROOT_BIT) != 0u;
    v.m = 0u;
    [[unroll]] for (uint w = 0u; w < SB_W; ++w) v.m += uint(bitCount(s_mask[i][w]));
    v.try_split = worth_splitting_cell(v.m, v.depth, v.bmin, v.bmax) && v.top < SB_STACK;
    return v;
}

// A node at a time from the depth-first stack (the below child first). Returns the deepest depth.
uint build_deep() {
    if (t == 0u) {
        s_top = 1u;
        s_nodes = 0u;
        s_refs = 0u;
        s_bmin[0] = root.bmin.xyz;
        s_bmax[0] = root.bmax.xyz;
        s_info[0] = uvec2(root.depth | (root.bad_refines << 16) | SB_ROOT_BIT, root.global_index);
        s_deepest = root.depth;
#ifndef SUBTREE_WRITE
        s_fit = 1u;
        s_out_root = uvec2(0u, ST_NO_ROOT);
#endif
    }
    // the root: its first n references
    if (t < SB_W) {
        uint lo_bit = t * 32u;
        s_mask[0][t] = n >= lo_bit + 32u ? 0xFFFFFFFFu : (n > lo_bit ? (1u << (n - lo_bit)) - 1u : 0u);
    }
    barrier();
    while (s_top > 0u) {
        // A: the list of the node's references (in root order); its children's masks zeroed
        {
            uint i = s_top - 1u;
            for (uint r = t; r < n; r += ST_WG) {
                uint w = r >> 5u, word = s_mask[i][w];
                if (((word >> (r & 31u)) & 1u) != 0u) {
                    uint rank = uint(bitCount(word & ((1u << (r & 31u)) - 1u)));
                    [[unroll]] for (uint v = 0u; v < SB_W; ++v) rank += v < w ? uint(bitCount(s_mask[i][v])) : 0u;
                    s_list[rank] = r;
                }
            }
            if (t < SB_W) { s_cb[t] = 0u; s_ca[t] = 0u; }
        }
        barrier();
        // B: candidate c = a * 2m + 2q + side, one per thread in turn; each thread's best
        {
            SbNode v = sb_top();
            float best = 3.4e38;
            uint best_c = 0xFFFFFFFFu;
            float best_x = 0.0;
            if (v.try_split) {
                vec3 ext = max(v.bmax - v.bmin, vec3(0.0));
                float inv_area = 1.0 / cell_area(ext);
                for (uint c = t; c < 6u * v.m; c += ST_WG) {
                    float x;
                    float cost = candidate_cost(c, v.m, v.bmin, v.bmax, ext, inv_area, x);
                    // a thread's candidates come in increasing order: ties keep the first
                    if (cost < best) { best = cost; best_c = c; best_x = x; }
                }
            }
            // the lowest cost, ties to the lowest candidate index: per subgroup, then across them
            sg_best_publish(best, best_c, best_x);
        }
        barrier();
        // C: the decision, the lowest cost, ties to the lowest candidate index (every thread the
        // same; thread 0 keeps it in s_dec); a leaf's references written; an interior node's
        // references classified into its children's masks
        {
            SbNode v = sb_top();
            float wbest, split;
            uint wc;
            wg_best(wbest, wc, split);
            uint bad = v.bad;
            uint axis = decide_axis(v.m, bad, v.try_split, false, wbest, wc);
            uint refs_before = s_refs;
#ifdef SUBTREE_WRITE
            // (a root that stays a leaf too: the levels wrote its references where the tree's
            // leaves do not go, build_emit_scatter.glsl)
            if (axis == BUILD_AXIS_LEAF) {
                uint first = ref_base + refs_before;
                for (uint q = t; q < v.m; q += ST_WG) tree_refs[first + q] = s_tri[s_list[q]];
                if (t == 0u) tree_nodes[v.info.y] = KdNode(first, (v.m << 2) | KD_LEAF);
            }
#else
            // the same, kept in local numbering (info.y: the node's index from 0; the root's record
            // in s_out_root)
            bool fits = refs_before + v.m <= SB_OUT_R && (v.is_root || v.info.y < SB_OUT_N);
            if (axis == BUILD_AXIS_LEAF && fits && s_fit != 0u) {
                for (uint q = t; q < v.m; q += ST_WG) s_out_ref[refs_before + q] = s_tri[s_list[q]];
                if (t == 0u && v.is_root) s_out_root = uvec2(refs_before, (v.m << 2) | KD_LEAF);
                else if (t == 0u) s_out_node[v.info.y] = uvec2(refs_before, (v.m << 2) | KD_LEAF);
            }
#endif
            if (axis != BUILD_AXIS_LEAF) {
                for (uint q = t; q < v.m; q += ST_WG) {
                    uint r = s_list[q];
                    bvec2 sd = classify(s_lo[axis][r], s_hi[axis][r], split);
                    if (sd.x) atomicOr(s_cb[r >> 5u], 1u << (r & 31u));
                    if (sd.y) atomicOr(s_ca[r >> 5u], 1u << (r & 31u));
                }
            }
            if (t == 0u) {
                s_dec = uvec4(axis, floatBitsToUint(split), bad, 0u);
#ifndef SUBTREE_WRITE
                if (axis == BUILD_AXIS_LEAF && !fits) s_fit = 0u;
#endif
            }
        }
        barrier();
        // D: the node popped, or replaced by its children: the above child in its place, the below
        // child on top (built first)
        {
            SbNode v = sb_top();
            uint axis = s_dec.x, bad = s_dec.z;
            float split = uintBitsToFloat(s_dec.y);
            if (axis != BUILD_AXIS_LEAF) {
                if (t < SB_W) {
                    s_mask[v.top - 1u][t] = s_ca[t];
                    s_mask[v.top][t] = s_cb[t];
                }
            }
            if (t == 0u) {
                atomicMax(s_deepest, v.depth);
                if (axis == BUILD_AXIS_LEAF) {
                    s_refs += v.m;
                    s_top = v.top - 1u;
                } else {
                    uint ci = s_nodes;
                    s_nodes = ci + 2u;
#ifdef SUBTREE_WRITE
                    uint cg = node_base + ci;
                    tree_nodes[v.info.y] = KdNode(floatBitsToUint(split), (cg << 2) | axis);
#else
                    uint cg = ci;   // local numbering
                    if (v.is_root) s_out_root = uvec2(floatBitsToUint(split), (cg << 2) | axis);
                    else if (v.info.y < SB_OUT_N)
                        s_out_node[v.info.y] = uvec2(floatBitsToUint(split), (cg << 2) | axis);
                    if (ci + 2u > SB_OUT_N) s_fit = 0u;
#endif
                    vec3 lo_hi = v.bmax, hi_lo = v.bmin;
                    lo_hi[axis] = split;
                    hi_lo[axis] = split;
                    uint child_info = (v.depth + 1u) | (bad << 16);
                    s_bmin[v.top - 1u] = hi_lo;
                    s_bmax[v.top - 1u] = v.bmax;
                    s_info[v.top - 1u] = uvec2(child_info, cg + 1u);
                    s_bmin[v.top] = v.bmin;
                    s_bmax[v.top] = lo_hi;
                    s_info[v.top] = uvec2(child_info, cg);
                    s_top = v.top + 1u;
                }
            }
        }
        barrier();
    }
    // a cut-short loop (lavapipe's limit, above): the stack not empty, or the probe short
    flag_loop_cut(s_top != 0u);
    return s_deepest;
}

void main() {
    g = group_id();
    t = gl_LocalInvocationID.x;
    if (g >= st.subtrees) return;
#ifdef SUBTREE_WRITE
    // (the counting pass kept this subtree: build_subtree_kept.comp copies it)
    if (st.overflow != 0u || subtree_kept(g)) return;
#endif
    root = subtree_roots[g];
    // (build_subtree.glsl takes the roots of at most BUILD_SUBTREE_MAX references)
    if (root.ref_count <= BUILD_SUBTREE_MAX) return;
#ifdef SUBTREE_WRITE
    uvec2 offs = scan_refs[g];   // exclusive prefix over the roots of (nodes, leaf refs)
    node_base = st.subtree_node_base + offs.x;
    ref_base = st.subtree_ref_base + offs.y;
#endif
    n = min(root.ref_count, SB_N);
    load_root();
    barrier();
    uint deepest = build_deep();
#ifdef SUBTREE_WRITE
    if (t == 0u) atomicMax(st.subtree_depth, deepest);
#else
    count_and_keep(deepest);
#endif
}
