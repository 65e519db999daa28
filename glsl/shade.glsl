// shade.comp: from primary hits, spawn one secondary ray per hit pixel: a shadow ray toward the point
// light, or (SHADE_FLAG_DIFFUSE) a cosine-distributed bounce ray from a seeded hash of the ray's index,
// so one seed gives the same rays on every run and device family. Hit points are rebuilt from
// barycentrics; normals face the eye. Pixels whose primary ray missed get an inactive ray
// (tmax < tmin), which trace.comp and rt_trace.rgen skip. shade.comp is this file; with KD_INSTANCED
// (shade_instances) the hits are a two-level scene's, its triangles moved to world space.
#ifdef KD_INSTANCED
#define KD_LEAF_TRIS
#define KD_LEAF_TRIS_BINDING 8
#include "kdtree_trace.glsl"
#define KD_INST_BINDING 9
#include "kdtree_instances.glsl"
#define HIT_TYPE InstanceHit
#else
#include "kdtree_trace.glsl"
#define HIT_TYPE Hit
#endif

layout(local_size_x = 64) in;
layout(std430, binding = 4) readonly buffer PrimaryHits { HIT_TYPE phits[]; };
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

// PCG hash (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering")
uint pcg(uint v) {
    uint s = v * 747796405u + 2891336453u;
    uint w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

// A direction about n with density cos(theta) / pi (Malley's method: a uniform disk point lifted to
// the hemisphere), in the branchless orthonormal basis of Duff et al. (2017).
vec3 cosine_dir(vec3 n, uint ray, uint seed) {
    uint h1 = pcg(ray ^ pcg(seed));
    uint h2 = pcg(h1 ^ 0x9E3779B9u);
    float u1 = float(h1 >> 8) * (1.0 / 16777216.0), u2 = float(h2 >> 8) * (1.0 / 16777216.0);
    float r = sqrt(u1), phi = 6.28318530718 * u2;
    float sgn = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (sgn + n.z), b = n.x * n.y * a;
    vec3 t = vec3(1.0 + sgn * n.x * n.x * a, sgn * b, -sgn * n.x);
    vec3 bt = vec3(b, sgn + n.y * n.y * a, -n.y);
    vec3 d = normalize(r * cos(phi) * t + r * sin(phi) * bt + sqrt(max(1.0 - u1, 0.0)) * n);
    return dot(d, n) > 0.0 ? d : n;
}

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= pc.ray_count) return;
    HIT_TYPE h = phits[i];
    Ray s;
    s.org_tmin = vec4(0.0, 0.0, 0.0, 1.0);
    s.dir_tmax = vec4(0.0, 0.0, 1.0, -1.0);
    vec3 a, b, c, cr = vec3(0.0);
    if (h.prim < KD_SKIPPED) {
#ifdef KD_INSTANCED
        kd_instance_triangle(h.instance, h.prim, a, b, c);
#else
        kd_triangle(h.prim, a, b, c);
#endif
        cr = cross(b - a, c - a);
    }
    // scaled before normalizing, so a tiny triangle's normal does not underflow (nor a huge one's
    // overflow: m = inf leaves the ray inactive)
    float m = max(abs(cr.x), max(abs(cr.y), abs(cr.z)));
    if (m > 0.0 && m <= 3.4028234e38) {
        // the hit point from barycentrics lies on the triangle, unlike o + t d
        vec3 p = a * (1.0 - h.u - h.v) + b * h.u + c * h.v;
        vec3 n = normalize(cr / m);
        if (dot(n, p - pc.eye.xyz) > 0.0) n = -n;   // face the camera
        vec3 to_l = pc.light.xyz - p;
        float dist = length(to_l);
        if ((pc.flags & SHADE_FLAG_DIFFUSE) != 0u) {
            s.org_tmin = vec4(offset_ray(p, n), 0.0);
            s.dir_tmax = vec4(cosine_dir(n, i, pc.seed), 3.0e38);
        } else if ((dot(to_l, n) > 0.0 || (pc.flags & SHADE_FLAG_ALL_HITS) != 0u) && dist > 0.0) {
            // a surface facing away from the light is unlit without asking (composite: max(n.l, 0) = 0)
            s.org_tmin = vec4(offset_ray(p, n), 0.0);
            s.dir_tmax = vec4(to_l / dist, dist * 0.9999);
        }
    }
    srays[i] = s;
}
