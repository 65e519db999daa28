#version 460
// embed_trace_instances.comp: the "engine's own" compute shader over a two-level scene, through the
// shipped includes: the mesh set at bindings 0-4 (tree, refs, vertices, indices, leaf triangles),
// its table, the top level and the prepared instances at 5-7, the engine's outputs at 8 (one
// InstanceHit per pixel) and 9 (packed RGBA8).
#define KD_REFINE_T
#define KD_LEAF_TRIS
#define KD_LEAF_TRIS_BINDING 4
#include "kdtree_trace.glsl"
#define KD_INST_BINDING 5
#include "kdtree_instances.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 8) writeonly buffer Out { InstanceHit hits[]; };
layout(std430, binding = 9) writeonly buffer Img { uint pixels[]; };
layout(push_constant) uniform Push { TracePush pc; };

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= pc.ray_count) return;
    uint x = i % pc.width, y = i / pc.width;
    vec3 o = pc.eye.xyz;
    vec3 d = normalize(pc.lower_left.xyz + (float(x) + 0.5) * pc.du.xyz + (float(y) + 0.5) * pc.dv.xyz);
    float t; vec2 uv; uint inst;
    uint prim = kd_trace_instances(o, d, 0.0, 3.0e38, 0u, 0xFFFFFFFFu, inst, t, uv);
    hits[i] = InstanceHit(t, prim, uv.x, uv.y, inst, 0u, 0u, 0u);
    vec3 c = vec3(0.1, 0.12, 0.2);
    if (prim < KD_SKIPPED) {
        vec3 a, b, cc;
        kd_instance_triangle(inst, prim, a, b, cc);
        vec3 n = normalize(cross(b - a, cc - a));
        c = vec3(0.2) + 0.8 * abs(dot(n, d)) * vec3(0.9, 0.85, 0.7);
    }
    uvec3 q = uvec3(clamp(c, 0.0, 1.0) * 255.0 + 0.5);
    pixels[i] = q.r | (q.g << 8) | (q.b << 16) | (255u << 24);
}
