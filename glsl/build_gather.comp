#version 460
// build_gather.comp: copies an engine's vertex positions (any offset and stride, xyz f32 first) and
// triangle indices (or implicit 0,1,2,... for non-indexed geometry) into the builder's packed arrays,
// so every later pass reads one layout. Indices are checked by build_prep.
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer SrcVerts { float src_verts[]; };
layout(std430, binding = 1) readonly buffer SrcIdx { uint src_idx[]; };
layout(std430, binding = 2) writeonly buffer DstVerts { float dst_verts[]; };
layout(std430, binding = 3) writeonly buffer DstIdx { uint dst_idx[]; };
layout(push_constant) uniform Push {
    uint vertex_count;
    uint tri_count;
    uint vertex_offset;   // in floats
    uint vertex_stride;   // in floats
    uint index_offset;    // in uints
    uint indexed;
    uint pad0;
    uint pad1;
} pc;

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i < pc.vertex_count) {
        uint s = pc.vertex_offset + pc.vertex_stride * i;
        dst_verts[3u * i] = src_verts[s];
        dst_verts[3u * i + 1u] = src_verts[s + 1u];
        dst_verts[3u * i + 2u] = src_verts[s + 2u];
    }
    if (i < pc.tri_count) {
        for (uint k = 0u; k < 3u; ++k) {
            dst_idx[3u * i + k] = pc.indexed != 0u ? src_idx[pc.index_offset + 3u * i + k] : 3u * i + k;
        }
    }
}
