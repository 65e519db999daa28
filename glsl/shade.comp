#version 460
// shade.comp: from primary hits, spawn one shadow ray per hit pixel toward the point light.
// Hit points are rebuilt from barycentrics; normals face the eye. Pixels whose primary ray missed get
// an inactive ray (tmax < tmin), which trace.comp skips.
#include "kdtree_trace.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 4) readonly buffer PrimaryHits { Hit phits[]; };
layout(std430, binding = 5) writeonly buffer ShadowRays { Ray srays[]; };
layout(push_constant) uniform Push { ShadePush pc; };

// Ray Tracing Gems ch. 6 (Waechter & Binder): move p off the surface along n by a few ulps.
vec3 offset_ray(vec3 p, vec3 n) {
    const float origin = 1.0 / 32.0, float_scale = 1.0 / 65536.0, int_scale = 256.0;
    ivec3 of_i = ivec3(int_scale * n);
    vec3 p_i = vec3(intBitsToFloat(floatBitsToInt(p.x) + ((p.x < 0.0) ? -of_i.x : of_i.x)),
                    intBitsToFloat(floatBitsToInt(p.y) + ((p.y < 0.0) ? -of_i.y : of_i.y)),
                    intBitsToFloat(floatBitsToInt(p.z) + ((p.z < 0.0) ? -of_i.z : of_i.z)));
    return vec3(abs(p.x) < origin ? p.x + float_scale * n.x : p_i.x,
                abs(p.y) < origin ? p.y + float_scale * n.y : p_i.y,
                abs(p.z) < origin ? p.z + float_scale * n.z : p_i.z);
}

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= pc.ray_count) return;
    Hit h = phits[i];
    Ray s;
    s.org_tmin = vec4(0.0, 0.0, 0.0, 1.0);
    s.dir_tmax = vec4(0.0, 0.0, 1.0, -1.0);
    if (h.prim < KD_SKIPPED) {
        vec3 a, b, c;
        kd_triangle(h.prim, a, b, c);
        // the hit point from barycentrics lies on the triangle, unlike o + t d
        vec3 p = a * (1.0 - h.u - h.v) + b * h.u + c * h.v;
        vec3 n = normalize(cross(b - a, c - a));
        if (dot(n, p - pc.eye.xyz) > 0.0) n = -n;   // face the camera
        vec3 to_l = pc.light.xyz - p;
        float dist = length(to_l);
        // a surface facing away from the light is unlit without asking (composite: max(n.l, 0) = 0)
        if ((dot(to_l, n) > 0.0 || (pc.flags & SHADE_FLAG_ALL_HITS) != 0u) && dist > 0.0) {
            s.org_tmin = vec4(offset_ray(p, n), 0.0);
            s.dir_tmax = vec4(to_l / dist, dist * 0.9999);
        }
    }
    srays[i] = s;
}
