// composite.comp: final colour per pixel from the primary hit and its shadow ray. Lambert from a
// headlight plus a point light that the shadow ray tests; misses get the background. composite.comp is
// this file; with KD_INSTANCED (composite_instances) the hits are a two-level scene's, and with
// SHADE_FLAG_COLORS each triangle's base colour (binding 12, packed linear RGBA8, indexed by the mesh
// set's triangle) replaces the default albedo.
#ifdef KD_INSTANCED
#define KD_LEAF_TRIS
#define KD_LEAF_TRIS_BINDING 8
#include "kdtree_trace.glsl"
#define KD_INST_BINDING 9
#include "kdtree_instances.glsl"
#define HIT_TYPE InstanceHit
layout(std430, binding = 12) readonly buffer Colors { uint tri_colors[]; };
#else
#include "kdtree_trace.glsl"
#define HIT_TYPE Hit
#endif

layout(local_size_x = 64) in;
layout(std430, binding = 4) readonly buffer PrimaryHits { HIT_TYPE phits[]; };
layout(std430, binding = 5) readonly buffer ShadowHits { HIT_TYPE shits[]; };
layout(std430, binding = 6) writeonly buffer Pixels { uint pixels[]; };
// counts for the host (primary hits, active shadow rays, traversal faults), so it need not read the
// hit buffers back; summed per workgroup in shared memory, one atomic per workgroup and counter
layout(std430, binding = 7) buffer Stats { uint stats[4]; };
shared uint s_stats[3];
layout(push_constant) uniform Push { ShadePush pc; };

uint pack_rgba(vec3 c) {
    uvec3 q = uvec3(clamp(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)) * 255.0 + 0.5, 0.0, 255.0));
    return q.r | (q.g << 8) | (q.b << 16) | (255u << 24);
}

void count_and_flush(uint hit, uint shadow, uint fault) {
    if (hit != 0u) atomicAdd(s_stats[0], hit);
    if (shadow != 0u) atomicAdd(s_stats[1], shadow);
    if (fault != 0u) atomicAdd(s_stats[2], fault);
    barrier();
    uint lane = gl_LocalInvocationID.x;
    if (lane < 3u && s_stats[lane] != 0u) atomicAdd(stats[lane], s_stats[lane]);
}

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (gl_LocalInvocationID.x < 3u) s_stats[gl_LocalInvocationID.x] = 0u;
    barrier();
    if (i >= pc.ray_count) {
        count_and_flush(0u, 0u, 0u);
        return;
    }
    HIT_TYPE h = phits[i];
    uint sprim = shits[i].prim;
    vec3 col;
    if (h.prim == KD_FAULT || shits[i].prim == KD_FAULT) {
        col = vec3(1.0, 0.0, 1.0);   // loud magenta: traversal gave up
    } else if (h.prim >= KD_SKIPPED) {
        float y = float(i / pc.width) / float(max(pc.height, 1u));
        col = mix(vec3(0.35, 0.45, 0.6), vec3(0.08, 0.1, 0.16), y);
    } else {
        vec3 a, b, c;
#ifdef KD_INSTANCED
        kd_instance_triangle(h.instance, h.prim, a, b, c);
#else
        kd_triangle(h.prim, a, b, c);
#endif
        vec3 p = a * (1.0 - h.u - h.v) + b * h.u + c * h.v;
        vec3 n = normalize(cross(b - a, c - a));
        vec3 to_eye = normalize(pc.eye.xyz - p);
        if (dot(n, to_eye) < 0.0) n = -n;
        vec3 albedo = mix(vec3(0.78, 0.74, 0.68), abs(n), 0.2);
#ifdef KD_INSTANCED
        if ((pc.flags & SHADE_FLAG_COLORS) != 0u) {
            albedo = unpackUnorm4x8(tri_colors[kd_instance_tri_index(h.instance, h.prim)]).rgb;
        }
#endif
        float head = 0.35 * max(dot(n, to_eye), 0.0);
        float lit = 0.0;
        if (shits[i].prim == KD_MISS) {
            vec3 l = normalize(pc.light.xyz - p);
            lit = pc.light.w * max(dot(n, l), 0.0);
        }
        col = albedo * (0.08 + head + lit);
    }
    pixels[i] = pack_rgba(col);
    count_and_flush(h.prim < KD_SKIPPED ? 1u : 0u, sprim != KD_SKIPPED ? 1u : 0u,
                    (h.prim == KD_FAULT ? 1u : 0u) + (sprim == KD_FAULT ? 1u : 0u));
}
