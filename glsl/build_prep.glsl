// build_prep.glsl: one triangle's preparation (build_prep.comp, produce_prep.glsl): its bounds
// into tri_bounds, the zero-area test (the vertices exactly collinear, the same rule as
// Mesh::is_degenerate: exact_collinear.glsl), index and finiteness checks (flagged in the state),
// and the workgroup's share of the root cell (shared-memory atomics; prep_finish, after a
// barrier, one global atomic each). (Included after build_common.glsl.)
#include "exact_collinear.glsl"

shared uint s_min[3];
shared uint s_max[3];

// (in uniform control flow, before a barrier and the first prep_triangle)
void prep_init() {
    if (gl_LocalInvocationID.x < 3u) {
        s_min[gl_LocalInvocationID.x] = 0xFFFFFFFFu;
        s_max[gl_LocalInvocationID.x] = 0u;
    }
    barrier();
}

// Triangle i < pc.tri_count: whether it is valid (in range, finite, not collinear)
bool prep_triangle(uint i) {
    uvec3 t = uvec3(indices[3u * i], indices[3u * i + 1u], indices[3u * i + 2u]);
    bool valid = true;
    if (any(greaterThanEqual(t, uvec3(pc.vertex_count)))) {
        valid = false;
        atomicOr(st.overflow, BUILD_OVF_BAD_INDEX);
        t = uvec3(0u);
    }
    vec3 a = vec3(verts[3u * t.x], verts[3u * t.x + 1u], verts[3u * t.x + 2u]);
    vec3 b = vec3(verts[3u * t.y], verts[3u * t.y + 1u], verts[3u * t.y + 2u]);
    vec3 c = vec3(verts[3u * t.z], verts[3u * t.z + 1u], verts[3u * t.z + 2u]);
    vec3 lo = min(a, min(b, c)), hi = max(a, max(b, c));
    // finite iff |x| <= FLT_MAX (false for inf and NaN without relying on isnan)
    bool finite = all(lessThanEqual(abs(lo), vec3(3.4028235e38))) && all(lessThanEqual(abs(hi), vec3(3.4028235e38)));
    if (!finite) {
        valid = false;
        atomicOr(st.overflow, BUILD_OVF_BAD_VERTEX);
    }
    if (valid) valid = !kd_collinear(a, b, c);
    tri_bounds[2u * i] = vec4(lo, 0.0);
    tri_bounds[2u * i + 1u] = vec4(hi, 0.0);
    if (valid) {
        for (uint k = 0u; k < 3u; ++k) {
            atomicMin(s_min[k], f2o(lo[k]));
            atomicMax(s_max[k], f2o(hi[k]));
        }
    }
    return valid;
}

// (after a barrier that follows the workgroup's last prep_triangle)
void prep_finish() {
    if (gl_LocalInvocationID.x < 3u) {
        uint k = gl_LocalInvocationID.x;
        if (s_min[k] != 0xFFFFFFFFu) atomicMin(st.root_min[k], s_min[k]);
        if (s_max[k] != 0u) atomicMax(st.root_max[k], s_max[k]);
    }
}
