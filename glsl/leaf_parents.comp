#version 460
// leaf_parents.comp: each node's parent (the `trace=culled` ablation's first pass, leaf_cull.comp
// the second): interior node i writes i at its two children. The buffer is filled with
// 0xFFFFFFFF first, which the root keeps. One tree a buffer.
#include "kdtree_trace.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 4) writeonly buffer Parents { uint parents[]; };

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    uint n = kd_header.node_count;
    if (i >= n) return;
    KdNode nd = kd_nodes[i];
    uint below = nd.b >> 2;
    if ((nd.b & 3u) != KD_LEAF && below + 1u < n) {
        parents[below] = i;
        parents[below + 1u] = i;
    }
}
