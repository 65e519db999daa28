#version 460
// rt_trace_instances.rmiss: a miss leaves KD_MISS in the payload (rt_trace.rmiss's, InstanceHit).
#extension GL_EXT_ray_tracing : require
#include "common.glsl"
layout(location = 0) rayPayloadInEXT InstanceHit payload;
void main() {
    payload = InstanceHit(-1.0, KD_MISS, 0.0, 0.0, KD_MISS, 0u, 0u, 0u);
}
