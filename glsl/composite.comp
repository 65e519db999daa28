#version 460
// composite.comp: the shipped pixel colours (composite.glsl).
#include "composite.glsl"
