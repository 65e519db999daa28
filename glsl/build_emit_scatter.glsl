// build_emit_scatter.glsl (build_emit_scatter, and with EMIT_RANKED build_emit_scatter_ranked):
// the end of a level, in one dispatch: its first workgroups emit, 256 nodes each, the rest
// scatter, 256 references each; the last workgroup to finish ends the level
// (build_level_end.glsl). Emit and scatter read only the level, the scans and the counters, and
// neither reads what the other writes, so they run side by side. One dispatch, not two, because
// the level's end rewrites the indirect arguments in the state buffer: a second dispatch could
// still be reading its own when the first one's last workgroup wrote them.
// Emit, per node: its final tree node (interior: axis, split, first child; leaf: reference
// range), and for interior nodes the two child records of the next level, in BFS order. Large
// children get a bin slot; children too big for build_split_tiny go on the next level's group
// list (its order varies from run to run; the decisions do not depend on it). Subtree roots go on
// the subtree list in node-scan order (the same every run). Nothing is written past a capacity:
// the level's end flags the overflow. A subtree root's references go to the end of the output
// leaf references (root_refs_at), not among the leaves': the subtree pass reads them there and
// writes whatever leaves it makes of them (the root's own, where it stays a leaf) after the
// levels' leaves, so a root it splits leaves no dead references in the tree.
// Scatter, per reference: copies it to the next level (left, right or both children, at its rank
// among its node's references going that way) or into the output leaf references, at the
// destinations the node and reference scans give (the same sums emit places the children by).
// A ranked level (build_common.glsl; the EMIT_RANKED variant, which the host
// records for those alone) ran neither scan: each workgroup scans the level's nodes itself
// (scan_level_nodes: the node scan's four sums and the children's references, from the decisions
// and the split kernels' totals), and a reference's rank within its node is the split kernels'
// (scan_refs); the same sums, so the same destinations. (A variant of its own, so that the other
// levels' kernel keeps its registers and no shared memory.)
#extension GL_KHR_shader_subgroup_arithmetic : require
layout(local_size_x = 256) in;
#include "build_common.glsl"
#include "build_level_end.glsl"
#include "last_workgroup.glsl"

#ifdef EMIT_RANKED
#define RANKED_N BUILD_RANKED_NODES_MAX
// a ranked level's node scan, exclusive ([L]: the totals), and the children's references
shared uvec4 s_ns[RANKED_N + 1u];
shared uint s_nr[RANKED_N + 1u];
// per subgroup: its sums (256 subgroups at most: 256 threads)
shared uvec4 s_part[256];
shared uint s_part_r[256];

// The node scan's input for node j (produce_counts.glsl's) and in `refs` its children's references
uvec4 ranked_input(uint j, out uint refs) {
    BuildNode nd = level[j];
    refs = 0u;
    if (nd.axis == BUILD_AXIS_SUBTREE) return uvec4(0u, 0u, nd.ref_count, 1u);
    if (leaf_like(nd.axis)) return uvec4(0u, nd.ref_count, 0u, 0u);
    uvec2 c = scan_nodes[j].xy;
    refs = c.x + c.y;
    return uvec4(2u, 0u, 0u, 0u);
}

// The ranked level's node scan over its L <= RANKED_N nodes into s_ns and s_nr, two nodes a
// thread. In uniform control flow.
void scan_level_nodes(uint L) {
    uint t = gl_LocalInvocationID.x;
    uvec4 a = uvec4(0u), b = uvec4(0u);
    uint ar = 0u, br = 0u;
    if (2u * t < L) a = ranked_input(2u * t, ar);
    if (2u * t + 1u < L) b = ranked_input(2u * t + 1u, br);
    uvec4 v = a + b;
    uint vr = ar + br;
    uvec4 ex = subgroupExclusiveAdd(v), sum = subgroupAdd(v);
    uint exr = subgroupExclusiveAdd(vr), sumr = subgroupAdd(vr);
    if (subgroupElect()) {
        s_part[gl_SubgroupID] = sum;
        s_part_r[gl_SubgroupID] = sumr;
    }
    barrier();
    uvec4 tot = uvec4(0u);
    uint totr = 0u;
    for (uint sg = 0u; sg < gl_NumSubgroups; ++sg) {
        if (sg == gl_SubgroupID) { ex += tot; exr += totr; }
        tot += s_part[sg];
        totr += s_part_r[sg];
    }
    if (2u * t < L) { s_ns[2u * t] = ex; s_nr[2u * t] = exr; }
    if (2u * t + 1u < L) { s_ns[2u * t + 1u] = ex + a; s_nr[2u * t + 1u] = exr + ar; }
    if (t == 0u) { s_ns[L] = tot; s_nr[L] = totr; }
    barrier();
}
#define RANKED_NS(j) s_ns[j]
#define RANKED_NR(j) s_nr[j]
#else
// (never read: `ranked` is false)
#define RANKED_NS(j) uvec4(0u)
#define RANKED_NR(j) 0u
#endif

// Where subtree root nd's references start in tree_refs: counted down from the end (s: its node
// scan entry, whose z is the prefix of the roots' references); BUILD_NONE where they do not fit
// (the level's end flags the overflow).
uint root_refs_at(BuildNode nd, uvec4 s) {
    uint end_ = st.root_refs + s.z + nd.ref_count;
    return end_ <= pc.cap_leaf_refs ? pc.cap_leaf_refs - end_ : BUILD_NONE;
}

