#version 460
// rt_trace.rmiss: a miss leaves KD_MISS in the payload.
#extension GL_EXT_ray_tracing : require
#include "common.glsl"
layout(location = 0) rayPayloadInEXT Hit payload;
void main() {
    payload = Hit(-1.0, KD_MISS, 0.0, 0.0);
}
