#version 460
// build_split.comp: build_split.glsl with 32 bins per axis.
#define BUILD_BINS 32
#include "build_split.glsl"
