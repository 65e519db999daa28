#version 460
// leaf_boxes.comp: after a build, beside the leaf triangles, each leaf's box: the bounds of its
// triangles (KD_LEAF_BOXES in kdtree_trace.glsl; `Tuning::leaf_boxes`, the `trace=boxes`
// ablations). Node i's 32 bytes at cells 2i and 2i + 1:
// (min xyz, 0), (max xyz, 0) as float bits. A ray whose stretch through a leaf's cell misses the
// box cannot hit one of its triangles there (a triangle's hit point lies in its bounds, and in the
// cell of the leaf the ray finds it in), so the trace skips the leaf's tests. An interior node's
// cells and an empty leaf's are never read; a leaf with a reference out of range gets the whole of
// space, so the trace reaches the reference and reports the fault. One tree a buffer.
#include "kdtree_trace.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 4) writeonly buffer Boxes { uvec4 boxes[]; };

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= kd_header.node_count) return;
    KdNode nd = kd_nodes[i];
    vec3 lo = vec3(0.0), hi = vec3(0.0);
    if ((nd.b & 3u) == KD_LEAF) {
        uint first = nd.a, count = nd.b >> 2;
        const float BIG = 3.4028235e38;
        lo = vec3(BIG);
        hi = vec3(-BIG);
        bool bad = first > kd_header.ref_count || count > kd_header.ref_count - first;
        for (uint k = 0u; k < count && !bad; ++k) {
            uint prim = kd_refs[first + k];
            if (prim >= kd_header.tri_count) {
                bad = true;
                break;
            }
            vec3 a, b, c;
            kd_triangle(prim, a, b, c);
            lo = min(lo, min(a, min(b, c)));
            hi = max(hi, max(a, max(b, c)));
        }
        if (bad) {
            lo = vec3(-BIG);
            hi = vec3(BIG);
        }
    }
    boxes[2u * i] = uvec4(floatBitsToUint(lo), 0u);
    boxes[2u * i + 1u] = uvec4(floatBitsToUint(hi), 0u);
}
