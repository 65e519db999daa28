#version 460
// leaf_tris.comp: after a build, the leaf-ordered triangle array the trace kernel reads
// (KD_LEAF_TRIS in kdtree_trace.glsl): for leaf reference j, three 16-byte cells at 3j: the
// triangle's vertices (float bits), with its id in the first one's w. (Kept as uints throughout, so no
// float operation can touch an id whose bits are a denormal.) A leaf's triangles are then contiguous
// 16-byte loads instead of reference -> index -> vertex chains of 13 scattered loads.
#include "kdtree_trace.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 4) writeonly buffer LeafTris { uvec4 leaf_tris[]; };
layout(push_constant) uniform Push { uint ref_count; } pc;

void main() {
    uint j = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (j >= pc.ref_count) return;
    uint prim = kd_refs[j];
    vec3 a = vec3(0.0), b = vec3(0.0), c = vec3(0.0);
    // (a reference out of range stays out of range: the trace reports the fault)
    if (prim < kd_header.tri_count) kd_triangle(prim, a, b, c);
    leaf_tris[3u * j] = uvec4(floatBitsToUint(a), prim);
    leaf_tris[3u * j + 1u] = uvec4(floatBitsToUint(b), 0u);
    leaf_tris[3u * j + 2u] = uvec4(floatBitsToUint(c), 0u);
}
