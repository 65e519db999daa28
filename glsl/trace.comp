#version 460
// trace.comp: the shipped ray-cast kernel (trace.glsl with the hit-distance refinement).
#include "trace.glsl"
