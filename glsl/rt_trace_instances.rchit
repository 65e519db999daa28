#version 460
// rt_trace_instances.rchit: rt_trace.rchit's record and the instance hit (its index in the TLAS's
// instance array, which is the scene's instance order).
#extension GL_EXT_ray_tracing : require
#include "common.glsl"
layout(location = 0) rayPayloadInEXT InstanceHit payload;
hitAttributeEXT vec2 bary;
void main() {
    payload = InstanceHit(gl_HitTEXT, uint(gl_PrimitiveID), bary.x, bary.y, uint(gl_InstanceID), 0u, 0u, 0u);
}
