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

// Child `side` (0: below the plane) of interior node nd: its cell
void child_cell(BuildNode nd, uint side, out vec3 lo, out vec3 hi) {
    lo = nd.bmin.xyz;
    hi = nd.bmax.xyz;
    if (side == 0u) hi[nd.axis] = nd.split;
    else lo[nd.axis] = nd.split;
}

// Early roots (BUILD_FLAG_EARLY_ROOTS, ranked levels only: there the split kernels' totals give a
// node's children's references before emit): which of interior node nd's children, of c.x and
// c.y references, are subtree roots (is_subtree of the records `child` would make: no bin slot
// at that size). Emit puts those on the subtree list and scatter their references at the end of
// tree_refs, as the next level would, instead of into the next level: a level of roots alone
// (every scene's last) is not run. Their indices and references come after those of this
// level's own roots, in the order of the next level's (the node scan's order of the children),
// so the same subtree list, tree nodes and references as without them.
bvec2 early_roots(BuildNode nd, uvec2 c) {
    bvec2 r = bvec2(false);
    if ((pc.flags & BUILD_FLAG_EARLY_ROOTS) == 0u) return r;
    for (uint side = 0u; side < 2u; ++side) {
        BuildNode k;
        vec3 lo, hi;
        child_cell(nd, side, lo, hi);
        k.bmin = vec4(lo, 0.0);
        k.bmax = vec4(hi, 0.0);
        k.ref_count = c[side];
        k.depth = nd.depth + 1u;
        k.bin_slot = BUILD_NONE;
        r[side] = k.ref_count <= BUILD_SMALL && is_subtree(k);
    }
    return r;
}

#ifdef EMIT_RANKED
#define RANKED_N BUILD_RANKED_NODES_MAX
// a ranked level's node scan, exclusive ([L]: the totals), and its children's (`ranked_input`)
shared uvec4 s_ns[RANKED_N + 1u];
shared uvec4 s_nx[RANKED_N + 1u];
// per subgroup: its sums (256 subgroups at most: 256 threads)
shared uvec4 s_part[256];
shared uvec4 s_part_x[256];

// The node scan's input for node j (produce_counts.glsl's) and in `nx` its children's: the
// next level's references and records, and the references and count of the subtree roots among
// them, which emit hands to the subtree list at once (early_roots)
uvec4 ranked_input(uint j, out uvec4 nx) {
    BuildNode nd = level[j];
    nx = uvec4(0u);
    if (nd.axis == BUILD_AXIS_SUBTREE) return uvec4(0u, 0u, nd.ref_count, 1u);
    if (leaf_like(nd.axis)) return uvec4(0u, nd.ref_count, 0u, 0u);
    uvec2 c = scan_nodes[j].xy;
    bvec2 r = early_roots(nd, c);
    uvec2 kept = uvec2(r.x ? 0u : c.x, r.y ? 0u : c.y), roots = c - kept;
    uint n_roots = uint(r.x) + uint(r.y);
    nx = uvec4(kept.x + kept.y, roots.x + roots.y, n_roots, 2u - n_roots);
    return uvec4(2u, 0u, 0u, 0u);
}

// The ranked level's node scan over its L <= RANKED_N nodes into s_ns and s_nx, two nodes a
// thread. In uniform control flow.
void scan_level_nodes(uint L) {
    uint t = gl_LocalInvocationID.x;
    uvec4 a = uvec4(0u), b = uvec4(0u), ax = uvec4(0u), bx = uvec4(0u);
    if (2u * t < L) a = ranked_input(2u * t, ax);
    if (2u * t + 1u < L) b = ranked_input(2u * t + 1u, bx);
    uvec4 v = a + b, vx = ax + bx;
    uvec4 ex = subgroupExclusiveAdd(v), sum = subgroupAdd(v);
    uvec4 exx = subgroupExclusiveAdd(vx), sumx = subgroupAdd(vx);
    if (subgroupElect()) {
        s_part[gl_SubgroupID] = sum;
        s_part_x[gl_SubgroupID] = sumx;
    }
    barrier();
    uvec4 tot = uvec4(0u), totx = uvec4(0u);
    for (uint sg = 0u; sg < gl_NumSubgroups; ++sg) {
        if (sg == gl_SubgroupID) { ex += tot; exx += totx; }
        tot += s_part[sg];
        totx += s_part_x[sg];
    }
    if (2u * t < L) { s_ns[2u * t] = ex; s_nx[2u * t] = exx; }
    if (2u * t + 1u < L) { s_ns[2u * t + 1u] = ex + a; s_nx[2u * t + 1u] = exx + ax; }
    if (t == 0u) { s_ns[L] = tot; s_nx[L] = totx; }
    barrier();
}
#define RANKED_NS(j) s_ns[j]
#define RANKED_NX(j) s_nx[j]
#else
// (never read: `ranked` is false)
#define RANKED_NS(j) uvec4(0u)
#define RANKED_NX(j) uvec4(0u)
#endif

