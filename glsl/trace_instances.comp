#version 460
// trace_instances.comp: one ray per invocation through a two-level scene (kdtree_instances.glsl):
// closest hit, or any hit for shadow rays; rays from the camera in push constants or the ray buffer,
// as trace.comp. Hits carry the instance.
#define KD_REFINE_T
#define KD_LEAF_TRIS
#define KD_LEAF_TRIS_BINDING 6
#include "kdtree_trace.glsl"
#define KD_INST_BINDING 7
#include "kdtree_instances.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 4) readonly buffer RayBuf { Ray rays[]; };
layout(std430, binding = 5) writeonly buffer HitBuf { InstanceHit hits[]; };
layout(push_constant) uniform Push { TracePush pc; };

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    vec3 o, d;
    float tmin, tmax;
    if (pc.mode == TRACE_MODE_CAMERA) {
        uint tiles_x = (pc.width + 7u) / 8u;
        uint tile = i / 64u, k = i % 64u;
        uint x = (tile % tiles_x) * 8u + k % 8u, y = (tile / tiles_x) * 8u + k / 8u;
        if (x >= pc.width || y >= pc.height) return;
        i = y * pc.width + x;
        o = pc.eye.xyz;
        d = normalize(pc.lower_left.xyz + (float(x) + 0.5) * pc.du.xyz + (float(y) + 0.5) * pc.dv.xyz);
        tmin = 0.0;
        tmax = 3.0e38;
    } else {
        if (i >= pc.ray_count) return;
        Ray r = rays[i];
        o = r.org_tmin.xyz; tmin = r.org_tmin.w;
        d = r.dir_tmax.xyz; tmax = r.dir_tmax.w;
    }
    InstanceHit h;
    h.u = 0.0; h.v = 0.0; h.pad0 = 0u; h.pad1 = 0u; h.pad2 = 0u;
    h.instance = KD_MISS;
    if (!(tmax >= tmin)) {
        h.t = -1.0; h.prim = KD_SKIPPED;
    } else {
        float t; vec2 uv; uint inst;
        uint prim = kd_trace_instances(o, d, tmin, tmax, pc.flags, pc.mask, inst, t, uv);
        h.t = t; h.prim = prim; h.u = uv.x; h.v = uv.y; h.instance = inst;
    }
    hits[i] = h;
}
