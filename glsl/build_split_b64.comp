#version 460
// build_split_b64.comp: build_split.glsl with 64 bins per axis.
#define BUILD_BINS 64
#include "build_split.glsl"
