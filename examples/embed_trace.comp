#version 460
// embed_trace.comp: an "engine's own" compute shader that traverses a kd-tree built by kdtree-vk,
// through the shipped include. The engine puts the tree at set 0, bindings 0-3 (KD_SET / KD_BINDING),
// and its own output at binding 4: one Hit per pixel and a packed RGBA8 colour.
#define KD_REFINE_T
#include "kdtree_trace.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 4) writeonly buffer Out { Hit hits[]; };
layout(std430, binding = 5) writeonly buffer Img { uint pixels[]; };
layout(push_constant) uniform Push { TracePush pc; };

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= pc.ray_count) return;
    uint x = i % pc.width, y = i / pc.width;
    vec3 o = pc.eye.xyz;
    vec3 d = normalize(pc.lower_left.xyz + (float(x) + 0.5) * pc.du.xyz + (float(y) + 0.5) * pc.dv.xyz);
    float t; vec2 uv;
    uint prim = kd_trace(o, d, 0.0, 3.0e38, false, t, uv);
    hits[i] = Hit(t, prim, uv.x, uv.y);
    vec3 c = vec3(0.1, 0.12, 0.2);
    if (prim < KD_SKIPPED) {
        vec3 a, b, cc;
        kd_triangle(prim, a, b, cc);
        vec3 n = normalize(cross(b - a, cc - a));
        c = vec3(0.2) + 0.8 * abs(dot(n, d)) * vec3(0.9, 0.85, 0.7);
    }
    uvec3 q = uvec3(clamp(c, 0.0, 1.0) * 255.0 + 0.5);
    pixels[i] = q.r | (q.g << 8) | (q.b << 16) | (255u << 24);
}
