#version 460
// build_bin_b64.comp: build_bin.glsl with 64 bins per axis.
#define BUILD_BINS 64
#include "build_bin.glsl"
