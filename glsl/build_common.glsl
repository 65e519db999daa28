// build_common.glsl: bindings and helpers shared by the GPU builder's kernels. Every builder kernel
// uses this one layout (bindings it does not touch are simply unused), bound with push descriptors;
// the level ping-pong is done by swapping which buffers go to bindings 4-7 and 8-9.
// Include it after the kernel's `layout(local_size_x = N) in;`: thread_id() needs gl_WorkGroupSize.
#ifndef BUILD_COMMON_GLSL
#define BUILD_COMMON_GLSL
#extension GL_KHR_shader_subgroup_basic : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer VertBuf { float verts[]; };
layout(std430, binding = 1) readonly buffer IndexBuf { uint indices[]; };
layout(std430, binding = 3) coherent buffer StateBuf { BuildState st; };
// (coherent: a fused scan pass 1's last workgroup reads the sums the others wrote, scan.glsl)
layout(std430, binding = 13) coherent buffer BlockBuf { uvec4 block_sums[]; };
#ifndef BUILD_BDA
layout(std430, binding = 2) buffer TriBoundsBuf { vec4 tri_bounds[]; };   // 2 per triangle: min, max
layout(std430, binding = 4) buffer CurTriBuf { uint cur_tri[]; };
layout(std430, binding = 5) buffer CurNodeBuf { uint cur_node[]; };
layout(std430, binding = 6) buffer NextTriBuf { uint next_tri[]; };
layout(std430, binding = 7) buffer NextNodeBuf { uint next_node[]; };
layout(std430, binding = 8) buffer LevelBuf { BuildNode level[]; };
#ifndef BUILD_TREELET_SCRATCH
layout(std430, binding = 9) buffer NextLevelBuf { BuildNode next_level[]; };
#else
// (the treelet pass, build_treelet.glsl: the second level buffer, free after the levels, as its
// scratch of tree nodes)
layout(std430, binding = 9) buffer TreeletScratchBuf { uvec2 treelet_scratch[]; };
#endif
layout(std430, binding = 10) buffer BinBuf { uint bins[]; };
layout(std430, binding = 11) buffer ScanRefBuf { uvec2 scan_refs[]; };
layout(std430, binding = 12) buffer ScanNodeBuf { uvec4 scan_nodes[]; };
layout(std430, binding = 14) buffer TreeBuf { KdHeader tree_header; KdNode tree_nodes[]; };
layout(std430, binding = 15) buffer LeafRefBuf { uint tree_refs[]; };
layout(std430, binding = 16) buffer GroupListBuf { uint group_list[]; };   // nodes split by a workgroup
layout(std430, binding = 17) buffer SubtreeBuf { BuildNode subtree_roots[]; }; // first_ref: in tree_refs, at its end
#else
// BUILD_BDA (the `_bda` variant of every build kernel, for a scene whose arrays exceed
// maxStorageBufferRange on a device with buffer device addresses): the same arrays, reached through
// their device addresses. Each address sits in a 16-byte cell bound at the array's binding, so the
// level ping-pong (swapping which buffers go to bindings 4-7 and 8-9) is unchanged.
#extension GL_EXT_buffer_reference : require
layout(buffer_reference, std430, buffer_reference_align = 16) buffer KdVec4Arr { vec4 v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer KdUintArr { uint v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer KdUvec2Arr { uvec2 v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer KdUvec4Arr { uvec4 v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer KdNodeArr { BuildNode v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer KdTreeArr { KdHeader h; KdNode n[]; };
layout(std430, binding = 2) readonly buffer TriBoundsCell { KdVec4Arr tri_bounds_p; };
layout(std430, binding = 4) readonly buffer CurTriCell { KdUintArr cur_tri_p; };
layout(std430, binding = 5) readonly buffer CurNodeCell { KdUintArr cur_node_p; };
layout(std430, binding = 6) readonly buffer NextTriCell { KdUintArr next_tri_p; };
layout(std430, binding = 7) readonly buffer NextNodeCell { KdUintArr next_node_p; };
layout(std430, binding = 8) readonly buffer LevelCell { KdNodeArr level_p; };
#ifndef BUILD_TREELET_SCRATCH
layout(std430, binding = 9) readonly buffer NextLevelCell { KdNodeArr next_level_p; };
#else
layout(std430, binding = 9) readonly buffer TreeletScratchCell { KdUvec2Arr treelet_scratch_p; };
#define treelet_scratch (treelet_scratch_p.v)
#endif
layout(std430, binding = 10) readonly buffer BinCell { KdUintArr bins_p; };
layout(std430, binding = 11) readonly buffer ScanRefCell { KdUvec2Arr scan_refs_p; };
layout(std430, binding = 12) readonly buffer ScanNodeCell { KdUvec4Arr scan_nodes_p; };
layout(std430, binding = 14) readonly buffer TreeCell { KdTreeArr tree_p; };
layout(std430, binding = 15) readonly buffer LeafRefCell { KdUintArr tree_refs_p; };
layout(std430, binding = 16) readonly buffer GroupListCell { KdUintArr group_list_p; };
layout(std430, binding = 17) readonly buffer SubtreeCell { KdNodeArr subtree_roots_p; };
#define tri_bounds (tri_bounds_p.v)
#define cur_tri (cur_tri_p.v)
#define cur_node (cur_node_p.v)
#define next_tri (next_tri_p.v)
#define next_node (next_node_p.v)
#define level (level_p.v)
#ifndef BUILD_TREELET_SCRATCH
#define next_level (next_level_p.v)
#endif
#define bins (bins_p.v)
#define scan_refs (scan_refs_p.v)
#define scan_nodes (scan_nodes_p.v)
#define tree_header (tree_p.h)
#define tree_nodes (tree_p.n)
#define tree_refs (tree_refs_p.v)
#define group_list (group_list_p.v)
#define subtree_roots (subtree_roots_p.v)
#endif
// one tile of a look-back scan (scan_lb.glsl): its sum, its inclusive prefix, and which of them is
// published, with the ticket of the tile that published it
struct ScanTile {
    uvec4 agg;
    uvec4 incl;
    uint status;   // ((ticket + 1) << 2) | SCAN_LB_AGG or SCAN_LB_INCL; 0: nothing yet
    uint pad0;
    uint pad1;
    uint pad2;
};
layout(std430, binding = 18) coherent buffer ScanTileBuf { ScanTile scan_tiles[]; };

layout(push_constant) uniform Push { BuildPush pc; };

// Counters of the kernels that run beside each other without a barrier (the reference scan's
// pass 1 and the node scan by look-back, record.rs), kept out of the state buffer that both read:
// pass 1's last-workgroup count (every scan's) in the block sums' last cell, and the look-back's
// ticket and stall flag in the scan tiles' last entry (no block or tile reaches either:
// Buffers::sizes); the level's end copies the ticket and the flag into the state.
#define REF_SCAN_DONE block_sums[block_sums.length() - 1].x
#define LB_TICKET scan_tiles[scan_tiles.length() - 1].agg.x
#define LB_STALL scan_tiles[scan_tiles.length() - 1].agg.y
// elements a scan's block holds (scan_common.glsl: 256 threads, 4 each)
#define SCAN_BLOCK BUILD_SCAN_BLOCK
// Element i's exclusive prefix in the level's reference scan (i up to the level's reference count,
// whose prefix is the total): with BUILD_FLAG_REFS_ONE_PASS the scan stored prefixes within blocks
// and the offsets of the blocks in block_sums (scan.glsl, SCAN_IN_BLOCK), else whole prefixes.
uvec2 ref_prefix(uint i) {
    uvec2 p = scan_refs[i];
    if ((pc.flags & BUILD_FLAG_REFS_ONE_PASS) != 0u) p += block_sums[i / SCAN_BLOCK].xy;
    return p;
}

// Element i's exclusive prefix in the valid triangles' scan (i up to pc.tri_count): with
// BUILD_FLAG_PREP_SCAN the fused scan stored prefixes within blocks (produce_prep.glsl)
uint valid_prefix(uint i) {
    uint p = scan_refs[i].x;
    if ((pc.flags & BUILD_FLAG_PREP_SCAN) != 0u) p += block_sums[i / SCAN_BLOCK].x;
    return p;
}

// Where the next level's references of the children of the node whose references start at `first`
// begin: the left + right prefix there (see produce_counts.glsl). `first` = the level's reference
// count gives the next level's.
uint child_refs_start(uint first) {
    uvec2 p = ref_prefix(first);
    return p.x + p.y;
}

// linear ids over a 2-D grid of workgroups (x limited by maxComputeWorkGroupCount.x)
uint group_id() { return gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x; }
uint thread_id() { return group_id() * gl_WorkGroupSize.x + gl_LocalInvocationID.x; }

// order-preserving map of floats to uints (for atomicMin / atomicMax)
uint f2o(float f) {
    uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}
float o2f(uint u) {
    return uintBitsToFloat((u & 0x80000000u) != 0u ? (u & 0x7FFFFFFFu) : ~u);
}

// 2-D indirect dispatch arguments for `groups` workgroups
uvec4 dispatch_args(uint groups) {
    if (groups == 0u) return uvec4(0u, 1u, 1u, 0u);
    uint x = min(groups, pc.max_groups_x);
    return uvec4(x, (groups + x - 1u) / x, 1u, 0u);
}

vec3 tri_min(uint t) { return tri_bounds[2u * t].xyz; }
vec3 tri_max(uint t) { return tri_bounds[2u * t + 1u].xyz; }

// The classification rule shared with the CPU builder (src/kdtree/cpu.rs `classify`).
bvec2 classify(float lo, float hi, float split) {
    bool planar = lo == split && hi == split;
    return bvec2(lo < split || planar, hi > split || planar);
}

// Position of bin plane k (0 < k < BINS) of [lo, hi]; `precise` keeps it bit-identical in every
// kernel that computes it.
float bin_plane(float lo, float hi, uint k) {
    precise float w = hi - lo;
    precise float p = lo + w * (float(k) / float(BUILD_BINS));
    return p;
}

// Largest b with plane(b) <= x (plane(0) = -inf): bin of a reference's min.
uint bin_of_min(float lo, float hi, float x) {
    float f = clamp((x - lo) / (hi - lo) * float(BUILD_BINS), 0.0, float(BUILD_BINS - 1u));
    uint b = uint(f);
    while (b > 0u && x < bin_plane(lo, hi, b)) --b;
    while (b < BUILD_BINS - 1u && x >= bin_plane(lo, hi, b + 1u)) ++b;
    return b;
}
// Largest b with plane(b) < x (strictly): bin of a reference's max.
uint bin_of_max(float lo, float hi, float x) {
    float f = clamp((x - lo) / (hi - lo) * float(BUILD_BINS), 0.0, float(BUILD_BINS - 1u));
    uint b = uint(f);
    while (b > 0u && x <= bin_plane(lo, hi, b)) --b;
    while (b < BUILD_BINS - 1u && x > bin_plane(lo, hi, b + 1u)) ++b;
    return b;
}

// bins layout of one large node: see BUILD_BIN_STRIDE in common.glsl. Minima are stored as
// ~f2o(x) and maxima as f2o(x), so every position entry is an atomicMax and 0 means "none".
uint bin_index(uint slot, uint axis, uint kind, uint b) {
    return slot * BUILD_BIN_STRIDE + (axis * 3u + kind) * BUILD_BINS + b;
}
uint bin_bounds_index(uint slot, uint axis, uint which) {
    return slot * BUILD_BIN_STRIDE + BUILD_BOUNDS_BASE + axis * 2u + which;
}
// A reference's events in the bins of large node nd on axis a, as indices within one node's bins
// (the bin pass and the split kernels' inline bins count the same, so give the same bins): false
// where the cell is flat on a. Counts at cnt.x (the bin of its clipped min), cnt.y (of its max)
// and, where cnt.w is 1 (flat on a bin plane), cnt.z; maxima of v.x (~f2o of its clipped min) at
// mx.x (the node's exact bound) and mx.z (its bin's lowest start), of v.y (f2o of its max) at mx.y
// and mx.w.
bool bin_events(BuildNode nd, vec3 lo, vec3 hi, uint a, out uvec4 cnt, out uvec4 mx, out uvec2 v) {
    float clo = nd.bmin[a], chi = nd.bmax[a];
    cnt = uvec4(0u);
    mx = uvec4(0u);
    v = uvec2(0u);
    if (!(chi > clo)) return false;
    float x0 = max(lo[a], clo), x1 = min(hi[a], chi);
    uint b0 = bin_of_min(clo, chi, x0);
    uint b1 = bin_of_max(clo, chi, x1);
    bool on_plane = x0 == x1 && b0 > 0u && x0 == bin_plane(clo, chi, b0);
    cnt = uvec4((a * 3u) * BUILD_BINS + b0, (a * 3u + 1u) * BUILD_BINS + b1, (a * 3u + 2u) * BUILD_BINS + b0,
                on_plane ? 1u : 0u);
    uint j0 = BUILD_BOUNDS_BASE + a * 2u;
    mx = uvec4(j0, j0 + 1u, BUILD_SNAP_BASE + (a * 2u) * BUILD_BINS + b0,
               BUILD_SNAP_BASE + (a * 2u + 1u) * BUILD_BINS + b1);
    v = uvec2(~f2o(x0), f2o(x1));
    return true;
}
// The counts and the bins' extreme events of one bin_events result, atomics into array ARR from
// index BASE (a node's bins in shared memory, or its slot of `bins`); the node's bounds (mx.xy)
// are the caller's, by lane (the bin pass's global path) or by BIN_BOUNDS
#define BIN_COUNT(ARR, BASE, cnt, mx, v)                              \
    {                                                                 \
        atomicAdd(ARR[(BASE) + cnt.x], 1u);                           \
        atomicAdd(ARR[(BASE) + cnt.y], 1u);                           \
        if (cnt.w != 0u) atomicAdd(ARR[(BASE) + cnt.z], 1u);          \
        atomicMax(ARR[(BASE) + mx.z], v.x);                           \
        atomicMax(ARR[(BASE) + mx.w], v.y);                           \
    }
// One node's exact bounds from its lanes' lo (bin_events' v.x a lane saw, per axis) and hi (v.y),
// 0 where a lane saw none (max's identity here: no event is 0), by one atomic a subgroup and
// bound, where every lane on the same six words would queue up: in uniform control flow, every
// lane of the workgroup counting for the same node (or none)
#define BIN_BOUNDS(ARR, BASE, lo, hi)                                                             \
    {                                                                                             \
        uvec3 l_ = subgroupMax(lo), h_ = subgroupMax(hi);                                          \
        if (subgroupElect()) {                                                                    \
            for (uint a_ = 0u; a_ < 3u; ++a_) {                                                   \
                if (l_[a_] != 0u) atomicMax(ARR[(BASE) + BUILD_BOUNDS_BASE + 2u * a_], l_[a_]);   \
                if (h_[a_] != 0u) atomicMax(ARR[(BASE) + BUILD_BOUNDS_BASE + 2u * a_ + 1u], h_[a_]); \
            }                                                                                     \
        }                                                                                         \
    }

// The SAH's arithmetic is `precise` (no fused multiply-adds, no reassociation: NVIDIA fuses where
// it may), so that every kernel computes a cost bit for bit alike, as the CPU builder does: the
// split kernels and the subtree pass must make the same decisions, and the subtree pass's wide
// order finds its winner by computing the lowest cost twice.
float cell_area(vec3 e) {
    precise float a = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
    return a;
}

// --- split selection, shared by build_split (a workgroup per node) and build_split_tiny (a thread) --
// Large nodes: binned, by the bin pass (a bin slot) or by their split workgroup (BUILD_BIN_INLINE).
bool is_large(BuildNode nd) { return nd.bin_slot < pc.cap_large || nd.bin_slot == BUILD_BIN_INLINE; }
// Whether a new large node (more than BUILD_SMALL references) of `count` references is binned by
// its split workgroup (bin slot BUILD_BIN_INLINE: no slot, no bin pass for it, so a level whose
// large nodes are all such needs none) instead of taking a bin slot (emit, level_init): up to
// pc.bin_inline_max references (`Tuning::bin_inline_max`).
bool bins_inline(uint count) { return count <= pc.bin_inline_max; }
// (the one rule for a node of n refs at this depth over this cell; build_subtree applies it to its
// mask nodes)
bool worth_splitting_cell(uint n, uint depth, vec3 bmin, vec3 bmax) {
    vec3 ext = max(bmax - bmin, vec3(0.0));
    return n > pc.max_leaf_refs && depth < pc.max_depth && cell_area(ext) > 0.0;
}
bool worth_splitting(BuildNode nd) { return worth_splitting_cell(nd.ref_count, nd.depth, nd.bmin.xyz, nd.bmax.xyz); }
// Nodes whose whole subtree build_subtree builds after the levels: the levels treat them as leaves
// (their references go to the end of tree_refs, where build_subtree reads them, not among the
// leaves': build_emit_scatter.glsl).
// (BUILD_FLAG_SUBTREE_BIG: build_subtree_big.glsl takes those of more than BUILD_SUBTREE_MAX)
uint subtree_max() { return (pc.flags & BUILD_FLAG_SUBTREE_BIG) != 0u ? BUILD_SUBTREE_BIG_MAX : BUILD_SUBTREE_MAX; }
bool is_subtree(BuildNode nd) {
    return (pc.flags & BUILD_FLAG_NO_SUBTREE) == 0u && !is_large(nd) && nd.ref_count <= subtree_max()
        && worth_splitting(nd);
}
// A decision the levels treat as a leaf (no children in the next level).
bool leaf_like(uint axis) { return axis >= BUILD_AXIS_LEAF; }
// Nodes the group list holds: binned ones and those too big for one thread. Every other node is
// decided by build_split_tiny. emit and level_init apply this same rule when they fill the list.
bool needs_group(BuildNode nd) {
    return !is_subtree(nd)
        && (is_large(nd) || (worth_splitting(nd) && nd.ref_count > min(pc.tiny_refs, BUILD_TINY_MAX)));
}
// Of those, the ones on the mid list (build_split_mid); the rest are on the group list (build_split).
bool is_mid(BuildNode nd) {
    return needs_group(nd) && !is_large(nd) && nd.ref_count <= min(pc.mid_refs, BUILD_MID_MAX);
}
// The current level's indirect-dispatch arguments, from its counts (level_init, level_end).
// (from the level's counts as arguments: `st` is coherent, so each read of it is a round trip to
// the L2 that build_level_end.glsl, which has just written them, need not wait for)
void level_dispatches_of(uint level_nodes, uint level_refs, uint level_large, uint group_nodes, uint mid_nodes) {
    st.disp_refs = dispatch_args((level_refs + 255u) / 256u);
    bool any_large = level_large > 0u || (pc.flags & BUILD_FLAG_NO_ZERO_SKIP) != 0u;
    st.disp_bin = dispatch_args(any_large ? (level_refs + 255u) / 256u : 0u);
    st.disp_refs_scan = dispatch_args((level_refs + SCAN_BLOCK - 1u) / SCAN_BLOCK);
    st.disp_split_wg = dispatch_args(group_nodes);
    st.disp_split_mid = dispatch_args(mid_nodes);
    st.disp_nodes = dispatch_args((level_nodes + 63u) / 64u);
    st.disp_nodes_scan = dispatch_args((level_nodes + SCAN_BLOCK - 1u) / SCAN_BLOCK);
    // build_emit_scatter: 256 nodes a workgroup, then 256 references a workgroup
    st.disp_end = dispatch_args((level_nodes + 255u) / 256u + (level_refs + 255u) / 256u);
}
void level_dispatches() {
    level_dispatches_of(st.level_nodes, st.level_refs, st.level_large, st.group_nodes, st.mid_nodes);
}
// Appends next-level node `idx` to the list its split kernel reads.
void list_node(BuildNode nd, uint idx) {
    if (!needs_group(nd)) return;
    if (is_mid(nd)) group_list[pc.cap_level_nodes + atomicAdd(st.mid_next, 1u)] = idx;
    else group_list[atomicAdd(st.group_next, 1u)] = idx;
}

// An exact sweep's candidate c < 6m of a node of m references, numbered a * 2m + 2q + side (axis
// a, the node's q-th reference, its min (side 0) or max (side 1)): its axis by two compares, not
// a division (build_split.glsl's mid kernel, build_subtree.glsl)
uint cand_axis(uint c, uint m) { return c >= 4u * m ? 2u : (c >= 2u * m ? 1u : 0u); }

// The cost with the side below the plane at xb and the side above it at xa (`precise`: the same
// bits as sah's where xb == xa): every operation is monotone, so over candidates xb <= x <= xa with
// at least nb and na references it is a lower bound of theirs (and, from xa below and xb above with
// at most nb and na, an upper bound), the empty bonus (0..1) aside: the bucketed sweep's pruning
// (build_split.glsl).
float sah_span(vec3 ext, uint a, float lo, float hi, float xb, float xa, uint nb, uint na, float inv_area) {
    uint o1 = (a + 1u) % 3u, o2 = (a + 2u) % 3u;
    precise float cross_ = ext[o1] * ext[o2], perim = ext[o1] + ext[o2];
    precise float pb = 2.0 * (cross_ + (xb - lo) * perim) * inv_area;
    precise float pa = 2.0 * (cross_ + (hi - xa) * perim) * inv_area;
    float eb = (nb == 0u || na == 0u) ? pc.empty_bonus : 0.0;
    precise float c = pc.cost_traversal + pc.cost_intersect * (1.0 - eb) * (pb * float(nb) + pa * float(na));
    return c;
}
float sah(vec3 ext, uint a, float lo, float hi, float x, uint nb, uint na, float inv_area) {
    return sah_span(ext, a, lo, hi, x, x, nb, na, inv_area);
}

// The decision from the best candidate: pbrt's bad-refine rule, then the axis the candidate index
// encodes (large: BINS-1 planes per axis, 6 cuts, 6 x BINS snapped; small: 2m per axis). Returns
// the axis (or BUILD_AXIS_LEAF); `bad` is updated.
uint decide_axis(uint n, inout uint bad, bool try_split, bool large, float best, uint best_c) {
    uint axis = BUILD_AXIS_LEAF;
    if (try_split && best_c != 0xFFFFFFFFu) {
        float leaf_cost = pc.cost_intersect * float(n);
        if (best > leaf_cost) bad += 1u;
        bool leaf = ((best > 4.0 * leaf_cost && n < 16u) || bad >= 3u) && (pc.flags & BUILD_FLAG_NO_TERMINATION) == 0u;
        if (!leaf) {
            uint nb_ = 3u * (BUILD_BINS - 1u);
            axis = large ? (best_c < nb_ ? best_c / (BUILD_BINS - 1u)
                            : (best_c < nb_ + 6u ? (best_c - nb_) / 2u : (best_c - nb_ - 6u) / (2u * BUILD_BINS)))
                         : best_c / (2u * min(n, BUILD_SMALL));
        }
    }
    return axis;
}
uint decide_split(uint j, BuildNode nd, bool try_split, bool large, float best, uint best_c, float best_x) {
    uint bad = nd.bad_refines;
    uint axis = decide_axis(nd.ref_count, bad, try_split, large, best, best_c);
    level[j].axis = axis;
    level[j].split = best_x;
    level[j].bad_refines = bad;
    return axis;
}

// Ranked levels (`Tuning::split_ranks`; the host records them: record.rs): where no level can hold
// more than BUILD_RANKED_NODES_MAX nodes, from the first level the last tree had no node binned
// by the bin pass on (a node is decided by one workgroup or lanes, which rank all of its
// references, a node the bin pass binned too), the `_ranked` split kernels also rank their
// nodes' references: scan_refs[i] = reference i's rank among its node's references going left
// and right (its exclusive prefix within the node, where the reference scan's is over the
// level), and scan_nodes[j].xy = the node's totals, for a node they split. The level then runs
// no reference scan and no node scan of its own: build_emit_scatter_ranked's workgroups scan the
// level's nodes themselves. The same counts by the same `classify`, in the same order, so the
// same tree.

#endif
