#version 460
// shade.comp: the shipped shadow- and bounce-ray setup (shade.glsl).
#include "shade.glsl"
