#version 460
// rt_trace.rchit: the closest hit's distance, primitive and barycentrics, as trace.comp reports them.
#extension GL_EXT_ray_tracing : require
#include "common.glsl"
layout(location = 0) rayPayloadInEXT Hit payload;
hitAttributeEXT vec2 bary;
void main() {
    payload = Hit(gl_HitTEXT, uint(gl_PrimitiveID), bary.x, bary.y);
}