// Where subtree root nd's references start in tree_refs: counted down from the end (s: its node
// scan entry, whose z is the prefix of the roots' references); BUILD_NONE where they do not fit
// (the level's end flags the overflow).
uint root_refs_at(BuildNode nd, uvec4 s) {
    uint end_ = st.root_refs + s.z + nd.ref_count;
    return end_ <= pc.cap_leaf_refs ? pc.cap_leaf_refs - end_ : BUILD_NONE;
}
// Where an early root of `count` references whose references follow `before` of this level's
// roots' (its own and the early ones before it) starts in tree_refs (as root_refs_at)
uint early_root_refs_at(uint before, uint count) {
    uint end_ = st.root_refs + before + count;
    return end_ <= pc.cap_leaf_refs ? pc.cap_leaf_refs - end_ : BUILD_NONE;
}

BuildNode child_node(BuildNode parent, vec3 lo, vec3 hi, uint first, uint count, uint global_index) {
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
    return c;
}

void child(uint idx, BuildNode parent, vec3 lo, vec3 hi, uint first, uint count, uint global_index) {
    BuildNode c = child_node(parent, lo, hi, first, count, global_index);
    next_level[idx] = c;
    list_node(c, idx);
}

// Subtree root `r` (its tree node `global_index`, an empty leaf until the subtree pass writes it)
// whose references start at `base` (BUILD_NONE: they do not fit, nor does it)
void put_root(uint r, BuildNode root, uint base) {
    tree_nodes[root.global_index] = KdNode(0u, KD_LEAF);
    if (r < pc.cap_subtrees && base != BUILD_NONE) {
        root.axis = BUILD_AXIS_SUBTREE;
        root.first_ref = base;
        subtree_roots[r] = root;
    }
}

// (tot: a ranked level's node-scan totals, whose z and w, this level's own roots' references and
// count, come before the early roots')
void emit_node(uint j, bool ranked, uvec4 tot) {
    if (j >= st.level_nodes) return;
    BuildNode nd = level[j];
    uvec4 s = ranked ? RANKED_NS(j) : scan_nodes[j];
    if (nd.axis == BUILD_AXIS_SUBTREE) {
        // its tree node is the subtree pass's to write, from the refs scatter puts here
        put_root(st.subtrees + s.w, nd, root_refs_at(nd, s));
        return;
    }
    if (leaf_like(nd.axis)) {
        uint base = st.leaf_refs + s.y;
        tree_nodes[nd.global_index] = KdNode(base, (nd.ref_count << 2) | KD_LEAF);
        return;
    }
    uint cj = s.x;
    uint cg = st.total_nodes + cj;
    tree_nodes[nd.global_index] = KdNode(floatBitsToUint(nd.split), (cg << 2) | nd.axis);
    vec3 lo0, hi0, lo1, hi1;
    child_cell(nd, 0u, lo0, hi0);
    child_cell(nd, 1u, lo1, hi1);
    if (ranked) {
        // the children in the next level (records) and the early roots (early_roots)
        uvec2 c = scan_nodes[j].xy;
        uvec4 x = RANKED_NX(j);
        bvec2 r = early_roots(nd, c);
        uint rec = x.w, lb = x.x, n_rec = uint(!r.x) + uint(!r.y);
        uint rec_refs = (r.x ? 0u : c.x) + (r.y ? 0u : c.y);
        if (rec + n_rec > pc.cap_level_nodes || cg + 1u >= pc.cap_nodes || lb + rec_refs > pc.cap_refs) return;
        uint root = st.subtrees + tot.w + x.z, before = tot.z + x.y;
        if (r.x) {
            put_root(root, child_node(nd, lo0, hi0, 0u, c.x, cg), early_root_refs_at(before, c.x));
        } else {
            child(rec, nd, lo0, hi0, lb, c.x, cg);
        }
        if (r.y) {
            uint b = before + (r.x ? c.x : 0u);
            put_root(root + uint(r.x), child_node(nd, lo1, hi1, 0u, c.y, cg + 1u), early_root_refs_at(b, c.y));
        } else {
            child(rec + uint(!r.x), nd, lo1, hi1, lb + (r.x ? 0u : c.x), c.y, cg + 1u);
        }
        return;
    }
    // (child_refs_start, from the one prefix read here)
    uvec2 first = ref_prefix(nd.first_ref);
    uvec2 c = ref_prefix(nd.first_ref + nd.ref_count) - first;
    uint lb = first.x + first.y;
    uint rb = lb + c.x;
    if (cj + 1u >= pc.cap_level_nodes || cg + 1u >= pc.cap_nodes || rb + c.y > pc.cap_refs) return;
    child(cj, nd, lo0, hi0, lb, c.x, cg);
    child(cj + 1u, nd, lo1, hi1, rb, c.y, cg + 1u);
}

