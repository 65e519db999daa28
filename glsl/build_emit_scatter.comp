#version 460
// build_emit_scatter.comp: the end of a level, in one dispatch: its first workgroups emit, 256
// nodes each, the rest scatter, 256 references each; the last workgroup to finish ends the level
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
layout(local_size_x = 256) in;
#include "build_common.glsl"
#include "build_level_end.glsl"
#include "last_workgroup.glsl"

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

void emit_node(uint j) {
    if (j >= st.level_nodes) return;
    BuildNode nd = level[j];
    uvec4 s = scan_nodes[j];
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
    // (child_refs_start, from the one prefix read here)
    uvec2 first = ref_prefix(nd.first_ref);
    uvec2 c = ref_prefix(nd.first_ref + nd.ref_count) - first;
    uint lb = first.x + first.y, rb = lb + c.x;
    tree_nodes[nd.global_index] = KdNode(floatBitsToUint(nd.split), (cg << 2) | nd.axis);
    if (cj + 1u >= pc.cap_level_nodes || cg + 1u >= pc.cap_nodes || rb + c.y > pc.cap_refs) return;
    vec3 lo_hi = nd.bmax.xyz, hi_lo = nd.bmin.xyz;
    lo_hi[nd.axis] = nd.split;
    hi_lo[nd.axis] = nd.split;
    child(cj, nd, nd.bmin.xyz, lo_hi, lb, c.x, cg);
    child(cj + 1u, nd, hi_lo, nd.bmax.xyz, rb, c.y, cg + 1u);
}

void scatter_ref(uint i) {
    if (i >= st.level_refs) return;
    uint node = cur_node[i];
    BuildNode nd = level[node];
    uvec4 s = scan_nodes[node];
    uint tri = cur_tri[i];
    if (leaf_like(nd.axis)) {
        uint base = nd.axis == BUILD_AXIS_SUBTREE ? root_refs_at(nd, s) : st.leaf_refs + s.y;
        uint dst = base + (i - nd.first_ref);
        if (base != BUILD_NONE && dst < pc.cap_leaf_refs) tree_refs[dst] = tri;
        return;
    }
    bvec2 side = classify(tri_min(tri)[nd.axis], tri_max(tri)[nd.axis], nd.split);
    uvec2 first = ref_prefix(nd.first_ref);
    uvec2 rank = ref_prefix(i) - first;
    // the below child's refs start at first.x + first.y (child_refs_start), the above child's
    // after them; children s.x and s.x + 1
    uint base = first.x + first.y;
    if (side.x) {
        uint dst = base + rank.x;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = s.x; }
    }
    if (side.y) {
        uint below = ref_prefix(nd.first_ref + nd.ref_count).x - first.x;
        uint dst = base + below + rank.y;
        if (dst < pc.cap_refs) { next_tri[dst] = tri; next_node[dst] = s.x + 1u; }
    }
}

void main() {
    uint g = group_id(), t = gl_LocalInvocationID.x;
    // (the counts are rewritten only by the last workgroup, after every workgroup read them)
    uint eg = (st.level_nodes + 255u) / 256u;
    if (g < eg) emit_node(g * 256u + t);
    else scatter_ref((g - eg) * 256u + t);
    if (last_workgroup() && t == 0u) level_end();
}
