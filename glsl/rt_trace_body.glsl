// rt_trace_body.glsl: the body of the driver's raygen shaders, included after common.glsl by
// rt_trace.rgen (Hit records, one-level scenes) and rt_trace_instances.rgen (InstanceHit records,
// two-level scenes). The includer defines RT_HIT, the record type, and RT_RECORD(t, prim), a record
// with that distance and primitive and nothing else.
layout(set = 0, binding = 0) uniform accelerationStructureEXT tlas;
layout(std430, set = 0, binding = 1) readonly buffer RayBuf { Ray rays[]; };
layout(std430, set = 0, binding = 2) writeonly buffer HitBuf { RT_HIT hits[]; };
layout(push_constant) uniform Push { TracePush pc; };
layout(location = 0) rayPayloadEXT RT_HIT payload;

void main() {
    uint x = gl_LaunchIDEXT.x, y = gl_LaunchIDEXT.y;
    uint i = y * pc.width + x;
    if (i >= pc.ray_count) return;
    Ray r = rays[i];
    vec3 o = r.org_tmin.xyz, d = r.dir_tmax.xyz;
    float tmin = r.org_tmin.w, tmax = r.dir_tmax.w;
    if (!(tmax >= tmin)) {
        hits[i] = RT_RECORD(-1.0, KD_SKIPPED);
        return;
    }
    if ((pc.flags & TRACE_FLAG_ANY_HIT) != 0u) {
        payload = RT_RECORD(0.0, 0u);   // occluded unless the miss shader runs
        uint flags = gl_RayFlagsOpaqueEXT | gl_RayFlagsTerminateOnFirstHitEXT | gl_RayFlagsSkipClosestHitShaderEXT;
        traceRayEXT(tlas, flags, 0xFF, 0, 0, 0, o, tmin, d, tmax, 0);
    } else {
        payload = RT_RECORD(-1.0, KD_MISS);
        traceRayEXT(tlas, gl_RayFlagsOpaqueEXT, 0xFF, 0, 0, 0, o, tmin, d, tmax, 0);
    }
    hits[i] = payload;
}
