#version 460
// wide_nodes.comp: after a build, each node's record together with its two children's (KD_WIDE in
// kdtree_trace.glsl: the trace's `trace=wide` ablation). Node i's 32 bytes at cells 2i and 2i + 1:
// (its a, b, its below child's a, b), (its above child's a, b, 0, 0); a leaf's children cells, and
// a child's past the tree's end, are zeros (the trace checks an index before it moves there, as
// without the records, so it never reads them). One load of node i then gives the trace the split
// planes of two levels: a ray moving on to a child of the node it loaded last loads nothing.
// Children indices are the tree's own: one tree a buffer (not a mesh set's).
#include "kdtree_trace.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 4) writeonly buffer Wide { uvec4 wide[]; };

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    uint n = kd_header.node_count;
    if (i >= n) return;
    KdNode nd = kd_nodes[i];
    uvec4 lo = uvec4(nd.a, nd.b, 0u, 0u), hi = uvec4(0u);
    uint below = nd.b >> 2;
    if ((nd.b & 3u) != KD_LEAF) {
        if (below < n) lo.zw = uvec2(kd_nodes[below].a, kd_nodes[below].b);
        if (below + 1u < n) hi.xy = uvec2(kd_nodes[below + 1u].a, kd_nodes[below + 1u].b);
    }
    wide[2u * i] = lo;
    wide[2u * i + 1u] = hi;
}