void child(uint idx, BuildNode parent, vec3 lo, vec3 hi, uint first, uint count, uint global_index) {
    BuildNode c;
    c.bmin = vec4(lo, 0.0);
    c.bmax = vec4(hi, 0.0);
    c.first_ref = first;
    c.ref_count = count;
    c.global_index = global_index;
    c.depth = parent.depth + 1u;
    c.bad_refines = parent.bad_refines;
    c.bin_slot = BUILD_NONE;
    if (count > BUILD_SMALL && count > pc.max_leaf_refs && c.depth < pc.max_depth) {
        if (bins_inline(count)) {
            c.bin_slot = BUILD_BIN_INLINE;
        } else {
            uint s = atomicAdd(st.large_counter, 1u);
            if (s < pc.cap_large) c.bin_slot = s;
        }
    }
    c.axis = BUILD_AXIS_LEAF;
    c.split = 0.0;
    next_level[idx] = c;
    list_node(c, idx);
}

void emit_node(uint j, bool ranked) {
    if (j >= st.level_nodes) return;
    BuildNode nd = level[j];
    uvec4 s = ranked ? RANKED_NS(j) : scan_nodes[j];
    if (nd.axis == BUILD_AXIS_SUBTREE) {
        // its tree node is the subtree pass's to write, from the refs scatter puts here (until
        // then an empty leaf)
        tree_nodes[nd.global_index] = KdNode(0u, KD_LEAF);
        uint r = st.subtrees + s.w, base = root_refs_at(nd, s);
        if (r < pc.cap_subtrees && base != BUILD_NONE) {
            BuildNode root = nd;
            root.first_ref = base;
            subtree_roots[r] = root;
        }
        return;
    }
    if (leaf_like(nd.axis)) {
        uint base = st.leaf_refs + s.y;
        tree_nodes[nd.global_index] = KdNode(base, (nd.ref_count << 2) | KD_LEAF);
        return;
    }
    uint cj = s.x;
    uint cg = st.total_nodes + cj;
    uvec2 c;
    uint lb;
    if (ranked) {
        c = scan_nodes[j].xy;
        lb = RANKED_NR(j);
    } else {
        // (child_refs_start, from the one prefix read here)
        uvec2 first = ref_prefix(nd.first_ref);
        c = ref_prefix(nd.first_ref + nd.ref_count) - first;
        lb = first.x + first.y;
    }
    uint rb = lb + c.x;
    tree_nodes[nd.global_index] = KdNode(floatBitsToUint(nd.split), (cg << 2) | nd.axis);
    if (cj + 1u >= pc.cap_level_nodes || cg + 1u >= pc.cap_nodes || rb + c.y > pc.cap_refs) return;
    vec3 lo_hi = nd.bmax.xyz, hi_lo = nd.bmin.xyz;
    lo_hi[nd.axis] = nd.split;
    hi_lo[nd.axis] = nd.split;
    child(cj, nd, nd.bmin.xyz, lo_hi, lb, c.x, cg);
    child(cj + 1u, nd, hi_lo, nd.bmax.xyz, rb, c.y, cg + 1u);
}

void scatter_ref(uint i, bool ranked) {
    if (i >= st.level_refs) return;
    uint node = cur_node[i];
    BuildNode nd = level[node];
    uvec4 s = ranked ? RANKED_NS(node) : scan_nodes[node];
    uint tri = cur_tri[i];
    if (leaf_like(nd.axis)) {
        uint base = nd.axis == BUILD_AXIS_SUBTREE ? root_refs_at(nd, s) : st.leaf_refs + s.y;
        uint dst = base + (i - nd.first_ref);
        if (base != BUILD_NONE && dst < pc.cap_leaf_refs) tree_refs[dst] = tri;
        return;
    }
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    // the below child's refs start at first.x + first.y (child_refs_start), the above child's
    // after them; children s.x and s.x + 1 (a ranked level: the node's ranks and totals)
    uvec2 rank;
    uint base;
    if (ranked) {
        rank = scan_refs[i];
        base = RANKED_NR(node);
    } else {
        uvec2 first = ref_prefix(nd.first_ref);
        rank = ref_prefix(i) - first;
        base = first.x + first.y;
    }
    if (side.x) {
        uint dst = base + rank.x;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = s.x; }
    }
    if (side.y) {
        uint below = ranked ? scan_nodes[node].x
                            : ref_prefix(nd.first_ref + nd.ref_count).x - ref_prefix(nd.first_ref).x;
        uint dst = base + below + rank.y;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = s.x + 1u; }
    }
}

void main() {
    uint g = group_id(), t = gl_LocalInvocationID.x;
    // (the counts are rewritten only by the last workgroup, after every workgroup read them)
    uint L = st.level_nodes, R = st.level_refs;
    uint eg = (L + 255u) / 256u;
#ifdef EMIT_RANKED
    // (uniform: the same state for every invocation. More nodes than the host's rule allows:
    // nothing emitted or scattered, and the level's end flags it)
    bool fits = L <= RANKED_N;
    bool busy = g < eg + (R + 255u) / 256u;
    if (fits && busy) scan_level_nodes(L);
    if (fits) {
        if (g < eg) emit_node(g * 256u + t, true);
        else scatter_ref((g - eg) * 256u + t, true);
    }
    bool last = last_workgroup();
    if (last && fits && !busy) scan_level_nodes(L);
    uint Lr = min(L, RANKED_N);
    if (last && t == 0u) level_end(true, s_ns[Lr], s_nr[Lr]);
#else
    if (g < eg) emit_node(g * 256u + t, false);
    else scatter_ref((g - eg) * 256u + t, false);
    if (last_workgroup() && t == 0u) level_end(false, uvec4(0u), 0u);
#endif
}