// Reference i to `dst` of the next level, in its node `node`
void next_ref(uint dst, uint tri, uint node) {
    if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = node; }
}
// Reference i to `dst` of tree_refs (`base`: its node's start; BUILD_NONE: none)
void tree_ref(uint base, uint dst, uint tri) {
    if (base != BUILD_NONE && dst < pc.cap_leaf_refs) tree_refs[dst] = tri;
}

void scatter_ref(uint i, bool ranked, uvec4 tot) {
    if (i >= st.level_refs) return;
    uint node = cur_node[i];
    BuildNode nd = level[node];
    uvec4 s = ranked ? RANKED_NS(node) : scan_nodes[node];
    uint tri = cur_tri[i];
    if (leaf_like(nd.axis)) {
        uint base = nd.axis == BUILD_AXIS_SUBTREE ? root_refs_at(nd, s) : st.leaf_refs + s.y;
        tree_ref(base, base + (i - nd.first_ref), tri);
        return;
    }
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    if (ranked) {
        // the node's ranks and totals; the children as emit_node places them
        uvec2 rank = scan_refs[i], c = scan_nodes[node].xy;
        uvec4 x = RANKED_NX(node);
        bvec2 r = early_roots(nd, c);
        uint before = tot.z + x.y;
        if (side.x) {
            uint base = early_root_refs_at(before, c.x);
            if (r.x) tree_ref(base, base + rank.x, tri);
            else next_ref(x.x + rank.x, tri, x.w);
        }
        if (side.y) {
            uint base = early_root_refs_at(before + (r.x ? c.x : 0u), c.y);
            if (r.y) tree_ref(base, base + rank.y, tri);
            else next_ref(x.x + (r.x ? 0u : c.x) + rank.y, tri, x.w + uint(!r.x));
        }
        return;
    }
    // the below child's refs start at first.x + first.y (child_refs_start), the above child's
    // after them; children s.x and s.x + 1
    uvec2 first = ref_prefix(nd.first_ref);
    uvec2 rank = ref_prefix(i) - first;
    uint base = first.x + first.y;
    if (side.x) next_ref(base + rank.x, tri, s.x);
    if (side.y) {
        uint below = ref_prefix(nd.first_ref + nd.ref_count).x - first.x;
        next_ref(base + below + rank.y, tri, s.x + 1u);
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
    uint Lr = min(L, RANKED_N);
    if (fits && busy) {
        scan_level_nodes(L);
        if (g < eg) emit_node(g * 256u + t, true, s_ns[L]);
        else scatter_ref((g - eg) * 256u + t, true, s_ns[L]);
    }
    bool last = last_workgroup();
    if (last && fits && !busy) scan_level_nodes(L);
    if (last && t == 0u) level_end(true, s_ns[Lr], s_nx[Lr]);
#else
    if (g < eg) emit_node(g * 256u + t, false, uvec4(0u));
    else scatter_ref((g - eg) * 256u + t, false, uvec4(0u));
    if (last_workgroup() && t == 0u) level_end(false, uvec4(0u), uvec4(0u));
#endif
}
