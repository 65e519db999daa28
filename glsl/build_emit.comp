#version 460
// build_emit.comp: per node, writes its final tree node (interior: axis, split, first child; leaf:
// reference range), and for interior nodes the two child records of the next level, in BFS order.
// It runs concurrently with build_scatter (no barrier between): both read only the level, the
// scans and the counters, and neither reads what the other writes.
// Large children get a bin slot; children too big for build_split_tiny go on the next level's group
// list (its order varies from run to run; the decisions do not depend on it). Subtree roots go on
// the subtree list in node-scan order (the same every run). Nothing is written past a capacity:
// level_end flags the overflow.
layout(local_size_x = 64) in;
#include "build_common.glsl"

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
        uint s = atomicAdd(st.large_counter, 1u);
        if (s < pc.cap_large) c.bin_slot = s;
    }
    c.axis = BUILD_AXIS_LEAF;
    c.split = 0.0;
    next_level[idx] = c;
    list_node(c, idx);
}

void main() {
    uint j = thread_id();
    if (j >= st.level_nodes) return;
    BuildNode nd = level[j];
    uvec4 s = scan_nodes[j];
    if (leaf_like(nd.axis)) {
        uint base = st.leaf_refs + s.y;
        tree_nodes[nd.global_index] = KdNode(base, (nd.ref_count << 2) | KD_LEAF);
        // a subtree root is a leaf until build_subtree splits it, from the refs scatter puts here
        uint r = st.subtrees + s.w;
        if (nd.axis == BUILD_AXIS_SUBTREE && r < pc.cap_subtrees) {
            BuildNode root = nd;
            root.first_ref = base;
            subtree_roots[r] = root;
        }
        return;
    }
    uint cj = s.x;
    uint cg = st.total_nodes + cj;
    uvec2 c = scan_refs[nd.first_ref + nd.ref_count] - scan_refs[nd.first_ref];
    uint lb = s.z, rb = s.z + c.x;
    tree_nodes[nd.global_index] = KdNode(floatBitsToUint(nd.split), (cg << 2) | nd.axis);
    if (cj + 1u >= pc.cap_level_nodes || cg + 1u >= pc.cap_nodes || rb + c.y > pc.cap_refs) return;
    vec3 lo_hi = nd.bmax.xyz, hi_lo = nd.bmin.xyz;
    lo_hi[nd.axis] = nd.split;
    hi_lo[nd.axis] = nd.split;
    child(cj, nd, nd.bmin.xyz, lo_hi, lb, c.x, cg);
    child(cj + 1u, nd, hi_lo, nd.bmax.xyz, rb, c.y, cg + 1u);
}
